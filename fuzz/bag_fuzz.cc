// libFuzzer target: drivers::ros1::ReadBag on arbitrary bytes (through rosbag_storage, tf2 and
// our message conversions). Expected failures are BagError; anything else is a finding.

#include <cstddef>
#include <cstdint>

#include "drivers/ros/bag_recording.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static pickplace::fuzz::FuzzInputFile input(".bag");
  try {
    pickplace::drivers::ros1::ReadBag(input.Write(data, size));
  } catch (const pickplace::drivers::ros1::BagError& e) {
    pickplace::fuzz::ReportRejected(e);
  }
  return 0;
}
