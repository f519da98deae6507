// `pickplace trials` end to end, as a user runs it: two seeded runs with faults, checked through
// trials.json (read with yaml-cpp, a JSON superset parser), whose counts must agree with its
// records; and its usage errors.

#include <filesystem>
#include <map>
#include <string>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "tests/support/run_command.h"

namespace pickplace::apps {
namespace {

namespace fs = std::filesystem;

using Result = testing::CommandResult;

Result Trials(const std::string& args) {
  return testing::RunCommand(std::string(PICKPLACE_BIN) + " trials " + args);
}

class TrialsCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           (std::string("pickplace_trials_") +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// Skipped under AddressSanitizer like the swap runs: its slowdown runs the motion planners into
// their time limits.
TEST_F(TrialsCommandTest, TwoRunsWriteTrialsJsonWhoseCountsAgreeWithItsRecords) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "timing-dependent under AddressSanitizer";
#endif
  const Result r = Trials("--runs 2 --seed 3 --fault-rate 1 --keep-runs --out " + dir_.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("run 1/2 box-first: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("run 2/2 soup-first: "), std::string::npos) << r.out;
  ASSERT_TRUE(fs::exists(dir_ / "trials.json"));
  const YAML::Node t = YAML::LoadFile((dir_ / "trials.json").string());
  EXPECT_EQ(t["command"].as<std::string>(), "trials");
  EXPECT_EQ(t["runs"].as<int>(), 2);
  const YAML::Node records = t["records"];
  ASSERT_EQ(records.size(), 2u);
  int successes = 0, fixed = 0;
  std::map<std::string, int> order_runs, order_successes, injected, fired, recovered;
  for (std::size_t i = 0; i < records.size(); ++i) {
    const YAML::Node rec = records[i];
    EXPECT_EQ(rec["run"].as<int>(), static_cast<int>(i));
    EXPECT_EQ(rec["order"].as<std::string>(), i % 2 == 0 ? "box-first" : "soup-first");
    const bool ok = rec["success"].as<bool>();
    successes += ok ? 1 : 0;
    if (!ok) {
      EXPECT_FALSE(rec["reason"].as<std::string>().empty()) << "run " << i;
    }
    fixed += rec["collisions_with_fixed"].as<int>();
    EXPECT_EQ(rec["fixed_collisions"].size(), rec["collisions_with_fixed"].as<std::size_t>());
    order_runs[rec["order"].as<std::string>()]++;
    if (ok) order_successes[rec["order"].as<std::string>()]++;
    // The variation stays within its bounds; each object stays in its region.
    for (const auto& o : rec["variation"]["objects"]) {
      EXPECT_LE(std::abs(o["dx_m"].as<double>()), 0.02 + 1e-9);
      EXPECT_LE(std::abs(o["dy_m"].as<double>()), 0.02 + 1e-9);
      EXPECT_LE(std::abs(o["dyaw_rad"].as<double>()), 0.2 + 1e-9);
    }
    const double settle = rec["variation"]["settle_error_m"].as<double>();
    EXPECT_GE(settle, 0.0);
    EXPECT_LE(settle, 0.008);
    // With --fault-rate 1 every fault is scheduled in every run.
    EXPECT_EQ(rec["faults_scheduled"].size(), 5u);
    for (const auto& kv : rec["faults_scheduled"]) injected[kv.first.as<std::string>()]++;
    std::map<std::string, bool> seen;
    for (const auto& f : rec["faults"]) {
      const std::string kind = f["kind"].as<std::string>();
      EXPECT_TRUE(rec["faults_scheduled"][kind]) << kind << " fired unscheduled";
      EXPECT_FALSE(f["detail"].as<std::string>().empty());
      EXPECT_FALSE(f["handled"].as<std::string>().empty()) << kind << " in run " << i;
      if (seen[kind]) continue;
      seen[kind] = true;
      fired[kind]++;
      if (ok) recovered[kind]++;
    }
    for (const auto& rp : rec["replans"]) EXPECT_FALSE(rp["reason"].as<std::string>().empty());
    EXPECT_GT(rec["wall_time_s"].as<double>(), 0.0);
    EXPECT_GE(rec["planning_cpu_s"].as<double>(), 0.0);
    // All of planning (monitoring and perception too) holds the searches.
    EXPECT_GE(rec["planning_cpu_total_s"].as<double>() + 1e-5, rec["planning_cpu_s"].as<double>());
    EXPECT_GT(rec["planning_cpu_total_s"].as<double>(), 0.0);
    EXPECT_TRUE(fs::exists(dir_ / rec["report"].as<std::string>()));
  }
  EXPECT_EQ(t["successes"].as<int>(), successes);
  EXPECT_DOUBLE_EQ(t["success_rate"].as<double>(), successes / 2.0);
  EXPECT_EQ(t["collisions_with_fixed"].as<int>(), fixed);
  EXPECT_EQ(fixed, 0) << "a collision with the table, cabinet or books";
  EXPECT_EQ(t["failures"].size(), static_cast<std::size_t>(2 - successes));
  for (const auto& [order, n] : order_runs) {
    EXPECT_EQ(t["orders"][order]["runs"].as<int>(), n) << order;
    EXPECT_EQ(t["orders"][order]["successes"].as<int>(), order_successes[order]) << order;
  }
  for (const char* kind : {"slip", "stereo_hole", "missing_sweep", "stop", "colliding_path"}) {
    const YAML::Node c = t["faults"][kind];
    ASSERT_TRUE(c) << kind;
    EXPECT_EQ(c["injected"].as<int>(), injected[kind]) << kind;
    EXPECT_EQ(c["fired"].as<int>(), fired[kind]) << kind;
    EXPECT_EQ(c["recovered"].as<int>(), recovered[kind]) << kind;
  }
  // Across two runs with every fault scheduled, some fire (the stereo frames and laser sweeps
  // come by the dozen).
  EXPECT_GE(fired["stereo_hole"] + fired["missing_sweep"], 2);

  // --first 1 --runs 1 repeats the second run: its seed, variation and scheduled faults.
  const fs::path again = dir_ / "again";
  const Result one =
      Trials("--first 1 --runs 1 --seed 3 --fault-rate 1 --quiet --keep-runs --keep-maps --out " +
             again.string());
  ASSERT_EQ(one.status, 0) << one.out;
  for (const char* part : {"before", "after"}) {
    EXPECT_TRUE(fs::exists(again / "run_001" / part / "collision_map.pcd")) << part;
    EXPECT_TRUE(fs::exists(again / "run_001" / part / "world.json")) << part;
  }
  EXPECT_FALSE(fs::exists(dir_ / "run_000" / "before")) << "maps only with --keep-maps";
  const YAML::Node u = YAML::LoadFile((again / "trials.json").string());
  ASSERT_EQ(u["records"].size(), 1u);
  const YAML::Node a = u["records"][0], b = records[1];
  EXPECT_EQ(a["run"].as<int>(), 1);
  EXPECT_EQ(a["order"].as<std::string>(), "soup-first");
  EXPECT_EQ(a["seed"].as<std::uint64_t>(), b["seed"].as<std::uint64_t>());
  EXPECT_EQ(YAML::Dump(a["variation"]), YAML::Dump(b["variation"]));
  EXPECT_EQ(YAML::Dump(a["faults_scheduled"]), YAML::Dump(b["faults_scheduled"]));
}

TEST_F(TrialsCommandTest, UsageErrorsExitTwoWithAReason) {
  const std::string out = " --out " + dir_.string();
  for (const auto& [args, option] :
       std::vector<std::pair<std::string, std::string>>{{"--runs 0", "--runs"},
                                                        {"--runs many", "--runs"},
                                                        {"--faults slip,gremlins", "--faults"},
                                                        {"--fault-rate 1.5", "--fault-rate"},
                                                        {"--order sideways", "--order"},
                                                        {"--max-shift -1", "--max-shift"},
                                                        {"--first -1", "--first"},
                                                        {"--keep-maps", "--keep-maps"},
                                                        {"--bogus", "--bogus"}}) {
    const Result r = Trials(args + out);
    EXPECT_EQ(r.status, 2) << args << ": " << r.out;
    EXPECT_NE(r.out.find(option), std::string::npos) << args << ": " << r.out;
    EXPECT_FALSE(fs::exists(dir_ / "trials.json")) << args;
  }
  const Result help = Trials("--help");
  EXPECT_EQ(help.status, 0);
  for (const char* o : {"--runs", "--first", "--seed", "--faults", "--fault-rate", "--keep-runs",
                        "--keep-maps", "--verbose"}) {
    EXPECT_NE(help.out.find(o), std::string::npos) << o;
  }
}

}  // namespace
}  // namespace pickplace::apps
