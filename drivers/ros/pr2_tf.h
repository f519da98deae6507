#pragma once

// The PR2's tf tree and joint states as ROS messages, for the simulated robot. Includes ROS
// headers: only drivers/ros and its tests include this file.

#include <string>
#include <vector>

#include <geometry_msgs/TransformStamped.h>
#include <sensor_msgs/JointState.h>

#include "pipeline/sensor_frame.h"

namespace pickplace::drivers::ros1 {

/// Frame names of the PR2 the project uses (pr2_description's).
inline constexpr const char* kBaseFrame = "base_link";
inline constexpr const char* kStereoFrame = "narrow_stereo_optical_frame";
inline constexpr const char* kLaserFrame = "laser_tilt_link";
inline constexpr const char* kLaserMountFrame = "laser_tilt_mount_link";
inline constexpr const char* kLaserTiltJoint = "laser_tilt_mount_joint";

/// The fixed joints of the PR2's sensor chains as tf_static publishes them: head_tilt_link ->
/// head_plate_frame -> sensor_mount_link -> double_stereo_link -> narrow_stereo_link ->
/// narrow_stereo_optical_frame, and laser_tilt_mount_link -> laser_tilt_link. Offsets from
/// pr2_description (shared PR2.md). The simulated scanner measures from the mount's origin, so
/// laser_tilt_link coincides with laser_tilt_mount_link here (a real PR2 publishes its own).
std::vector<geometry_msgs::TransformStamped> Pr2StaticTransforms(const ros::Time& stamp);

/// The moving joints as /tf carries them at `stamp`: base_link -> torso_lift_link
/// (torso_lift_joint, metres), torso_lift_link -> head_pan_link -> head_tilt_link (head_pan_joint,
/// head_tilt_joint), torso_lift_link -> laser_tilt_mount_link (laser_tilt_mount_joint, radians).
/// Joints missing from `joints` count as 0.
std::vector<geometry_msgs::TransformStamped> Pr2DynamicTransforms(
    const pipeline::JointState& joints, const ros::Time& stamp);

/// A sensor_msgs/JointState of `joints` at `stamp`.
sensor_msgs::JointState ToJointStateMsg(const pipeline::JointState& joints, const ros::Time& stamp);

/// The joint state of a message (names and positions; velocities and efforts dropped).
pipeline::JointState FromJointStateMsg(const sensor_msgs::JointState& msg);

/// `joints` with `name` set to `value` (appended when absent).
pipeline::JointState WithJoint(pipeline::JointState joints, const std::string& name, double value);

}  // namespace pickplace::drivers::ros1
