// The swap task end to end at the symbolic level (docs/architecture.md, "The planner and the
// domain"): HPN with the pickplace domain on the shipped swap scene, each primitive applied to the
// ground truth by TruthExecutor. Both goal orders must reach the goal in the true scene; soup first
// must discover, while planning the box's place motion in the now, that the soup can blocks it.
//
// Parking is what made this hard: the right arm reaches only a small patch of table right of the
// cabinet, and two objects parked at once must stand far enough apart that setting one down or
// fetching it does not sweep through the other (planning/README.md, "The pickplace domain").
#include <cstdio>
#include <ctime>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "planning/hpn/hpn.h"
#include "planning/pickplace/domain.h"
#include "planning/pickplace/goal_parser.h"
#include "tests/planning/pickplace/truth_executor.h"
#include "worldmodel/overlap.h"
#include "worldmodel/scene_yaml.h"

namespace pickplace::planning::pickplace {
namespace {

constexpr char kSwapGoal[] = "KIn(thing1, loc_back) ∧ KIn(thing0, loc_front)";

struct SwapRun {
  hpn::HpnResult result;
  DomainStats stats;
  std::vector<std::string> log;
  std::vector<std::string> collisions;
  worldmodel::Scene final_scene;
  double cpu_s = 0.0;
};

SwapRun RunSwap(GoalOrder order) {
  SwapRun run;
  const worldmodel::Scene scene = worldmodel::LoadScene(PICKPLACE_DATASETS_DIR "/scenes/swap.yaml");
  testing::TruthExecutor executor(scene);
  const std::vector<hpn::Fluent> written = ParseGoalFluents(kSwapGoal);
  DomainParams params;
  params.placement_order = PlacementOrder(written, order);
  const hpn::Domain domain = MakePickPlaceDomain(params, &run.stats);
  hpn::Hpn hpn(domain);
  const hpn::Goal goal(written);
  ValidateGoal(goal, executor.world());
  const std::clock_t start = std::clock();
  run.result = hpn.Run(goal, executor);
  run.cpu_s = static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC;
  run.log = executor.log();
  run.collisions = executor.collisions();
  run.final_scene = executor.scene();
  return run;
}

// The goal in the true scene, by the scene's own shapes and regions (world frame): each object
// overlaps its goal region.
bool TrulyIn(const worldmodel::Scene& scene, const std::string& object, const std::string& region) {
  const worldmodel::SceneObject* o = scene.FindObject(object);
  const worldmodel::Region* r = scene.FindRegion(region);
  return o != nullptr && r != nullptr && worldmodel::Overlaps(o->shape, worldmodel::Shape(r->box));
}

// The places of the run, in order: "thing1 -> park_b:thing1".
std::vector<std::string> Places(const std::vector<std::string>& log) {
  std::vector<std::string> out;
  for (const auto& line : log) {
    if (line.rfind("Place(", 0) != 0) continue;
    const std::size_t comma = line.find(", ");
    out.push_back(line.substr(6, comma - 6) + " -> " +
                  line.substr(comma + 2, line.size() - comma - 3));
  }
  return out;
}

bool IsGoalPlace(const std::string& place, const std::string& object, const std::string& region) {
  return place == object + " -> " + region;
}

bool IsParking(const std::string& place, const std::string& object) {
  return place.rfind(object + " -> ", 0) == 0 && place.find("loc_") == std::string::npos;
}

void Report(const char* name, const SwapRun& run) {
  const hpn::HpnStatistics& s = run.result.stats;
  const double motion = run.stats.motion_cpu_s + run.stats.planner_build_cpu_s;
  std::printf(
      "[swap %s] %s, %d primitives, %d replans, %d refinements, %d searches, %d expansions\n"
      "[swap %s] planning CPU %.2f s (searches, all levels) = task search %.2f s + motion "
      "planning %.2f s (PlanPick/PlanPlace %.2f s, %d planners built %.2f s) + parking %.2f s; "
      "Holds %.3f s wall; whole run CPU %.2f s\n"
      "[swap %s] suggestor streams %d opened, %d from the engine's cache; motions %d planned, %d "
      "from the world memo; parking spots %d examined, %d offered; Holds %d evaluated, %d cached\n",
      name, run.result.success ? "success" : run.result.reason.c_str(), s.primitives, s.replans,
      s.refinements, s.search.searches, s.search.expansions, name, s.search.cpu_time_s,
      s.search.cpu_time_s - motion - run.stats.parking_cpu_s, motion, run.stats.motion_cpu_s,
      run.stats.planners_built, run.stats.planner_build_cpu_s, run.stats.parking_cpu_s,
      s.search.holds_time_s, run.cpu_s, name, s.search.suggestor_calls,
      s.search.suggestor_cache_hits, run.stats.motions_planned, run.stats.motion_memo_hits,
      run.stats.parking_spots_examined, run.stats.parking_spots_offered, s.search.holds_evaluations,
      s.search.holds_cache_hits);
  std::string places;
  for (const auto& p : Places(run.log)) places += "\n    " + p;
  std::printf("[swap %s] places:%s\n", name, places.c_str());
  const auto& pr = run.stats.parking_rejected;
  std::printf(
      "[swap %s] parking rejections: off table %d, occupied %d, no headroom %d, avoided %d, "
      "unreachable %d\n",
      name, pr.off_table, pr.occupied, pr.no_headroom, pr.in_avoided_zone, pr.unreachable);
  for (const auto& r : run.result.replans)
    std::printf("[swap %s] replan: %s\n", name, r.reason.c_str());
  for (const auto& line : run.stats.log) std::printf("[swap %s] motion: %s\n", name, line.c_str());
}

const SwapRun& BoxFirst() {
  static const SwapRun* run = new SwapRun(RunSwap(GoalOrder::kAsWritten));
  return *run;
}

const SwapRun& SoupFirst() {
  static const SwapRun* run = new SwapRun(RunSwap(GoalOrder::kReversed));
  return *run;
}

TEST(SwapTest, BoxFirstTakesBothOutThenBoxToTheBackThenCanToTheFront) {
  const SwapRun& run = BoxFirst();
  Report("box-first", run);
  ASSERT_TRUE(run.result.success) << run.result.reason;
  EXPECT_TRUE(TrulyIn(run.final_scene, "thing1", "loc_back"));
  EXPECT_TRUE(TrulyIn(run.final_scene, "thing0", "loc_front"));
  EXPECT_TRUE(run.collisions.empty()) << run.collisions.front();
  const std::vector<std::string> places = Places(run.log);
  ASSERT_EQ(places.size(), 4u);
  // Both out (in either order) to parking spaces, then the box to the back, then the can.
  EXPECT_TRUE((IsParking(places[0], "thing1") && IsParking(places[1], "thing0")) ||
              (IsParking(places[0], "thing0") && IsParking(places[1], "thing1")))
      << places[0] << "; " << places[1];
  EXPECT_TRUE(IsGoalPlace(places[2], "thing1", "loc_back")) << places[2];
  EXPECT_TRUE(IsGoalPlace(places[3], "thing0", "loc_front")) << places[3];
  EXPECT_EQ(run.log.front(), "Scan");
}

TEST(SwapTest, SoupFirstDiscoversTheCanInTheBoxsWay) {
  const SwapRun& run = SoupFirst();
  Report("soup-first", run);
  ASSERT_TRUE(run.result.success) << run.result.reason;
  EXPECT_TRUE(TrulyIn(run.final_scene, "thing1", "loc_back"));
  EXPECT_TRUE(TrulyIn(run.final_scene, "thing0", "loc_front"));
  EXPECT_TRUE(run.collisions.empty()) << run.collisions.front();
  const std::vector<std::string> places = Places(run.log);
  // Box out, can to the front; the box put down, the can out, box to the back, can to the front.
  ASSERT_EQ(places.size(), 6u);
  EXPECT_TRUE(IsParking(places[0], "thing1")) << places[0];
  EXPECT_TRUE(IsGoalPlace(places[1], "thing0", "loc_front")) << places[1];
  EXPECT_TRUE(IsParking(places[2], "thing1")) << places[2];
  EXPECT_TRUE(IsParking(places[3], "thing0")) << places[3];
  EXPECT_TRUE(IsGoalPlace(places[4], "thing1", "loc_back")) << places[4];
  EXPECT_TRUE(IsGoalPlace(places[5], "thing0", "loc_front")) << places[5];
  // The discovery: planning the box's place into loc_back in the now, with the can in front,
  // names the can, and the refinement of that Place plans a Clear of its motion.
  bool named = false;
  for (const auto& line : run.stats.log) {
    named = named || (line.rfind("place thing1 in loc_back", 0) == 0 &&
                      line.find("through thing0") != std::string::npos);
  }
  EXPECT_TRUE(named);
  bool cleared = false;
  for (const auto& node : run.result.tree.nodes()) {
    cleared = cleared || node.op.rfind("Clear(PlaceMotion(thing1)", 0) == 0;
  }
  EXPECT_TRUE(cleared);
}

}  // namespace
}  // namespace pickplace::planning::pickplace
