#pragma once

// Where the tests find real clouds: the few shipped in datasets/clouds (datasets/clouds/README.md),
// and the whole mOSD learning set, which is not shipped and which the tests that need it find
// through PICKPLACE_MOSD_DIR (README.md, "Tests").

#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace pickplace::testing {

/// A cloud shipped with the project, by file name (e.g. "learn30.pcd").
inline std::string ShippedCloud(const std::string& name) {
  return std::string(PICKPLACE_DATASETS_DIR) + "/clouds/" + name;
}

/// The folder of the mOSD learning set (learn0.pcd .. learn44.pcd): the environment variable
/// PICKPLACE_MOSD_DIR when set, else the CMake variable of that name (by default
/// ../shared/datasets/mosd-learn beside the checkout).
inline std::string MosdSetDir() {
  const char* dir = std::getenv("PICKPLACE_MOSD_DIR");
  return dir != nullptr && *dir != '\0' ? dir : PICKPLACE_MOSD_DIR;
}

/// One cloud of the mOSD learning set, by index.
inline std::string MosdSetCloud(int index) {
  return MosdSetDir() + "/learn" + std::to_string(index) + ".pcd";
}

/// Why the mOSD learning set cannot be read, or empty when all 45 clouds are there.
inline std::string MosdSetMissing() {
  for (int i = 0; i < 45; ++i) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(MosdSetCloud(i), ec)) {
      return "the mOSD learning set is not at " + MosdSetDir() + " (no learn" + std::to_string(i) +
             ".pcd); set PICKPLACE_MOSD_DIR (environment or CMake) to its folder";
    }
  }
  return "";
}

/// True when the environment says this is a CI run (CI=true), where a missing data set fails.
inline bool InCi() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string(ci) == "true";
}

}  // namespace pickplace::testing

/// Starts a test that needs the whole mOSD learning set: without it, the test fails under CI and
/// is skipped (saying why) elsewhere.
#define PICKPLACE_REQUIRE_MOSD_SET()                                         \
  do {                                                                       \
    const std::string mosd_missing = ::pickplace::testing::MosdSetMissing(); \
    if (!mosd_missing.empty()) {                                             \
      if (::pickplace::testing::InCi()) FAIL() << mosd_missing;              \
      GTEST_SKIP() << mosd_missing << "; not run";                           \
    }                                                                        \
  } while (false)
