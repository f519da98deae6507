#include "drivers/ros/laser_assembly.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "drivers/ros/cloud_conversions.h"
#include "worldmodel/pose.h"

namespace pickplace::drivers::ros1 {
namespace {

// A tilting scanner: laser frame at (0.1, 0, 1.2) in base_link, pitched by tilt(t).
Eigen::Isometry3d LaserPose(double tilt) { return worldmodel::MakePose(0.1, 0, 1.2, 0, tilt, 0); }

void AddTf(tf2::BufferCore& tf, double t, double tilt) {
  geometry_msgs::TransformStamped m;
  m.header.frame_id = "base_link";
  m.header.stamp = ros::Time(t);
  m.child_frame_id = "laser";
  m.transform = ToTransformMsg(LaserPose(tilt));
  ASSERT_TRUE(tf.setTransform(m, "test"));
}

sensor_msgs::LaserScan Scan(double t) {
  sensor_msgs::LaserScan s;
  s.header.frame_id = "laser";
  s.header.stamp = ros::Time(t);
  s.angle_min = -0.5f;
  s.angle_increment = 0.25f;
  s.angle_max = 0.5f;
  s.range_min = 0.1f;
  s.range_max = 10.0f;
  const float inf = std::numeric_limits<float>::infinity();
  s.ranges = {1.0f, 2.0f, inf, 0.05f, 3.0f};  // beam 2: no return; beam 3: below range_min
  return s;
}

TEST(ScanPoints, BeamsByAngleAndRange) {
  const auto p = ScanPoints(Scan(1.0));
  ASSERT_EQ(p.size(), 3u);
  EXPECT_NEAR(p[0].x(), std::cos(-0.5), 1e-6);
  EXPECT_NEAR(p[0].y(), std::sin(-0.5), 1e-6);
  EXPECT_NEAR(p[1].x(), 2 * std::cos(-0.25), 1e-6);
  EXPECT_NEAR(p[2].x(), 3 * std::cos(0.5), 1e-6);
  EXPECT_NEAR(p[2].y(), 3 * std::sin(0.5), 1e-6);
}

TEST(SweepAssembler, SweepsEndWhereTheTiltReverses) {
  tf2::BufferCore tf(ros::Duration(100));
  // Tilt 0 -> 1 over scans 0..10 (t = 10.0 ... 11.0), then back down over 11..20.
  auto tilt_at = [](int k) { return k <= 10 ? 0.1 * k : 0.1 * (20 - k); };
  for (int k = 0; k <= 20; ++k) AddTf(tf, 10.0 + 0.1 * k, tilt_at(k));
  SweepAssembler a(tf, {"base_link", 5, 1e-4, 0.5});
  std::vector<Sweep> sweeps;
  for (int k = 0; k <= 20; ++k) {
    a.AddScan(Scan(10.0 + 0.1 * k));
    for (auto& s : a.Process()) sweeps.push_back(std::move(s));
  }
  ASSERT_EQ(sweeps.size(), 1u);  // the down sweep is still open
  for (auto& s : a.Flush()) sweeps.push_back(std::move(s));
  ASSERT_EQ(sweeps.size(), 2u);
  EXPECT_EQ(sweeps[0].scans, 11u);
  EXPECT_EQ(sweeps[1].scans, 10u);
  EXPECT_DOUBLE_EQ(sweeps[0].start_s, 10.0);
  EXPECT_NEAR(sweeps[0].end_s, 11.0, 1e-9);
  // Every point, mapped to base_link through the sweep's pose, lies where the scan's own pose at
  // its time puts it (computed here directly from the beam geometry).
  const Sweep& s0 = sweeps[0];
  EXPECT_TRUE(s0.cloud.X_base_sensor.isApprox(LaserPose(0.5), 1e-9));  // mid time 10.5
  ASSERT_EQ(s0.cloud.size(), 11u * 3u);
  for (int k = 0; k <= 10; ++k) {
    const double angles[3] = {-0.5, -0.25, 0.5};
    const double ranges[3] = {1.0, 2.0, 3.0};
    for (int b = 0; b < 3; ++b) {
      const Eigen::Vector3d expect =
          LaserPose(tilt_at(k)) *
          Eigen::Vector3d(ranges[b] * std::cos(angles[b]), ranges[b] * std::sin(angles[b]), 0);
      EXPECT_LT((s0.cloud.PointInBase(3 * k + b) - expect).norm(), 1e-5) << k << " " << b;
    }
  }
}

TEST(SweepAssembler, ScansWaitForTheirTransform) {
  tf2::BufferCore tf(ros::Duration(100));
  AddTf(tf, 1.0, 0.0);
  SweepAssembler a(tf, {"base_link", 2, 1e-4, 5.0});
  a.AddScan(Scan(1.0));
  a.AddScan(Scan(1.1));  // tf for 1.1 has not arrived
  EXPECT_TRUE(a.Process().empty());
  EXPECT_EQ(a.scans_used(), 1u);
  EXPECT_FALSE(a.last_error().empty());
  AddTf(tf, 1.2, 0.2);
  EXPECT_TRUE(a.Process().empty());
  EXPECT_EQ(a.scans_used(), 2u);
  const auto done = a.Flush();
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].scans, 2u);
  // The scan at 1.1 used the interpolated tilt 0.1.
  const Eigen::Vector3d expect =
      LaserPose(0.1) * Eigen::Vector3d(std::cos(-0.5), std::sin(-0.5), 0);
  EXPECT_LT((done[0].cloud.PointInBase(3) - expect).norm(), 1e-5);
}

TEST(SweepAssembler, ShortSweepsAndUnknownFramesAreDropped) {
  tf2::BufferCore tf(ros::Duration(100));
  AddTf(tf, 1.0, 0.0);
  AddTf(tf, 2.0, 1.0);
  SweepAssembler a(tf, {"base_link", 10, 1e-4, 0.5});
  for (int k = 0; k < 3; ++k) a.AddScan(Scan(1.0 + 0.1 * k));
  EXPECT_TRUE(a.Flush().empty());  // 3 < min_scans
  sensor_msgs::LaserScan stranger = Scan(1.5);
  stranger.header.frame_id = "nowhere";
  a.AddScan(stranger);
  a.AddScan(Scan(2.0 + 1.0));  // makes the stranger older than the timeout
  a.Process();
  EXPECT_GE(a.scans_dropped(), 1u);
}

}  // namespace
}  // namespace pickplace::drivers::ros1
