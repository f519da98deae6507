#include "worldmodel/pose.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace pickplace::worldmodel {
namespace {

TEST(PoseTest, MakePoseFollowsUrdfRpyConvention) {
  // Yaw of 90 degrees turns x into y; pitch of 90 degrees turns x into -z.
  EXPECT_TRUE((MakePose(0, 0, 0, 0, 0, M_PI / 2).linear() * Eigen::Vector3d::UnitX())
                  .isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_TRUE((MakePose(0, 0, 0, 0, M_PI / 2, 0).linear() * Eigen::Vector3d::UnitX())
                  .isApprox(-Eigen::Vector3d::UnitZ(), 1e-12));
  // Roll of 90 degrees turns y into z.
  EXPECT_TRUE((MakePose(0, 0, 0, M_PI / 2, 0, 0).linear() * Eigen::Vector3d::UnitY())
                  .isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
  EXPECT_TRUE(MakePose(1, 2, 3).translation().isApprox(Eigen::Vector3d(1, 2, 3)));
}

TEST(PoseTest, RpyRoundTripsAwayFromGimbalLock) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), pitch(-1.5, 1.5);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d rpy(angle(rng), pitch(rng), angle(rng));
    const Eigen::Matrix3d R = MakePose({0, 0, 0}, rpy).linear();
    const Eigen::Vector3d back = RpyFromRotation(R);
    EXPECT_TRUE(MakePose({0, 0, 0}, back).linear().isApprox(R, 1e-9));
    EXPECT_NEAR(back.y(), rpy.y(), 1e-9);
  }
}

TEST(PoseTest, RpyAtGimbalLockStillReproducesTheRotation) {
  const Eigen::Matrix3d R = MakePose(0, 0, 0, 0.3, M_PI / 2, -0.4).linear();
  EXPECT_TRUE(MakePose({0, 0, 0}, RpyFromRotation(R)).linear().isApprox(R, 1e-9));
}

TEST(PoseTest, RpyReproducesRotationsToRoundingNearGimbalLock) {
  for (double off : {1e-3, 1e-5, 1e-7, 1e-9, 1e-11, 0.0}) {
    for (double sign : {1.0, -1.0}) {
      const Eigen::Matrix3d R = MakePose(0, 0, 0, 0.7, sign * (M_PI / 2 - off), -1.2).linear();
      const Eigen::Matrix3d back = MakePose({0, 0, 0}, RpyFromRotation(R)).linear();
      EXPECT_LT((back - R).cwiseAbs().maxCoeff(), 1e-14) << "off " << off << " sign " << sign;
    }
  }
}

TEST(PoseTest, YawOfIgnoresTranslation) {
  EXPECT_NEAR(YawOf(MakePose(5, -3, 2, 0, 0, 2.5)), 2.5, 1e-12);
  EXPECT_NEAR(YawOf(MakePose(0, 0, 0, 0, 0, -3.0)), -3.0, 1e-12);
}

TEST(PoseTest, IsRigidTransformRejectsScaleShearAndNaN) {
  EXPECT_TRUE(IsRigidTransform(MakePose(1, 2, 3, 0.1, 0.2, 0.3)));
  Eigen::Isometry3d scaled = Eigen::Isometry3d::Identity();
  scaled.linear() *= 1.01;
  EXPECT_FALSE(IsRigidTransform(scaled));
  Eigen::Isometry3d mirrored = Eigen::Isometry3d::Identity();
  mirrored.linear()(0, 0) = -1;
  EXPECT_FALSE(IsRigidTransform(mirrored));
  Eigen::Isometry3d nan = Eigen::Isometry3d::Identity();
  nan.translation().x() = std::nan("");
  EXPECT_FALSE(IsRigidTransform(nan));
}

}  // namespace
}  // namespace pickplace::worldmodel
