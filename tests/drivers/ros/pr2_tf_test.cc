#include "drivers/ros/pr2_tf.h"

#include <gtest/gtest.h>
#include <tf2/buffer_core.h>

#include "drivers/ros/cloud_conversions.h"
#include "worldmodel/robot/pr2_model.h"

namespace pickplace::drivers::ros1 {
namespace {

// The tf tree built from pr2_description's joint offsets must place the sensors where the
// project's own PR2 model (written separately, composing whole chains) puts them.
TEST(Pr2Tf, ChainsAgreeWithThePr2Model) {
  const ros::Time t(100.0);
  for (const auto& [torso, pan, tilt, laser] : {std::array<double, 4>{0.0, 0.0, 0.0, 0.0},
                                                {0.2, -0.4, 0.7, 0.9},
                                                {0.33, 1.2, -0.3, -0.35}}) {
    pipeline::JointState js;
    js.names = {"torso_lift_joint", "head_pan_joint", "head_tilt_joint", kLaserTiltJoint};
    js.positions = {torso, pan, tilt, laser};
    tf2::BufferCore tf;
    for (const auto& s : Pr2StaticTransforms(t)) ASSERT_TRUE(tf.setTransform(s, "test", true));
    for (const auto& d : Pr2DynamicTransforms(js, t)) ASSERT_TRUE(tf.setTransform(d, "test"));
    const Eigen::Isometry3d X_stereo =
        FromTransformMsg(tf.lookupTransform(kBaseFrame, kStereoFrame, t).transform);
    EXPECT_TRUE(X_stereo.isApprox(worldmodel::NarrowStereoOpticalPose(torso, pan, tilt), 1e-9));
    const Eigen::Isometry3d X_laser =
        FromTransformMsg(tf.lookupTransform(kBaseFrame, kLaserFrame, t).transform);
    EXPECT_TRUE(X_laser.isApprox(worldmodel::LaserTiltMountPose(torso, laser), 1e-9));
  }
}

TEST(Pr2Tf, JointStatesRoundTrip) {
  pipeline::JointState js;
  js.names = {"a", "b"};
  js.positions = {1.0, -2.0};
  const auto back = FromJointStateMsg(ToJointStateMsg(js, ros::Time(3.0)));
  EXPECT_EQ(back.names, js.names);
  EXPECT_EQ(back.positions, js.positions);
  const auto with = WithJoint(js, "b", 5.0);
  EXPECT_EQ(with.Find("b"), 5.0);
  EXPECT_EQ(WithJoint(js, "c", 7.0).Find("c"), 7.0);
}

}  // namespace
}  // namespace pickplace::drivers::ros1
