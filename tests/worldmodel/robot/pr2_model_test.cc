#include "worldmodel/robot/pr2_model.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace pickplace::worldmodel {
namespace {

TEST(Pr2ModelTest, NarrowStereoAtZeroHeadSumsThePublishedOffsets) {
  const double torso = 0.1;
  const Eigen::Isometry3d X = NarrowStereoOpticalPose(torso, 0.0, 0.0);
  // base->torso (-0.05, 0, 0.739675 + torso), pan (-0.01707, 0, 0.38145), tilt (0.068, 0, 0),
  // plate (0.0232, 0, 0.0645), narrow (0.045, 0.06, 0.0501).
  const Eigen::Vector3d expected(-0.05 - 0.01707 + 0.068 + 0.0232 + 0.045, 0.06,
                                 0.739675 + torso + 0.38145 + 0.0645 + 0.0501);
  EXPECT_TRUE(X.translation().isApprox(expected, 1e-12));
  // Optical frame: z forward (base +x), x right (base -y), y down (base -z).
  EXPECT_TRUE(X.linear().col(2).isApprox(Eigen::Vector3d::UnitX(), 1e-12));
  EXPECT_TRUE(X.linear().col(0).isApprox(-Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_TRUE(X.linear().col(1).isApprox(-Eigen::Vector3d::UnitZ(), 1e-12));
}

TEST(Pr2ModelTest, PositiveTiltLooksDownAndPositivePanLooksLeft) {
  const Eigen::Vector3d down = NarrowStereoOpticalPose(0, 0, 0.5).linear().col(2);
  EXPECT_NEAR(down.z(), -std::sin(0.5), 1e-12);
  const Eigen::Vector3d left = NarrowStereoOpticalPose(0, 0.5, 0).linear().col(2);
  EXPECT_NEAR(left.y(), std::sin(0.5), 1e-12);
}

TEST(Pr2ModelTest, RightCameraSitsABaselineToTheRobotsRight) {
  const Eigen::Isometry3d X = NarrowStereoOpticalPose(0, 0, 0);
  const Eigen::Vector3d right = X * NarrowStereoRightCameraOffset();
  EXPECT_TRUE((right - X.translation()).isApprox(Eigen::Vector3d(0, -0.09, 0), 1e-12));
}

TEST(Pr2ModelTest, LaserMountFollowsTorsoAndTilt) {
  const Eigen::Isometry3d X = LaserTiltMountPose(0.2, 0.0);
  EXPECT_TRUE(
      X.translation().isApprox(Eigen::Vector3d(-0.05 + 0.09893, 0, 0.739675 + 0.2 + 0.227), 1e-12));
  const Eigen::Vector3d beam = LaserTiltMountPose(0.2, 0.3).linear().col(0);
  EXPECT_NEAR(beam.z(), -std::sin(0.3), 1e-12);  // positive tilt: the scan plane dips forward
  EXPECT_TRUE(LaserTiltMountPose(0.2, 0.3).translation().isApprox(X.translation(), 1e-12));
}

TEST(Pr2ModelTest, HeadAnglesToLookAtPutTheTargetOnTheOpticalAxis) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> x(0.4, 1.5), y(-0.8, 0.8), z(0.0, 1.2), t(0.0, 0.3);
  for (int i = 0; i < 200; ++i) {
    const double torso = t(rng);
    const Eigen::Vector3d target(x(rng), y(rng), z(rng));
    const auto [pan, tilt] = HeadAnglesToLookAt(torso, target);
    const Eigen::Isometry3d X = NarrowStereoOpticalPose(torso, pan, tilt);
    const Eigen::Vector3d p = X.inverse() * target;  // target in the optical frame
    EXPECT_GT(p.z(), 0.0);
    EXPECT_LT(std::hypot(p.x(), p.y()), 1e-5 * p.z()) << "target " << target.transpose();
  }
}

TEST(Pr2ModelTest, JointLimitsMatchTheUrdfAndMirror) {
  const auto& r = Pr2RightArmJoints();
  const auto& l = Pr2LeftArmJoints();
  EXPECT_STREQ(r[0].name, "r_shoulder_pan_joint");
  EXPECT_DOUBLE_EQ(r[0].lower, -2.2854);
  EXPECT_DOUBLE_EQ(r[3].lower, -2.3213);
  EXPECT_TRUE(r[4].continuous);
  EXPECT_TRUE(r[6].continuous);
  for (int i = 0; i < 7; ++i) {
    if (i == 0 || i == 2) {
      EXPECT_DOUBLE_EQ(l[i].lower, -r[i].upper);
      EXPECT_DOUBLE_EQ(l[i].upper, -r[i].lower);
    } else {
      EXPECT_DOUBLE_EQ(l[i].lower, r[i].lower);
      EXPECT_DOUBLE_EQ(l[i].upper, r[i].upper);
    }
  }
  EXPECT_TRUE(WithinLimits(r[1], 1.3963));
  EXPECT_FALSE(WithinLimits(r[1], 1.4));
  EXPECT_TRUE(WithinLimits(r[4], 100.0));
  EXPECT_FALSE(WithinLimits(r[4], std::nan("")));
}

}  // namespace
}  // namespace pickplace::worldmodel
