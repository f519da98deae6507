#pragma once

// Helpers of the fuzz targets: a temporary file that carries the fuzzer's bytes to parsers that
// read from a path (PCD, the recording manifest, rosbags: they have no in-memory entry point, and
// going through a real file fuzzes the file-reading code exactly as users run it), and a switch to
// print why each input was rejected.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

namespace pickplace::fuzz {

/// One file in $TMPDIR (or /tmp) named pickplace_fuzz_XXXXXX<suffix>, removed on destruction.
/// Not copyable. Aborts when the file cannot be created or written: that is a broken fuzzing
/// environment, not a finding about the parser.
class FuzzInputFile {
 public:
  explicit FuzzInputFile(const std::string& suffix) {
    const char* tmp = std::getenv("TMPDIR");
    std::string templ = std::string(tmp && *tmp ? tmp : "/tmp") + "/pickplace_fuzz_XXXXXX" + suffix;
    const int fd = mkstemps(templ.data(), static_cast<int>(suffix.size()));
    if (fd < 0) {
      std::perror("FuzzInputFile: mkstemps");
      std::abort();
    }
    close(fd);
    path_ = templ;
  }
  ~FuzzInputFile() { std::remove(path_.c_str()); }
  FuzzInputFile(const FuzzInputFile&) = delete;
  FuzzInputFile& operator=(const FuzzInputFile&) = delete;

  /// Replaces the file's contents with `size` bytes from `data`; returns the file's path.
  const std::string& Write(const std::uint8_t* data, std::size_t size) {
    std::FILE* f = std::fopen(path_.c_str(), "wb");
    if (f == nullptr || (size > 0 && std::fwrite(data, 1, size, f) != size) ||
        std::fclose(f) != 0) {
      std::perror("FuzzInputFile: write");
      std::abort();
    }
    return path_;
  }

  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// Prints the expected error an input was rejected with when PICKPLACE_FUZZ_VERBOSE is set (to
/// see what a seed or a finding's input exercises: build-fuzz/fuzz/<target>_fuzz FILE...).
inline void ReportRejected(const std::exception& e) {
  static const bool verbose = std::getenv("PICKPLACE_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "rejected: %s\n", e.what());
}

}  // namespace pickplace::fuzz
