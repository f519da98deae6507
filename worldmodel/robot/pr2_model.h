#pragma once

#include <array>
#include <string>

#include <Eigen/Geometry>

namespace pickplace::worldmodel {

/// Nominal PR2 numbers from pr2_description (see shared PR2.md), in metres and radians, and the
/// head and laser chains the sensors hang from. Frames as the URDF names them.

inline constexpr double kFootprintToBaseLinkZ = 0.051;  ///< base_footprint -> base_link
inline constexpr double kTorsoMin = 0.0;                ///< torso_lift_joint hard limits
inline constexpr double kTorsoMax = 0.33;
inline constexpr double kHeadPanLimit = 3.007;  ///< head_pan_joint, symmetric
inline constexpr double kHeadTiltMin = -0.471238;
inline constexpr double kHeadTiltMax = 1.39626;
inline constexpr double kGripperMaxOpening = 0.09;

/// One revolute arm joint: name, hard limits (ignored when continuous), velocity limit.
struct JointSpec {
  const char* name;
  double lower;
  double upper;
  bool continuous;
  double max_velocity;  ///< rad/s
};

/// r_shoulder_pan ... r_wrist_roll, in chain order.
const std::array<JointSpec, 7>& Pr2RightArmJoints();

/// l_shoulder_pan ... l_wrist_roll: the right arm mirrored (pan and upper-arm roll limits
/// mirrored as in pr2_description).
const std::array<JointSpec, 7>& Pr2LeftArmJoints();

/// True when `value` is within the joint's limits (always for continuous joints), with `slack`.
bool WithinLimits(const JointSpec& joint, double value, double slack = 1e-9);

/// X_base_torso: torso_lift_link in base_link for a torso_lift_joint value.
Eigen::Isometry3d TorsoLiftPose(double torso_m);

/// X_base_head_plate: head_plate_frame in base_link (pan about z, then tilt about y; positive
/// tilt looks down).
Eigen::Isometry3d HeadPlatePose(double torso_m, double head_pan, double head_tilt);

/// X_base_narrow_stereo_optical: the left narrow-stereo camera's optical frame (z forward,
/// x right, y down) in base_link.
Eigen::Isometry3d NarrowStereoOpticalPose(double torso_m, double head_pan, double head_tilt);

/// Translation of the right narrow-stereo camera from the left one, in the left optical frame.
Eigen::Vector3d NarrowStereoRightCameraOffset();

/// X_base_laser_mount: laser_tilt_mount_link in base_link for a tilt angle (about y, positive
/// tilts the scan plane down). The scanner's fan lies in this frame's xy-plane, centred on +x.
Eigen::Isometry3d LaserTiltMountPose(double torso_m, double laser_tilt);

/// Head pan and tilt that point the narrow stereo camera's optical axis (approximately: the
/// camera sits off the tilt axis) at a point given in base_link. Iterates to within 1e-6 rad.
std::pair<double, double> HeadAnglesToLookAt(double torso_m, const Eigen::Vector3d& p_base);

/// Narrow stereo intrinsics: 640 x 480 pixels, 45 degree horizontal field of view.
struct NarrowStereoIntrinsics {
  int width = 640;
  int height = 480;
  double focal_px = 772.548518;
  double cx = 319.5;
  double cy = 239.5;
  double baseline_m = 0.09;
};

}  // namespace pickplace::worldmodel
