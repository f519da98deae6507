#include "drivers/sim/tilting_laser.h"

#include <cmath>

#include <gtest/gtest.h>

#include "drivers/sim/simulated_pr2.h"
#include "tests/drivers/sim/sim_test_util.h"
#include "worldmodel/robot/pr2_model.h"

namespace pickplace::drivers::sim {
namespace {

class SwapLaserTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    robot_ = new SimulatedPr2(SwapScene(), SensorSimParams{}, 5);
    sweep_ = new SimulatedCloud(robot_->CaptureLaserSweep());
  }
  static void TearDownTestSuite() {
    delete sweep_;
    delete robot_;
  }
  static Eigen::Vector3d World(std::size_t i) {
    return robot_->BasePose() * sweep_->cloud.PointInBase(i);
  }
  static SimulatedPr2* robot_;
  static SimulatedCloud* sweep_;
};
SimulatedPr2* SwapLaserTest::robot_ = nullptr;
SimulatedCloud* SwapLaserTest::sweep_ = nullptr;

TEST_F(SwapLaserTest, IsOneUnorganizedSweepInTheMountFrameAtMidSweep) {
  const auto& c = sweep_->cloud;
  EXPECT_EQ(c.height, 1u);
  EXPECT_EQ(c.width, c.size());
  EXPECT_EQ(c.CountFinite(), c.size());
  EXPECT_EQ(c.frame_id, "laser_tilt_mount_link");
  const LaserParams p;
  EXPECT_TRUE(
      c.X_base_sensor.isApprox(worldmodel::LaserTiltMountPose(robot_->scene().robot.torso_m,
                                                              0.5 * (p.tilt_min + p.tilt_max)),
                               1e-12));
  EXPECT_GT(c.size(), 20000u);
}

TEST_F(SwapLaserTest, EveryPointLiesOnATrueSurfaceWithinFiveSigma) {
  const auto& solids = robot_->raycaster().solids();
  for (std::size_t i = 0; i < sweep_->cloud.size(); ++i) {
    const double d = DistanceToSurface(solids, World(i), robot_->params().floor_half_size_m);
    ASSERT_LE(d, 5.0 * LaserParams{}.range_noise_m) << "point " << i;
  }
}

TEST_F(SwapLaserTest, SeesTheFloorTableCabinetAndObjects) {
  const auto& solids = robot_->raycaster().solids();
  std::size_t floor = 0, table = 0, cabinet = 0, objects = 0;
  for (std::size_t i = 0; i < sweep_->cloud.size(); ++i) {
    const int t = sweep_->truth_solid[i];
    if (t == kFloorHit) {
      ++floor;
      EXPECT_NEAR(World(i).z(), 0.0, 0.05);
      continue;
    }
    ASSERT_GE(t, 0);
    switch (solids[t].kind) {
      case worldmodel::SolidKind::kTable:
        ++table;
        break;
      case worldmodel::SolidKind::kCabinet:
        ++cabinet;
        break;
      case worldmodel::SolidKind::kObject:
        ++objects;
        break;
      default:
        break;
    }
  }
  EXPECT_GT(floor, 5000u);
  EXPECT_GT(table, 1000u);
  EXPECT_GT(cabinet, 1000u);
  EXPECT_GT(objects, 50u);
}

TEST_F(SwapLaserTest, RangeNoiseHasTheModelledSpread) {
  const auto& c = sweep_->cloud;
  const Eigen::Isometry3d X_world_base = robot_->BasePose();
  double sum2 = 0;
  std::size_t n = 0;
  // Re-cast each beam without noise: its direction is the point's, from the scan's origin, which
  // lies on the tilt axis (the mount's y axis through its origin); all scans share that origin.
  const Eigen::Vector3d origin = (X_world_base * c.X_base_sensor).translation();
  for (std::size_t i = 0; i < c.size(); i += 5) {
    const Eigen::Vector3d p = World(i);
    const Eigen::Vector3d d = (p - origin).normalized();
    const auto hit = robot_->raycaster().Cast(origin, d, 40.0, 0.05);
    if (!hit) continue;
    sum2 += std::pow(((p - origin).norm() - hit->range_m) / LaserParams{}.range_noise_m, 2);
    ++n;
  }
  ASSERT_GT(n, 1000u);
  const double rms = std::sqrt(sum2 / n);
  EXPECT_GT(rms, 0.85);
  EXPECT_LT(rms, 1.15);
}

TEST(TiltingLaserTest, DeterministicForASeedAndRejectsBadParameters) {
  const worldmodel::Scene scene = SwapScene();
  Raycaster rc(worldmodel::SceneSolids(scene));
  const auto X = worldmodel::BaseLinkPose(scene.robot);
  LaserParams p;
  p.scans = 10;
  const auto a = SimulateLaserSweep(rc, X, 0.0, p, 3);
  const auto b = SimulateLaserSweep(rc, X, 0.0, p, 3);
  const auto c = SimulateLaserSweep(rc, X, 0.0, p, 4);
  ASSERT_EQ(a.cloud.points, b.cloud.points);
  ASSERT_EQ(a.cloud.size(), c.cloud.size());
  EXPECT_NE(a.cloud.points, c.cloud.points);
  p.scans = 0;
  EXPECT_THROW(SimulateLaserSweep(rc, X, 0.0, p, 3), std::invalid_argument);
}

}  // namespace
}  // namespace pickplace::drivers::sim
