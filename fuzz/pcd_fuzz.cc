// libFuzzer target: drivers::ReadPcd on arbitrary bytes (our header pre-check, then PCL's
// PCDReader). Expected failures are PcdError; anything else is a finding. A cloud that reads
// must also write and read back to the same size, labels and colours (WritePcd's promise).

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "drivers/pcd/pcd_io.h"
#include "fuzz/fuzz_util.h"

namespace {

using pickplace::drivers::PcdContents;
using pickplace::drivers::PcdEncoding;
using pickplace::drivers::PcdError;

void Check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "pcd_fuzz: round trip broke: %s\n", what);
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static pickplace::fuzz::FuzzInputFile input(".pcd");
  static pickplace::fuzz::FuzzInputFile output(".pcd");
  PcdContents read;
  try {
    read = pickplace::drivers::ReadPcd(input.Write(data, size));
  } catch (const PcdError& e) {
    pickplace::fuzz::ReportRejected(e);
    return 0;
  }
  // Round trip, in the encoding picked by the input's first byte so that all three get used.
  const auto encoding = static_cast<PcdEncoding>(size > 0 ? data[0] % 3 : 0);
  if (read.labels.empty()) {
    pickplace::drivers::WritePcd(read.cloud, output.path(), encoding);
  } else {
    pickplace::drivers::WriteLabelledPcd(read.cloud, read.labels, output.path(), encoding);
  }
  const PcdContents again = pickplace::drivers::ReadPcd(output.path());
  Check(again.cloud.width == read.cloud.width && again.cloud.height == read.cloud.height,
        "width or height");
  Check(again.cloud.size() == read.cloud.size(), "point count");
  Check(again.labels == read.labels, "labels");
  Check(again.cloud.colours.size() == read.cloud.colours.size(), "colours");
  return 0;
}
