#include "pipeline/perception.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "drivers/pcd/recording.h"
#include "drivers/sim/simulated_pr2.h"
#include "pipeline/cloud_thinning.h"
#include "pipeline/scene_comparison.h"
#include "segmentation/tabletop_segmenter.h"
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

// A stereo frame that is all hole after one that saw the scene, the laser sweep kept: the table
// and cabinet of the first frame are kept, said in a note, and their laser returns stay theirs
// (in trial run 167 of seed 1 such a frame dropped them, every table-top return in the cabinet
// became a laser-layer obstacle and no placement into it was free). A box 5 mm above the table
// top in the cabinet, where nothing stands, is free; without the rule the world has no table and
// the box meets laser cells.
TEST(PerceptionTest, AFrameWithoutATableKeepsTheTableAndCabinetOfTheLastOne) {
  const SensorFrame seen = Simulate(LoadShipped("swap"), 1);
  SensorFrame hole = seen;
  hole.laser.reset();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (auto& p : hole.stereo.points) p = Eigen::Vector3f(nan, nan, nan);
  const auto after_hole = [&](bool keep) {
    PerceptionParams params;
    params.keep_unseen_furniture = keep;
    Perception perception(params);
    const PerceptionResult first = perception.Update(seen);
    EXPECT_TRUE(first.world.table.has_value());
    EXPECT_TRUE(first.world.cabinet.has_value());
    return perception.Update(hole);
  };
  const auto hits_at = [](const PerceptionResult& r, double x, double y) {
    worldmodel::CollisionExceptions except;
    except.ignore_stereo_points = true;
    const worldmodel::OrientedBox probe(
        Eigen::Isometry3d(Eigen::Translation3d(x, y, 0.699 + 0.005 + 0.03)),
        Eigen::Vector3d::Constant(0.03));
    return r.world.collision_map.CheckBox(probe, except);
  };
  const PerceptionResult kept = after_hole(true);
  ASSERT_TRUE(kept.world.table.has_value());
  ASSERT_TRUE(kept.world.cabinet.has_value());
  EXPECT_NEAR(kept.world.table->height_m, 0.699, 0.005);
  EXPECT_EQ(kept.world.cabinet->parts.size(), 4u);
  EXPECT_TRUE(std::any_of(kept.world.notes.begin(), kept.world.notes.end(), [](const auto& n) {
    return n.find("table and cabinet of the last frame that found them are kept") !=
           std::string::npos;
  }));
  EXPECT_FALSE(hits_at(kept, 0.80, -0.32).has_value());

  const PerceptionResult dropped = after_hole(false);
  EXPECT_FALSE(dropped.world.table.has_value());
  const auto hit = hits_at(dropped, 0.80, -0.32);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->layer, worldmodel::CollisionLayer::kLaserPoints);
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

TEST(PerceptionTest, ThinCloudKeepsEveryKthRowAndColumnOrPoint) {
  worldmodel::PointCloud grid;
  grid.width = 10;
  grid.height = 7;
  for (int r = 0; r < 7; ++r) {
    for (int c = 0; c < 10; ++c) {
      grid.points.emplace_back(c, r, 1.0f);
      grid.colours.push_back({std::uint8_t(c), std::uint8_t(r), 0});
    }
  }
  grid.X_base_sensor.translation() = Eigen::Vector3d(1, 2, 3);
  worldmodel::PointCloud out;
  // 70 points to at most 20: k = 2 keeps 5 x 4 = 20.
  EXPECT_EQ(ThinCloud(grid, 20, out), 2u);
  ASSERT_EQ(out.width, 5u);
  ASSERT_EQ(out.height, 4u);
  ASSERT_EQ(out.size(), 20u);
  out.Validate();
  EXPECT_EQ(out.points[5 + 2], Eigen::Vector3f(4, 2, 1));  // row 1, column 2 of the thinned grid
  EXPECT_EQ(out.colours[5 + 2].r, 4);
  EXPECT_TRUE(out.X_base_sensor.isApprox(grid.X_base_sensor));
  // 70 to at most 19: k = 2 is not enough, k = 3 keeps 4 x 3.
  EXPECT_EQ(ThinCloud(grid, 19, out), 3u);
  EXPECT_EQ(out.size(), 12u);
  EXPECT_EQ(ThinCloud(grid, 70, out), 1u);
  EXPECT_EQ(out.size(), 70u);
  worldmodel::PointCloud line = grid;
  line.width = 70;
  line.height = 1;
  EXPECT_EQ(ThinCloud(line, 30, out), 3u);
  ASSERT_EQ(out.size(), 24u);
  EXPECT_EQ(out.points[1], line.points[3]);
  EXPECT_THROW(ThinCloud(grid, 0, out), std::invalid_argument);
}

TEST(PerceptionTest, AnOversizedCloudIsThinnedAndStillGivesTheTrueWorld) {
  const drivers::Recording rec = drivers::ReadRecording(Datasets() + "/recordings/swap");
  SensorFrame frame = rec.frames.at(0);
  frame.stereo = ResampleOrganized(frame.stereo, 1600, 1200);  // 1.92 M points
  Perception perception;
  const PerceptionResult r = perception.Update(frame);
  EXPECT_EQ(r.stereo_thinning, 2u);
  EXPECT_EQ(r.segmentation.stereo_labels.size(), 800u * 600u);
  bool said = false;
  for (const auto& n : r.world.notes)
    said |= n.find("thinned to every 2nd row") != std::string::npos;
  EXPECT_TRUE(said);
  ExpectAccurate(r, LoadShipped("swap"));
}

TEST(PerceptionTest, ACloudFarOutsideTheWorkspaceSaysWhereItIs) {
  SensorFrame frame = Simulate(LoadShipped("swap"), 1);
  frame.stereo.X_base_sensor.pretranslate(Eigen::Vector3d(50.0, 0.0, 0.0));
  frame.laser.reset();
  Perception perception;
  const auto r = perception.Update(frame);
  EXPECT_FALSE(r.world.table.has_value());
  EXPECT_TRUE(r.world.objects.empty());
  ASSERT_FALSE(r.world.notes.empty());
  EXPECT_EQ(r.world.notes.front().rfind("no table in view: all ", 0), 0u) << r.world.notes.front();
  EXPECT_NE(r.world.notes.front().find("the nearest is 5"), std::string::npos);
  EXPECT_EQ(r.world.collision_map.stereo_voxel_count(), 0u);
}

TEST(PerceptionTest, AnEmptyCabinetSaysThereIsNothingToMove) {
  worldmodel::Scene scene = LoadShipped("swap");
  std::vector<worldmodel::SceneObject> books;
  for (const auto& o : scene.objects) {
    if (!o.movable) books.push_back(o);
  }
  scene.objects = books;
  Perception perception;
  const auto r = perception.Update(Simulate(scene, 1));
  ASSERT_TRUE(r.world.table.has_value());
  ASSERT_TRUE(r.world.cabinet.has_value());
  EXPECT_TRUE(r.world.objects.empty());
  bool said = false;
  for (const auto& n : r.world.notes) said |= n.rfind("no movable objects", 0) == 0;
  EXPECT_TRUE(said);
  // The full scene says nothing of the kind.
  Perception full;
  for (const auto& n : full.Update(Simulate(LoadShipped("swap"), 1)).world.notes) {
    EXPECT_EQ(n.find("no movable objects"), std::string::npos) << n;
  }
}

// Segment on a cloud of 16 VGA frames' pixels (four times the limit) samples it twice as coarsely,
// labels every point, and finds what it finds at 640 x 480.
TEST(PerceptionTest, SegmentSamplesAnOversizedCloudMoreCoarsely) {
  const drivers::Recording rec = drivers::ReadRecording(Datasets() + "/recordings/swap");
  segmentation::SegmentationParams params;
  params.frame = segmentation::WorkFrame::kBase;
  params.table.up = Eigen::Vector3d::UnitZ();
  const auto vga = segmentation::Segment(rec.frames.at(0).stereo, params);
  const worldmodel::PointCloud big = ResampleOrganized(rec.frames.at(0).stereo, 2560, 1920);
  const auto r = segmentation::Segment(big, params);
  ASSERT_EQ(r.status, segmentation::SegmentationStatus::kOk);
  EXPECT_EQ(r.labels.size(), big.size());
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_NE(r.notes[0].find("sampled every 4 x 4 pixels (2 times coarser)"), std::string::npos)
      << r.notes[0];
  EXPECT_TRUE(vga.notes.empty());
  EXPECT_EQ(r.objects.size(), vga.objects.size());
  ASSERT_TRUE(r.table && vga.table);
  EXPECT_NEAR(r.table->height_m, vga.table->height_m, 0.003);
  params.max_organized_points = 0;  // off: as many samples as the pixels ask for
  EXPECT_TRUE(segmentation::Segment(ResampleOrganized(rec.frames.at(0).stereo, 1280, 960), params)
                  .notes.empty());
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
