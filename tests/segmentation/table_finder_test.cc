#include "segmentation/table_finder.h"

#include <cmath>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "drivers/pcd/pcd_io.h"
#include "segmentation/evaluation.h"
#include "segmentation/geometry_2d.h"
#include "tests/segmentation/synthetic_scene.h"
#include "tests/support/datasets.h"

namespace pickplace::segmentation {
namespace {

using testing::AddBox;
using testing::AddCylinder;
using testing::kTableTopZ;
using worldmodel::PointCloud;

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

testing::RenderedScene BoxesOnATable() {
  testing::SyntheticScene scene = testing::TableScene();
  AddBox(scene, "tall", 0.85, 0.15, {0.08, 0.15, 0.2}, 0.3, {200, 40, 40});
  AddBox(scene, "flat", 0.95, -0.1, {0.12, 0.06, 0.1}, -0.5, {40, 200, 40});
  AddCylinder(scene, "can", 0.8, -0.2, 0.035, 0.11, {40, 40, 200});
  return testing::Render(scene);
}

// A room corner seen from a camera at the origin looking along +z (y down): the floor 0.5 m
// below the camera in the lower quarter of the image, a wall 2 m ahead above it (the larger).
PointCloud FloorAndWall() {
  PointCloud c;
  c.width = 320;
  c.height = 240;
  for (int v = 0; v < 240; ++v) {
    for (int u = 0; u < 320; ++u) {
      const Eigen::Vector3d ray((u - 160) / 262.5, (v - 120) / 262.5, 1.0);
      double t = 2.0;                                     // the wall z = 2
      if (ray.y() > 0.0) t = std::min(t, 0.5 / ray.y());  // the floor y = 0.5
      c.points.push_back((t * ray).cast<float>());
    }
  }
  return c;
}

TEST(TableFinderTest, FindsTheSyntheticTableInTheCameraFrame) {
  const testing::RenderedScene r = BoxesOnATable();
  const TableResult result = FindTable(r.cloud);
  ASSERT_EQ(result.status, TableStatus::kFound);
  const Table& t = *result.table;
  // The truth in the camera frame.
  const Eigen::Isometry3d X_camera_world = r.cloud.X_base_sensor.inverse();
  const Eigen::Vector3d up = X_camera_world.linear() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d on_table = X_camera_world * Eigen::Vector3d(0.9, 0.0, kTableTopZ);
  EXPECT_LT(AngleDeg(t.up, up), 0.5);
  EXPECT_NEAR(t.plane.SignedDistance(on_table), 0.0, 0.003);
  EXPECT_NEAR(t.height_m, up.dot(on_table), 0.003);
  EXPECT_GT(t.plane.offset, 0.0);  // the sensor (the origin) is above the table
  EXPECT_GT(MaskIou(testing::TruthTable(r),
                    [&] {
                      std::vector<bool> m(r.cloud.size(), false);
                      for (auto i : result.inliers) m[i] = true;
                      return m;
                    }()),
            0.97);
  // The hull lies on the plane, and its area is that of the hull of the true table points.
  for (const auto& p : t.hull) EXPECT_NEAR(t.plane.SignedDistance(p), 0.0, 1e-9);
  const Eigen::Isometry3d X_table_camera = t.X_F_table.inverse();
  std::vector<Eigen::Vector2d> truth_uv_camera;
  for (std::size_t i = 0; i < r.cloud.size(); ++i) {
    if (r.truth[i] == 0) {
      truth_uv_camera.push_back((X_table_camera * r.cloud.points[i].cast<double>()).head<2>());
    }
  }
  const double truth_area = PolygonArea(ConvexHull2d(truth_uv_camera));
  EXPECT_GT(truth_area, 0.2);
  EXPECT_NEAR(t.area_m2, truth_area, 0.05 * truth_area);
}

TEST(TableFinderTest, FrontEdgeIsTheHullEdgeNearestTheSensor) {
  const testing::RenderedScene r = BoxesOnATable();
  const TableResult result = FindTable(r.cloud);
  ASSERT_EQ(result.status, TableStatus::kFound);
  const Table& t = *result.table;
  const Eigen::Vector3d sensor = Eigen::Vector3d::Zero();
  // Brute force: the smallest horizontal distance from the sensor to points along a segment.
  const auto distance = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    double best = 1e9;
    for (int k = 0; k <= 1000; ++k) {
      const Eigen::Vector3d d = a + (b - a) * (k / 1000.0) - sensor;
      best = std::min(best, (d - d.dot(t.up) * t.up).norm());
    }
    return best;
  };
  const double front = distance(t.front_edge[0], t.front_edge[1]);
  for (std::size_t i = 0; i < t.hull.size(); ++i) {
    EXPECT_LE(front, distance(t.hull[i], t.hull[(i + 1) % t.hull.size()]) + 1e-3);
  }
  // The table frame: z up, x along the front edge, y away from the sensor.
  EXPECT_LT(AngleDeg(t.X_F_table.linear().col(2), t.up), 1e-6);
  EXPECT_GT(t.X_F_table.linear().col(1).dot(t.centroid - sensor), 0.0);
  EXPECT_NEAR(
      std::abs(t.X_F_table.linear().col(0).dot((t.front_edge[1] - t.front_edge[0]).normalized())),
      1.0, 1e-6);
}

TEST(TableFinderTest, BaseFrameWithKnownUp) {
  const testing::RenderedScene r = BoxesOnATable();
  TableFinderParams params;
  params.up = Eigen::Vector3d::UnitZ();
  const TableResult result = FindTable(r.cloud, params, SamplingParams{}, WorkFrame::kBase);
  ASSERT_EQ(result.status, TableStatus::kFound);
  const Table& t = *result.table;
  EXPECT_LT(AngleDeg(t.up, Eigen::Vector3d::UnitZ()), 0.5);
  EXPECT_NEAR(t.height_m, kTableTopZ, 0.003);
  // The visible table starts about 0.47 m ahead of the camera (the image's lower border): the
  // front edge runs across the view there, nearer than the centroid.
  EXPECT_LT(std::max(t.front_edge[0].x(), t.front_edge[1].x()), t.centroid.x());
  EXPECT_LT(std::abs((t.front_edge[1] - t.front_edge[0]).normalized().x()), 0.3);
  for (const auto& p : t.hull) {
    EXPECT_NEAR(p.z(), kTableTopZ, 0.005);
    EXPECT_LT(std::abs(p.y()), 0.45 + 0.03);  // inside the true table top (y half size 0.45)
    EXPECT_LT(p.x(), 0.9 + 0.6 + 0.03);
  }
}

TEST(TableFinderTest, UpSelectsTheFloorOverALargerWall) {
  const PointCloud room = FloorAndWall();
  const TableResult dominant = FindTable(room);
  ASSERT_EQ(dominant.status, TableStatus::kFound);
  EXPECT_LT(AngleDeg(dominant.table->up, -Eigen::Vector3d::UnitZ()), 1.0);  // the wall

  TableFinderParams params;
  params.up = Eigen::Vector3d(0.0, -1.0, 0.1);  // roughly up (6 degrees off)
  const TableResult floor = FindTable(room, params);
  ASSERT_EQ(floor.status, TableStatus::kFound);
  EXPECT_LT(AngleDeg(floor.table->up, -Eigen::Vector3d::UnitY()), 1.0);
  EXPECT_NEAR(floor.table->height_m, -0.5, 0.002);

  params.up = Eigen::Vector3d(1.0, 0.0, 0.0);  // nothing faces this way
  EXPECT_EQ(FindTable(room, params).status, TableStatus::kNoPlane);
}

TEST(TableFinderTest, BadInputGivesAStatus) {
  EXPECT_EQ(FindTable(PointCloud{}).status, TableStatus::kNoValidPoints);
  PointCloud nan;
  nan.width = 64;
  nan.height = 48;
  nan.points.assign(64 * 48, Eigen::Vector3f::Constant(NAN));
  EXPECT_EQ(FindTable(nan).status, TableStatus::kNoValidPoints);
  // Points on a sphere: no plane.
  PointCloud ball;
  std::mt19937 rng(9);
  std::normal_distribution<float> g(0.0f, 1.0f);
  for (int i = 0; i < 30000; ++i) {
    const Eigen::Vector3f d = Eigen::Vector3f(g(rng), g(rng), g(rng)).normalized();
    ball.points.push_back(Eigen::Vector3f(0, 0, 1.5f) + 0.3f * d);
  }
  ball.width = static_cast<std::uint32_t>(ball.points.size());
  EXPECT_EQ(FindTable(ball).status, TableStatus::kNoPlane);
  EXPECT_EQ(TableStatusName(TableStatus::kNoPlane), "no plane");
}

TEST(TableFinderTest, MisuseThrows) {
  PointCloud inconsistent;
  inconsistent.width = 10;
  inconsistent.height = 10;
  EXPECT_THROW(FindTable(inconsistent), std::invalid_argument);
  const PointCloud room = FloorAndWall();
  TableFinderParams params;
  params.up = Eigen::Vector3d::Zero();
  EXPECT_THROW(FindTable(room, params), std::invalid_argument);
  params = TableFinderParams{};
  params.inlier_distance_m = -1.0;
  EXPECT_THROW(FindTable(room, params), std::invalid_argument);
  params = TableFinderParams{};
  params.ransac_iterations = 0;
  EXPECT_THROW(FindTable(room, params), std::invalid_argument);
  params = TableFinderParams{};
  params.label_distance_factor = 0.5;
  EXPECT_THROW(params.Validate(), std::invalid_argument);
}

TEST(TableFinderTest, IsDeterministic) {
  const testing::RenderedScene r = BoxesOnATable();
  const TableResult a = FindTable(r.cloud);
  const TableResult b = FindTable(r.cloud);
  ASSERT_EQ(a.status, TableStatus::kFound);
  EXPECT_EQ(a.table->plane.normal, b.table->plane.normal);
  EXPECT_EQ(a.table->plane.offset, b.table->plane.offset);
  EXPECT_EQ(a.inliers, b.inliers);
}

TEST(PlaneTest, TransformedByMovesPointsWithIt) {
  Plane p;
  p.normal = Eigen::Vector3d(0.0, 0.6, 0.8);
  p.offset = -0.5;
  const Eigen::Isometry3d X = Eigen::Translation3d(0.1, -0.2, 0.3) *
                              Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized());
  const Plane q = p.TransformedBy(X);
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(-0.4, 0.1, 0.9)}) {
    EXPECT_NEAR(q.SignedDistance(X * x), p.SignedDistance(x), 1e-12);
  }
}

TEST(TableFinderTest, RealMosdCloudTableMatchesTheLabels) {
  const drivers::PcdContents c =
      drivers::ReadPcd(::pickplace::testing::ShippedCloud("learn30.pcd"));
  const TableResult result = FindTable(c.cloud);
  ASSERT_EQ(result.status, TableStatus::kFound);
  std::vector<bool> mask(c.cloud.size(), false);
  for (auto i : result.inliers) mask[i] = true;
  EXPECT_GT(MaskIou(mask, MosdTableMask(c.labels)), 0.95);
  // The camera looks down at the table: up has a negative y (image up) component.
  EXPECT_LT(result.table->up.y(), -0.5);
}

TEST(TableFinderTest, RealMugSceneHasATable) {
  const drivers::PcdContents c =
      drivers::ReadPcd(::pickplace::testing::ShippedCloud("table_scene_mug_stereo_textured.pcd"));
  const TableResult result = FindTable(c.cloud);
  ASSERT_EQ(result.status, TableStatus::kFound);
  EXPECT_LT(result.table->up.y(), -0.5);
  EXPECT_GT(result.inliers.size(), 100000u);  // of 209280 finite points, most are table
}

}  // namespace
}  // namespace pickplace::segmentation
