// `pickplace run` end to end, as a user runs it: the swap task in both orders on the shipped
// scene, checked through report.json (read with yaml-cpp, a JSON superset parser) and the files
// it writes; and its usage errors.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "tests/support/run_command.h"

namespace pickplace::apps {
namespace {

namespace fs = std::filesystem;

using Result = testing::CommandResult;

Result RunCmd(const std::string& args) {
  return testing::RunCommand(std::string(PICKPLACE_BIN) + " run " + args);
}

class RunCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           (std::string("pickplace_run_") +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// The index of the last primitive named `name` on `object` (and `region`), or -1.
int LastIndex(const YAML::Node& primitives, const std::string& name, const std::string& object,
              const std::string& region = "") {
  int last = -1;
  for (std::size_t i = 0; i < primitives.size(); ++i) {
    const YAML::Node p = primitives[i];
    if (p["name"].as<std::string>() != name) continue;
    if (!p["object"] || p["object"].as<std::string>() != object) continue;
    if (!region.empty() && (!p["region"] || p["region"].as<std::string>() != region)) continue;
    last = static_cast<int>(i);
  }
  return last;
}

// Checks a successful swap's report and outputs; returns the report.
YAML::Node CheckSwap(const fs::path& dir, const Result& r) {
  EXPECT_EQ(r.status, 0) << r.out.substr(r.out.size() > 3000 ? r.out.size() - 3000 : 0);
  for (const char* f : {"report.json", "plan_tree.dot", "plan_tree.svg", "execution.gif",
                        "before/collision_map.pcd", "before/collision_map.png",
                        "after/collision_map.pcd", "after/collision_map.png"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  const YAML::Node report = YAML::LoadFile((dir / "report.json").string());
  EXPECT_TRUE(report["success"].as<bool>());
  EXPECT_TRUE(report["truth"]["goal_holds"].as<bool>());
  EXPECT_EQ(report["truth"]["forbidden_collisions"].as<int>(), 0);
  EXPECT_TRUE(report["final_world"]["goal_holds"].as<bool>());
  // Every fluent was checked in the truth, each planner id standing for the scene's object.
  for (const auto& f : report["truth"]["fluents"]) {
    EXPECT_TRUE(f["checked"].as<bool>());
    EXPECT_TRUE(f["holds"].as<bool>()) << f["fluent"].as<std::string>();
    EXPECT_EQ(f["true_object"].as<std::string>(), f["object"].as<std::string>());
  }
  const YAML::Node primitives = report["primitives"];
  EXPECT_GE(primitives.size(), 8u);
  EXPECT_EQ(primitives[0]["name"].as<std::string>(), "Scan");
  // Both objects end where the goal puts them, by their last places; each was looked at after.
  const int box_home = LastIndex(primitives, "Place", "thing1", "loc_back");
  const int can_home = LastIndex(primitives, "Place", "thing0", "loc_front");
  EXPECT_GE(box_home, 0);
  EXPECT_GE(can_home, 0);
  EXPECT_GT(LastIndex(primitives, "Look", "thing1"), box_home);
  EXPECT_GT(LastIndex(primitives, "Look", "thing0"), can_home);
  for (const char* key : {"task", "motion", "perception", "total"}) {
    EXPECT_GE(report["planning_time_s"][key].as<double>(), 0.0) << key;
  }
  const double total = report["planning_time_s"]["total"].as<double>();
  const double sum = report["planning_time_s"]["task"].as<double>() +
                     report["planning_time_s"]["motion"].as<double>() +
                     report["planning_time_s"]["perception"].as<double>();
  EXPECT_NEAR(total, sum, 1e-4);  // each printed to 6 significant digits
  EXPECT_GT(report["outputs"]["animation_frames"].as<int>(), 10);
  return report;
}

// The main job end to end on perceived worlds, seed 1 (box first reaches the goal with each of the
// seeds 1-5; see docs/ROADMAP.md). Skipped under AddressSanitizer: its slowdown runs the
// motion planners into their time limits, and the run is no longer the seed's run.
TEST_F(RunCommandTest, SwapBoxFirstExecutesToTheGoalInTheTrueWorld) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "timing-dependent under AddressSanitizer";
#endif
  const Result r = RunCmd("--out " + dir_.string() + " --seed 1");
  const YAML::Node report = CheckSwap(dir_, r);
  EXPECT_EQ(report["order"].as<std::string>(), "box-first");
  const YAML::Node primitives = report["primitives"];
  // Box first: both out of the compartment, the box to the back before the can to the front;
  // the box's final place comes after the can's first pick (the can had to leave first).
  EXPECT_LT(LastIndex(primitives, "Place", "thing1", "loc_back"),
            LastIndex(primitives, "Place", "thing0", "loc_front"));
  int first_can_pick = -1;
  for (std::size_t i = 0; i < primitives.size() && first_can_pick < 0; ++i) {
    if (primitives[i]["name"].as<std::string>() == "Pick" &&
        primitives[i]["object"].as<std::string>() == "thing0") {
      first_can_pick = static_cast<int>(i);
    }
  }
  EXPECT_GE(first_can_pick, 0);
  EXPECT_LT(first_can_pick, LastIndex(primitives, "Place", "thing1", "loc_back"));
  EXPECT_NE(r.out.find("executing"), std::string::npos);  // progress on the terminal
  // The counts the closing note quotes: suggestor calls and overlap checks, made and cached.
  const YAML::Node st = report["statistics"];
  EXPECT_GT(st["suggestor_calls"].as<int>(), 0);
  EXPECT_GT(st["suggestor_cache_hits"].as<int>(), 0);
  EXPECT_GT(st["holds_cache_hits"].as<int>(), 0);
  EXPECT_GT(st["swept_overlaps_computed"].as<int>(), 0);
  EXPECT_GT(st["swept_overlaps_cached"].as<int>(), 0);
  EXPECT_GT(st["planners_built"].as<int>(), 0);
}

// Soup first (seed 4; seeds 1-5 all reach the goal, docs/ROADMAP.md): box out, can to the front;
// the box's place motion into loc_back then passes through the can (the discovery, a Clear of
// that motion in the plan tree), so the box is put down again, the can taken out, the box goes to
// the back and the can to the front once more. Skipped under AddressSanitizer, as above.
TEST_F(RunCommandTest, SwapSoupFirstDiscoversTheCanInTheWayAndStillSucceeds) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "timing-dependent under AddressSanitizer";
#endif
  const Result r = RunCmd("--out " + dir_.string() + " --order soup-first --seed 4");
  const YAML::Node report = CheckSwap(dir_, r);
  EXPECT_EQ(report["order"].as<std::string>(), "soup-first");
  // What was placed where, in order.
  std::vector<std::string> places;
  for (const auto& p : report["primitives"]) {
    if (p["name"].as<std::string>() != "Place") continue;
    const std::string region = p["region"].as<std::string>();
    const std::string where = region == "loc_front" || region == "loc_back" ? region : "parked";
    places.push_back(p["object"].as<std::string>() + " " + where);
  }
  const auto first = [&](const std::string& what) {
    return std::find(places.begin(), places.end(), what) - places.begin();
  };
  const auto last = [&](const std::string& what) {
    return places.rend() - std::find(places.rbegin(), places.rend(), what) - 1;
  };
  // The can reaches the front before the box is home, and again at the end: it had to leave.
  EXPECT_EQ(std::count(places.begin(), places.end(), "thing0 loc_front"), 2);
  EXPECT_LT(first("thing0 loc_front"), first("thing1 loc_back"));
  EXPECT_LT(first("thing1 loc_back"), last("thing0 loc_front"));
  // After the can first reached the front, the box was put down again and the can taken out.
  const long front = first("thing0 loc_front");
  EXPECT_GT(last("thing1 parked"), front);
  EXPECT_GT(last("thing0 parked"), front);
  EXPECT_EQ(places.back(), "thing0 loc_front");
  // The plan tree shows where: a Clear of the box's place motion.
  std::ifstream dot(dir_ / "plan_tree.dot");
  const std::string tree((std::istreambuf_iterator<char>(dot)), std::istreambuf_iterator<char>());
  EXPECT_NE(tree.find("Clear(PlaceMotion(thing1)"), std::string::npos);
}

TEST_F(RunCommandTest, UsageErrorsExitTwoWithAReason) {
  Result r = RunCmd("--order sideways --out " + dir_.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("--order"), std::string::npos) << r.out;
  r = RunCmd("--goal 'KIn(thing1 loc_back)' --out " + dir_.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("--goal"), std::string::npos) << r.out;
  r = RunCmd("--help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("--scene"), std::string::npos);
}

TEST_F(RunCommandTest, AGoalNamingAnUnknownRegionFailsWithOneLine) {
  const Result r =
      RunCmd("--goal 'KIn(thing1, nowhere)' --no-animation --quiet --out " + dir_.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("nowhere"), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
}

}  // namespace
}  // namespace pickplace::apps
