#include "drivers/ros/sim_scans.h"

#include <cmath>

#include <gtest/gtest.h>

#include "drivers/ros/laser_assembly.h"
#include "drivers/sim/simulated_pr2.h"
#include "worldmodel/robot/pr2_model.h"
#include "worldmodel/scene_yaml.h"

namespace pickplace::drivers::ros1 {
namespace {

TEST(SweepToScanLines, ScanLinesRebuildTheSimulatedSweep) {
  const worldmodel::Scene scene =
      worldmodel::LoadScene(std::string(PICKPLACE_DATASETS_DIR) + "/scenes/swap.yaml");
  sim::SimulatedPr2 robot(scene, sim::SensorSimParams{}, 3);
  const sim::SimulatedCloud sweep = robot.CaptureLaserSweep();
  const sim::LaserParams& params = robot.params().laser;
  const auto lines = SweepToScanLines(sweep.cloud, scene.robot.torso_m, params, 50.0);
  ASSERT_EQ(static_cast<int>(lines.size()), params.scans);
  EXPECT_DOUBLE_EQ(lines.front().tilt, params.tilt_min);
  EXPECT_DOUBLE_EQ(lines.back().tilt, params.tilt_max);
  EXPECT_NEAR(lines.front().scan.header.stamp.toSec(), 50.0, 1e-6);
  EXPECT_NEAR(lines.back().scan.header.stamp.toSec(), 50.0 + params.sweep_duration_s, 1e-6);
  // Each scan line, placed with the mount pose at its own tilt (the PR2 model, not the sweep's
  // frame), gives back the simulator's points in base_link, in the simulator's order.
  std::size_t i = 0;
  for (const auto& line : lines) {
    EXPECT_EQ(line.scan.header.frame_id, "laser_tilt_link");
    EXPECT_EQ(static_cast<int>(line.scan.ranges.size()),
              static_cast<int>(std::floor(params.fan_deg / params.step_deg + 1e-9)) + 1);
    const Eigen::Isometry3d X = worldmodel::LaserTiltMountPose(scene.robot.torso_m, line.tilt);
    for (const auto& p : ScanPoints(line.scan)) {
      ASSERT_LT(i, sweep.cloud.size());
      EXPECT_LT((X * p - sweep.cloud.PointInBase(i)).norm(), 2e-5) << i;
      ++i;
    }
  }
  EXPECT_EQ(i, sweep.cloud.size());
}

TEST(SweepToScanLines, RejectsCloudsThatAreNotSuchASweep) {
  worldmodel::PointCloud c;
  c.points = {{1.0f, 0.0f, 0.5f}};  // 0.5 m off the mid-sweep plane, far from every scan plane
  c.width = 1;
  c.X_base_sensor = worldmodel::LaserTiltMountPose(0.0, 0.35);
  sim::LaserParams p;
  p.tilt_min = 0.3;
  p.tilt_max = 0.4;
  p.scans = 3;
  EXPECT_THROW(SweepToScanLines(c, 0.0, p, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace pickplace::drivers::ros1
