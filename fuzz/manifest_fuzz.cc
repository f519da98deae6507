// libFuzzer target: drivers::ReadManifest (a recording's manifest.yaml) on arbitrary bytes.
// Expected failures are RecordingError; anything else is a finding.

#include <cstddef>
#include <cstdint>

#include "drivers/pcd/recording.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static pickplace::fuzz::FuzzInputFile input(".yaml");
  try {
    pickplace::drivers::ReadManifest(input.Write(data, size));
  } catch (const pickplace::drivers::RecordingError& e) {
    pickplace::fuzz::ReportRejected(e);
  }
  return 0;
}
