#include "executive/trials.h"

#include <gtest/gtest.h>

#include "executive/reports.h"
#include "worldmodel/scene_yaml.h"

namespace pickplace::executive {
namespace {

TrialsConfig Series() {
  TrialsConfig c;
  c.base = worldmodel::LoadScene(std::string(PICKPLACE_DATASETS_DIR) + "/scenes/swap.yaml");
  c.faults = {FaultKinds().begin(), FaultKinds().end()};
  c.seed = 7;
  return c;
}

TEST(TrialsTest, ARunIsDrawnFromTheSeriesSeedAndItsNumberAlone) {
  TrialsConfig a = Series();
  TrialsConfig b = Series();
  b.first_run = 5;
  b.runs = 1;
  const TrialRun ra = DrawTrialRun(a, 5), rb = DrawTrialRun(b, 5);
  EXPECT_EQ(ra.seed, rb.seed);
  EXPECT_EQ(ra.scheduled, rb.scheduled);
  ASSERT_EQ(ra.variation.objects.size(), rb.variation.objects.size());
  for (std::size_t i = 0; i < ra.variation.objects.size(); ++i) {
    EXPECT_EQ(ra.variation.objects[i].dx_m, rb.variation.objects[i].dx_m);
    EXPECT_EQ(ra.variation.objects[i].dyaw_rad, rb.variation.objects[i].dyaw_rad);
  }
  EXPECT_EQ(ra.dir, "run_005");
  // Another run, another seed; another series seed, another run 5.
  EXPECT_NE(DrawTrialRun(a, 6).seed, ra.seed);
  TrialsConfig c = Series();
  c.seed = 8;
  EXPECT_NE(DrawTrialRun(c, 5).seed, ra.seed);
}

TEST(TrialsTest, RunsAlternateOrdersAndStayInTheirRegions) {
  const TrialsConfig c = Series();
  EXPECT_EQ(DrawTrialRun(c, 0).task.order, "box-first");
  EXPECT_EQ(DrawTrialRun(c, 1).task.order, "soup-first");
  for (std::uint64_t i = 0; i < 20; ++i) {
    const TrialRun r = DrawTrialRun(c, i);
    ASSERT_EQ(r.variation.objects.size(), 2u);  // the can and the box; books do not move
    for (const auto& ov : r.variation.objects) {
      EXPECT_LE(std::abs(ov.dx_m), c.max_shift_m);
      EXPECT_LE(std::abs(ov.dyaw_rad), c.max_yaw_rad);
      EXPECT_FALSE(ov.region.empty());
      const worldmodel::SceneObject* o = r.task.scene.FindObject(ov.id);
      ASSERT_NE(o, nullptr);
      bool inside = false;
      for (const auto& reg : r.task.scene.regions) {
        if (reg.name == ov.region)
          inside = reg.box.Contains(worldmodel::PoseOf(o->shape).translation());
      }
      EXPECT_TRUE(inside) << "run " << i << " " << ov.id;
    }
  }
}

TEST(TrialsTest, NoFaultsAreScheduledWhenNoneAreEnabled) {
  TrialsConfig c = Series();
  c.faults.clear();
  for (std::uint64_t i = 0; i < 20; ++i) {
    const TrialRun r = DrawTrialRun(c, i);
    EXPECT_TRUE(r.scheduled.empty());
    EXPECT_EQ(r.task.corrupt_motion, 0);
  }
  // Enabling faults changes no run's variation: every kind draws its numbers either way.
  const TrialsConfig all = Series();
  EXPECT_EQ(DrawTrialRun(c, 3).variation.settle_error_m,
            DrawTrialRun(all, 3).variation.settle_error_m);
}

TEST(TrialsTest, TheSummaryCountsRunsOrdersAndFaults) {
  const TrialsConfig c = Series();
  std::vector<TrialResult> results(3);
  for (int i = 0; i < 3; ++i) results[i].run = DrawTrialRun(c, i);
  results[0].outcome.success = true;
  results[1].outcome.success = false;
  results[1].outcome.reason = "no plan";
  results[1].outcome.collisions_with_fixed = 2;
  results[2].outcome.success = true;
  results[0].run.scheduled = {{"slip", 1}};
  results[0].fired_kinds = {"slip"};
  results[1].run.scheduled = {{"slip", 2}, {"stop", 3}};
  results[1].fired_kinds = {"stop"};
  results[2].run.scheduled.clear();
  const TrialsSummary s = Summarize(results);
  EXPECT_EQ(s.runs, 3);
  EXPECT_EQ(s.successes, 2);
  EXPECT_EQ(s.collisions_with_fixed, 2);
  EXPECT_EQ(s.per_order.at("box-first"), std::make_pair(2, 2));
  EXPECT_EQ(s.per_order.at("soup-first"), std::make_pair(1, 0));
  EXPECT_EQ(s.faults.at("slip").injected, 2);
  EXPECT_EQ(s.faults.at("slip").fired, 1);
  EXPECT_EQ(s.faults.at("slip").recovered, 1);
  EXPECT_EQ(s.faults.at("stop").fired, 1);
  EXPECT_EQ(s.faults.at("stop").recovered, 0);
  EXPECT_EQ(s.faults.at("missing_sweep").injected, 0);  // every kind is listed
  ASSERT_EQ(s.failures.size(), 1u);
  EXPECT_EQ(s.failures[0], std::make_pair(1, std::string("no plan")));
  // trials.json carries the records after the summary.
  const std::string json = TrialsJson(c, s, results);
  EXPECT_NE(json.find("\"successes\": 2"), std::string::npos);
  EXPECT_NE(json.find("\"records\""), std::string::npos);
  EXPECT_NE(json.find("\"reason\": \"no plan\""), std::string::npos);
}

}  // namespace
}  // namespace pickplace::executive
