#include "drivers/ros/pr2_tf.h"

#include <cmath>

#include "drivers/ros/cloud_conversions.h"
#include "worldmodel/pose.h"

namespace pickplace::drivers::ros1 {
namespace {

geometry_msgs::TransformStamped Make(const std::string& parent, const std::string& child,
                                     const Eigen::Isometry3d& X_parent_child,
                                     const ros::Time& stamp) {
  geometry_msgs::TransformStamped t;
  t.header.frame_id = parent;
  t.header.stamp = stamp;
  t.child_frame_id = child;
  t.transform = ToTransformMsg(X_parent_child);
  return t;
}

Eigen::Isometry3d Translation(double x, double y, double z) {
  return worldmodel::MakePose(x, y, z);
}

}  // namespace

std::vector<geometry_msgs::TransformStamped> Pr2StaticTransforms(const ros::Time& stamp) {
  return {
      Make("head_tilt_link", "head_plate_frame", Translation(0.0232, 0, 0.0645), stamp),
      Make("head_plate_frame", "sensor_mount_link", Translation(0, 0, 0), stamp),
      Make("sensor_mount_link", "double_stereo_link", Translation(0, 0, 0), stamp),
      Make("double_stereo_link", "narrow_stereo_link", Translation(0.045, 0.06, 0.0501), stamp),
      Make("narrow_stereo_link", kStereoFrame,
           worldmodel::MakePose(0, 0, 0, -M_PI / 2, 0, -M_PI / 2), stamp),
      Make(kLaserMountFrame, kLaserFrame, Translation(0, 0, 0), stamp),
  };
}

std::vector<geometry_msgs::TransformStamped> Pr2DynamicTransforms(
    const pipeline::JointState& joints, const ros::Time& stamp) {
  const double torso = joints.Find("torso_lift_joint").value_or(0.0);
  const double pan = joints.Find("head_pan_joint").value_or(0.0);
  const double tilt = joints.Find("head_tilt_joint").value_or(0.0);
  const double laser = joints.Find(kLaserTiltJoint).value_or(0.0);
  return {
      Make(kBaseFrame, "torso_lift_link", Translation(-0.05, 0, 0.739675 + torso), stamp),
      Make("torso_lift_link", "head_pan_link",
           worldmodel::MakePose(-0.01707, 0, 0.38145, 0, 0, pan), stamp),
      Make("head_pan_link", "head_tilt_link", worldmodel::MakePose(0.068, 0, 0, 0, tilt, 0), stamp),
      Make("torso_lift_link", kLaserMountFrame,
           worldmodel::MakePose(0.09893, 0, 0.227, 0, laser, 0), stamp),
  };
}

sensor_msgs::JointState ToJointStateMsg(const pipeline::JointState& joints,
                                        const ros::Time& stamp) {
  sensor_msgs::JointState msg;
  msg.header.stamp = stamp;
  msg.name = joints.names;
  msg.position = joints.positions;
  return msg;
}

pipeline::JointState FromJointStateMsg(const sensor_msgs::JointState& msg) {
  pipeline::JointState js;
  const std::size_t n = std::min(msg.name.size(), msg.position.size());
  js.names.assign(msg.name.begin(), msg.name.begin() + static_cast<std::ptrdiff_t>(n));
  js.positions.assign(msg.position.begin(), msg.position.begin() + static_cast<std::ptrdiff_t>(n));
  return js;
}

pipeline::JointState WithJoint(pipeline::JointState joints, const std::string& name, double value) {
  for (std::size_t i = 0; i < joints.names.size(); ++i) {
    if (joints.names[i] == name) {
      joints.positions[i] = value;
      return joints;
    }
  }
  joints.names.push_back(name);
  joints.positions.push_back(value);
  return joints;
}

}  // namespace pickplace::drivers::ros1
