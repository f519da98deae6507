#include "pipeline/perception.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "drivers/pcd/recording.h"
#include "drivers/sim/simulated_pr2.h"
#include "pipeline/scene_comparison.h"
#include "worldmodel/scene_yaml.h"

namespace pickplace::pipeline {
namespace {

std::string Datasets() { return PICKPLACE_DATASETS_DIR; }

worldmodel::Scene LoadShipped(const std::string& name) {
  return worldmodel::LoadScene(Datasets() + "/scenes/" + name + ".yaml");
}

SensorFrame Simulate(const worldmodel::Scene& scene, std::uint64_t seed) {
  drivers::sim::SimulatedPr2 robot(scene, drivers::sim::SensorSimParams{}, seed);
  return robot.Sense();
}

// The acceptance: table height and front edge within 1 cm, cabinet walls within 2 cm,
// both objects' centres within 1 cm with the right shapes.
void ExpectAccurate(const PerceptionResult& r, const worldmodel::Scene& scene) {
  ASSERT_TRUE(r.world.table.has_value());
  ASSERT_TRUE(r.world.cabinet.has_value());
  const SceneComparison c = CompareWithScene(r.world, scene);
  ASSERT_TRUE(c.table_height_error.has_value());
  EXPECT_LT(*c.table_height_error, 0.01);
  EXPECT_LT(*c.front_edge_error, 0.01);
  EXPECT_EQ(c.cabinet_parts.size(), 4u);
  for (const auto& part : c.cabinet_parts) EXPECT_LT(part.error, 0.02) << part.id;
  ASSERT_EQ(c.objects.size(), 2u);
  for (const auto& o : c.objects) {
    EXPECT_EQ(o.found_id, o.true_id) << o.true_id;
    EXPECT_LT(o.centre_error, 0.01) << o.true_id;
    EXPECT_TRUE(o.same_shape) << o.true_id;
  }
  EXPECT_EQ(r.world.objects.size(), 2u);
}

TEST(PerceptionTest, ShippedSwapRecordingGivesTheTrueWorld) {
  const drivers::Recording rec = drivers::ReadRecording(Datasets() + "/recordings/swap");
  Perception perception;
  const PerceptionResult r = perception.Update(rec.frames.at(0));
  ExpectAccurate(r, LoadShipped("swap"));
  // The can is round, the box is not, and both stand on the table with their tops 3-9 cm up.
  const auto* can = r.world.FindObject("thing0");
  const auto* box = r.world.FindObject("thing1");
  ASSERT_NE(can, nullptr);
  ASSERT_NE(box, nullptr);
  EXPECT_TRUE(can->cylinder.has_value());
  EXPECT_NEAR(can->cylinder->radius(), 0.033, 0.005);
  EXPECT_FALSE(box->cylinder.has_value());
  EXPECT_EQ(can->support, "table");
  EXPECT_GT(box->top_above_support_m, 0.03);
  EXPECT_LT(box->top_above_support_m, 0.09);
  // Every cabinet part was measured by points, none only assumed.
  for (const auto& part : r.world.cabinet->parts) EXPECT_TRUE(part.measured) << part.id;
  // The collision map has all three layers; layer 1 is the table, 4 cabinet parts, 2 objects.
  EXPECT_EQ(r.world.collision_map.known_objects().size(), 7u);
  EXPECT_GT(r.world.collision_map.stereo_voxel_count(), 0u);
  EXPECT_GT(r.world.collision_map.laser_cell_count(), 0u);
  EXPECT_GT(r.timings.total_ms, 0.0);
}

TEST(PerceptionTest, SecondSeedIsAsAccurate) {
  const worldmodel::Scene scene = LoadShipped("swap");
  Perception perception;
  ExpectAccurate(perception.Update(Simulate(scene, 2)), scene);
}

TEST(PerceptionTest, TheShelfIsNeverTheTableEvenWhenItIsTheLargestPlane) {
  const worldmodel::Scene scene = LoadShipped("swap_shelf_view");
  Perception perception;
  const PerceptionResult r = perception.Update(Simulate(scene, 1));
  // The largest horizontal plane in view is the shelf, 27 cm above the table.
  ASSERT_GE(r.segmentation.planes.size(), 2u);
  const auto& largest = r.segmentation.planes.front();
  ASSERT_TRUE(r.world.table.has_value());
  EXPECT_NEAR(largest.height_m - r.world.table->height_m, 0.27, 0.01);
  for (const auto& p : r.segmentation.planes) EXPECT_LE(p.samples, largest.samples);
  ExpectAccurate(r, scene);
}

TEST(PerceptionTest, ObjectsKeepTheirIdsAcrossUpdatesAndAMovedOneGetsANewId) {
  worldmodel::Scene scene = LoadShipped("swap");
  Perception perception;
  const auto first = perception.Update(Simulate(scene, 1));
  const auto second = perception.Update(Simulate(scene, 5));
  ASSERT_EQ(second.world.objects.size(), 2u);
  for (const auto& o : first.world.objects) {
    const auto* again = second.world.FindObject(o.id);
    ASSERT_NE(again, nullptr) << o.id;
    EXPECT_LT((again->box.center() - o.box.center()).norm(), 0.01);
  }
  // Move the box 12 cm to the right inside the compartment: it is a new object; the can stays.
  for (auto& o : scene.objects) {
    if (o.id == "thing1") {
      auto X = worldmodel::PoseOf(o.shape);
      X.translation().y() -= 0.12;
      o.shape = worldmodel::WithPose(o.shape, X);
    }
  }
  const auto third = perception.Update(Simulate(scene, 6));
  ASSERT_EQ(third.world.objects.size(), 2u);
  ASSERT_NE(third.world.FindObject("thing0"), nullptr);
  EXPECT_TRUE(third.world.FindObject("thing0")->cylinder.has_value());
  EXPECT_EQ(third.world.FindObject("thing1"), nullptr);
  ASSERT_NE(third.world.FindObject("thing2"), nullptr);
}

TEST(PerceptionTest, AFrameWithoutATableSaysSoAndDoesNotCrash) {
  worldmodel::Scene scene = LoadShipped("swap");
  scene.robot.head_tilt = -0.45;  // looking over the cabinet at nothing
  scene.robot.head_pan = 1.2;
  Perception perception;
  const auto r = perception.Update(Simulate(scene, 1));
  EXPECT_FALSE(r.world.table.has_value());
  EXPECT_TRUE(r.world.objects.empty());
  ASSERT_FALSE(r.world.notes.empty());
  EXPECT_NE(r.world.notes.front().find("no table"), std::string::npos) << r.world.notes.front();
}

TEST(PerceptionTest, EmptyAndAllNaNCloudsGiveAnEmptyWorld) {
  Perception perception;
  SensorFrame empty;
  const auto r = perception.Update(empty);
  EXPECT_FALSE(r.world.table.has_value());
  EXPECT_FALSE(r.world.notes.empty());
  SensorFrame nan_frame;
  nan_frame.stereo.width = 64;
  nan_frame.stereo.height = 48;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  nan_frame.stereo.points.assign(64 * 48, Eigen::Vector3f(nan, nan, nan));
  const auto n = perception.Update(nan_frame);
  EXPECT_FALSE(n.world.table.has_value());
  EXPECT_EQ(n.world.collision_map.stereo_voxel_count(), 0u);
}

TEST(PerceptionTest, ACloudInTheWrongFrameSaysSo) {
  // The swap stereo frame with its VIEWPOINT lost: camera-frame points taken as base_link.
  SensorFrame frame = Simulate(LoadShipped("swap"), 1);
  frame.stereo.X_base_sensor = Eigen::Isometry3d::Identity() * Eigen::Translation3d(0, 0, -3.0);
  Perception perception;
  const auto r = perception.Update(frame);
  EXPECT_FALSE(r.world.table.has_value());
  ASSERT_FALSE(r.world.notes.empty());
  bool says_viewpoint = false;
  for (const auto& n : r.world.notes) says_viewpoint |= n.find("VIEWPOINT") != std::string::npos;
  EXPECT_TRUE(says_viewpoint);
}

TEST(PerceptionTest, InconsistentCloudsAndParametersThrow) {
  Perception perception;
  SensorFrame bad;
  bad.stereo.width = 10;
  bad.stereo.height = 1;  // but no points
  EXPECT_THROW(perception.Update(bad), std::invalid_argument);
  PerceptionParams p;
  p.crop_min = p.crop_max;
  EXPECT_THROW(Perception{p}, std::invalid_argument);
}

}  // namespace
}  // namespace pickplace::pipeline
