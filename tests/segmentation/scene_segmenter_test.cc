#include "segmentation/scene_segmenter.h"

#include <limits>

#include <gtest/gtest.h>

#include "drivers/sim/simulated_pr2.h"
#include "worldmodel/pose.h"
#include "worldmodel/scene_yaml.h"

namespace pickplace::segmentation {
namespace {

pipeline::SensorFrame SwapFrame(std::uint64_t seed) {
  drivers::sim::SimulatedPr2 robot(
      worldmodel::LoadScene(std::string(PICKPLACE_DATASETS_DIR) + "/scenes/swap.yaml"),
      drivers::sim::SensorSimParams{}, seed);
  return robot.Sense();
}

// A frame of the swap scene with the box (thing1) moved to (x, y) and the head turned to `pan`.
pipeline::SensorFrame SwapFrameWithTheBoxAt(double x, double y, double pan) {
  worldmodel::Scene scene =
      worldmodel::LoadScene(std::string(PICKPLACE_DATASETS_DIR) + "/scenes/swap.yaml");
  for (auto& o : scene.objects) {
    if (o.id != "thing1") continue;
    Eigen::Isometry3d X = worldmodel::PoseOf(o.shape);
    X.translation().x() = x;
    X.translation().y() = y;
    o.shape = worldmodel::WithPose(o.shape, X);
  }
  scene.robot.head_pan = pan;
  drivers::sim::SimulatedPr2 robot(scene, drivers::sim::SensorSimParams{}, 1);
  return robot.Sense();
}

TEST(SceneSegmenterTest, FindsTableCabinetAndTheTwoObjectsWithLabels) {
  const auto frame = SwapFrame(1);
  const SceneSegmentation s = SegmentScene(frame.stereo, &*frame.laser);
  ASSERT_EQ(s.status, SegmentationStatus::kOk);
  ASSERT_TRUE(s.table.has_value());
  EXPECT_NEAR(s.table->height_m, 0.699, 0.005);
  ASSERT_TRUE(s.cabinet.has_value());
  ASSERT_EQ(s.objects.size(), 2u);
  // Numbered back to front: the can (behind) is thing0.
  EXPECT_EQ(s.objects[0].id, "thing0");
  EXPECT_TRUE(s.objects[0].cylinder.has_value());
  EXPECT_EQ(s.objects[1].id, "thing1");
  EXPECT_FALSE(s.objects[1].cylinder.has_value());
  ASSERT_EQ(s.stereo_labels.size(), frame.stereo.size());
  std::size_t counts[4] = {0, 0, 0, 0};
  for (auto l : s.stereo_labels) {
    ASSERT_LE(l, 3u);
    ++counts[l];
  }
  EXPECT_GT(counts[kTableLabel], 10000u);
  EXPECT_GT(counts[kFirstObjectLabel], 300u);
  EXPECT_GT(counts[kFirstObjectLabel + 1], 1000u);
  // Every labelled object point lies in (or next to) its object's box.
  for (std::size_t i = 0; i < s.stereo_labels.size(); ++i) {
    if (s.stereo_labels[i] < kFirstObjectLabel) continue;
    const auto& o = s.objects[s.stereo_labels[i] - kFirstObjectLabel];
    EXPECT_TRUE(o.box.Contains(frame.stereo.PointInBase(i), 0.01)) << i;
  }
}

TEST(SceneSegmenterTest, PreviousIdsAreKeptAndFreedIdsNotReused) {
  const auto frame = SwapFrame(2);
  std::vector<worldmodel::ObjectModel> previous(1);
  previous[0].id = "thing7";  // the box, as an earlier update named it
  previous[0].box = worldmodel::OrientedBox(
      Eigen::Isometry3d(Eigen::Translation3d(0.74, -0.17, 0.737)), {0.025, 0.035, 0.0375});
  worldmodel::ObjectModel gone;
  gone.id = "thing0";  // an object no longer in view: its id must not be reused
  gone.box = worldmodel::OrientedBox(Eigen::Isometry3d(Eigen::Translation3d(0.7, 0.5, 0.74)),
                                     {0.02, 0.02, 0.03});
  previous.push_back(gone);
  const SceneSegmentation s = SegmentScene(frame.stereo, &*frame.laser, {}, previous);
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.objects[1].id, "thing7");
  EXPECT_EQ(s.objects[0].id, "thing1");
}

// A box dropped at the table's front edge (x = 0.62) hangs 2 cm over it: its points beyond the
// edge are its own, and the box is fitted where it stands, not cut at the edge and pushed back.
TEST(SceneSegmenterTest, AnObjectHangingOverTheTableEdgeIsFittedWhereItStands) {
  worldmodel::Scene scene =
      worldmodel::LoadScene(std::string(PICKPLACE_DATASETS_DIR) + "/scenes/swap.yaml");
  for (auto& o : scene.objects) {
    if (o.id != "thing1") continue;
    Eigen::Isometry3d X = worldmodel::PoseOf(o.shape);
    X.translation().x() = 0.625;  // spans x 0.600 ... 0.650
    o.shape = worldmodel::WithPose(o.shape, X);
  }
  drivers::sim::SimulatedPr2 robot(scene, drivers::sim::SensorSimParams{}, 3);
  const auto frame = robot.Sense();
  const auto box_x = [&](double overhang) {
    SceneSegmenterParams params;
    params.object_overhang_m = overhang;
    const SceneSegmentation s = SegmentScene(frame.stereo, &*frame.laser, params);
    for (const auto& o : s.objects) {
      if (!o.cylinder) return o.box.center().x();
    }
    return -1.0;
  };
  EXPECT_NEAR(box_x(SceneSegmenterParams{}.object_overhang_m), 0.625, 0.006);
  EXPECT_GT(box_x(0.0), 0.625 + 0.008) << "cut at the edge, the box is fitted too far back";
}

// Seen from 1.5 m above, looking straight down: a table top at z 0.70 (60 x 60 cm) and beside it,
// 5 cm away, a patch 2.3 cm lower (15 x 60 cm). The patch is not the table (after a pick in trial
// run 52 of seed 1 such a patch, a tenth of the table's size, was taken for it and every set-down
// then collided); a plane lower by more than the tallest object would be (the table under a
// shelf), as with the patch 20 cm lower.
TEST(SceneSegmenterTest, APatchJustBelowTheTableTopIsNotTheTable) {
  const auto view = [](double patch_z) {
    worldmodel::PointCloud c;
    c.width = 80;
    c.height = 60;
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = Eigen::Vector3d(0.9, 0.0, 1.5);
    X.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;  // optical z down, x along base x
    c.X_base_sensor = X;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int v = 0; v < 60; ++v) {
      for (int u = 0; u < 80; ++u) {
        const double z = u < 60 ? 0.70 : u >= 65 ? patch_z : -1.0;
        if (z < 0) {
          c.points.emplace_back(nan, nan, nan);
          continue;
        }
        const Eigen::Vector3d p_base(0.6 + 0.01 * u, -0.3 + 0.01 * v, z);
        c.points.push_back((X.inverse() * p_base).cast<float>());
      }
    }
    return SegmentScene(c, nullptr);
  };
  const SceneSegmentation near = view(0.677);
  ASSERT_TRUE(near.table.has_value()) << (near.notes.empty() ? "" : near.notes[0]);
  ASSERT_EQ(near.planes.size(), 2u) << "the table and the patch";
  EXPECT_NEAR(near.table->height_m, 0.70, 1e-3);
  const SceneSegmentation shelf_above = view(0.50);
  ASSERT_TRUE(shelf_above.table.has_value());
  EXPECT_NEAR(shelf_above.table->height_m, 0.50, 1e-3);
}

// The box set down right of the cabinet (y -0.54), the head turned so that the camera sees the
// table inside the cabinet and, apart from it, a strip right of the cabinet's wall, a seventh of
// it: the strip is more of the table, and the box on it is an object (in trial run 90 of seed 1
// it was not, and the box was lost). Without the join the strip's box is outside the table.
TEST(SceneSegmenterTest, AnObjectOnAPieceOfTheTableSeenApartIsFound) {
  const auto frame = SwapFrameWithTheBoxAt(0.719, -0.540, -0.35);
  const auto box_on_the_strip = [&](double join) {
    SceneSegmenterParams params;
    params.level_plane_join_m = join;
    const SceneSegmentation s = SegmentScene(frame.stereo, &*frame.laser, params);
    EXPECT_TRUE(s.table.has_value());
    if (s.table) {
      EXPECT_NEAR(s.table->height_m, 0.699, 0.005);
    }
    int level = 0;
    for (const auto& p : s.planes) level += std::abs(p.height_m - 0.699) < 0.005;
    EXPECT_EQ(level, 2) << "the table is seen in two pieces";
    for (const auto& o : s.objects) {
      if (!o.cylinder && std::abs(o.box.center().y() + 0.540) < 0.01 &&
          std::abs(o.box.center().x() - 0.719) < 0.01) {
        return true;
      }
    }
    return false;
  };
  EXPECT_TRUE(box_on_the_strip(SceneSegmenterParams{}.level_plane_join_m));
  EXPECT_FALSE(box_on_the_strip(-1.0)) << "without the join the strip is not the table";
}

// A box (5 x 7 cm) standing at the table's front edge (x 0.621 ... 0.671), seen from the side: the
// steep top of the table's front face, in the table's band and beyond its hull, is not the box's
// side (in trial run 30 of seed 1, after a slip, it joined the box to 17 cm of the edge, and no
// grasp fitted it). The box is fitted its own size.
TEST(SceneSegmenterTest, ABoxAtTheFrontEdgeIsNotJoinedToTheEdge) {
  const auto frame = SwapFrameWithTheBoxAt(0.646, -0.530, -0.5);
  const SceneSegmentation s = SegmentScene(frame.stereo, &*frame.laser);
  const worldmodel::ObjectModel* box = nullptr;
  for (const auto& o : s.objects) {
    if (!o.cylinder && (o.box.center().head<2>() - Eigen::Vector2d(0.646, -0.530)).norm() < 0.03)
      box = &o;
  }
  ASSERT_NE(box, nullptr);
  Eigen::Vector2d footprint = 2.0 * box->box.half_extents().head<2>();
  if (footprint.x() > footprint.y()) std::swap(footprint.x(), footprint.y());
  EXPECT_NEAR(footprint.x(), 0.05, 0.008);
  EXPECT_NEAR(footprint.y(), 0.07, 0.008);
  EXPECT_NEAR(box->box.center().x(), 0.646, 0.006);
}

TEST(SceneSegmenterTest, NoPointsAndNoTableAreStatusesWithNotes) {
  worldmodel::PointCloud empty;
  const SceneSegmentation s = SegmentScene(empty, nullptr);
  EXPECT_EQ(s.status, SegmentationStatus::kNoValidPoints);
  EXPECT_FALSE(s.notes.empty());
  // A ceiling 1 m above the sensor (identity sensor pose): horizontal and at table height, but
  // seen from below, so no table top.
  worldmodel::PointCloud ceiling;
  ceiling.width = 50;
  ceiling.height = 50;
  for (int v = 0; v < 50; ++v) {
    for (int u = 0; u < 50; ++u)
      ceiling.points.emplace_back(0.01f * (u - 25), 0.01f * (v - 25), 1.0f);
  }
  const SceneSegmentation w = SegmentScene(ceiling, nullptr);
  EXPECT_EQ(w.status, SegmentationStatus::kNoTable);
  ASSERT_FALSE(w.notes.empty());
  EXPECT_NE(w.notes[0].find("no table"), std::string::npos);
}

}  // namespace
}  // namespace pickplace::segmentation
