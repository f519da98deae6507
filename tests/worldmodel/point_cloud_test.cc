#include "worldmodel/point_cloud.h"

#include <cmath>

#include <gtest/gtest.h>

#include "worldmodel/pose.h"

namespace pickplace::worldmodel {
namespace {

PointCloud TwoByTwo() {
  PointCloud c;
  c.width = 2;
  c.height = 2;
  const float nan = std::nanf("");
  c.points = {{1, 0, 0}, {nan, nan, nan}, {0, 2, 0}, {0, 0, 3}};
  c.X_base_sensor = MakePose(1, 0, 0, 0, 0, M_PI / 2);
  return c;
}

TEST(PointCloudTest, CountsFinitePointsAndKnowsItIsOrganized) {
  const PointCloud c = TwoByTwo();
  EXPECT_EQ(c.size(), 4u);
  EXPECT_EQ(c.CountFinite(), 3u);
  EXPECT_TRUE(c.organized());
  EXPECT_FALSE(c.has_colours());
  EXPECT_NO_THROW(c.Validate());
}

TEST(PointCloudTest, PointInBaseAppliesTheSensorPose) {
  const PointCloud c = TwoByTwo();
  // Yaw 90 degrees maps sensor x to base y, then the sensor sits at x = 1.
  EXPECT_TRUE(c.PointInBase(0).isApprox(Eigen::Vector3d(1, 1, 0), 1e-6));
  EXPECT_TRUE(c.PointInBase(3).isApprox(Eigen::Vector3d(1, 0, 3), 1e-6));
}

TEST(PointCloudTest, ValidateRejectsInconsistentClouds) {
  PointCloud wrong_size = TwoByTwo();
  wrong_size.width = 3;
  EXPECT_THROW(wrong_size.Validate(), std::invalid_argument);
  PointCloud wrong_colours = TwoByTwo();
  wrong_colours.colours.resize(2);
  EXPECT_THROW(wrong_colours.Validate(), std::invalid_argument);
  PointCloud bad_pose = TwoByTwo();
  bad_pose.X_base_sensor.linear() *= 2.0;
  EXPECT_THROW(bad_pose.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace pickplace::worldmodel
