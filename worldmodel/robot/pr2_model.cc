#include "worldmodel/robot/pr2_model.h"

#include <cmath>

#include "worldmodel/pose.h"

namespace pickplace::worldmodel {
namespace {

// Fixed offsets of pr2_description, parent -> child.
const Eigen::Vector3d kBaseToTorso(-0.05, 0.0, 0.739675);
const Eigen::Vector3d kTorsoToHeadPan(-0.01707, 0.0, 0.38145);
const Eigen::Vector3d kPanToTilt(0.068, 0.0, 0.0);
const Eigen::Vector3d kTiltToHeadPlate(0.0232, 0.0, 0.0645);
const Eigen::Vector3d kDoubleStereoToNarrow(0.045, 0.06, 0.0501);
const Eigen::Vector3d kTorsoToLaserMount(0.09893, 0.0, 0.227);

Eigen::Isometry3d Translation(const Eigen::Vector3d& t) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = t;
  return X;
}

Eigen::Isometry3d RotationAbout(const Eigen::Vector3d& axis, double angle) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  return X;
}

}  // namespace

const std::array<JointSpec, 7>& Pr2RightArmJoints() {
  static const std::array<JointSpec, 7> kJoints = {{
      {"r_shoulder_pan_joint", -2.2854, 0.7146, false, 2.088},
      {"r_shoulder_lift_joint", -0.5236, 1.3963, false, 2.082},
      {"r_upper_arm_roll_joint", -3.9, 0.8, false, 3.27},
      {"r_elbow_flex_joint", -2.3213, 0.0, false, 3.3},
      {"r_forearm_roll_joint", 0.0, 0.0, true, 3.6},
      {"r_wrist_flex_joint", -2.18, 0.0, false, 3.078},
      {"r_wrist_roll_joint", 0.0, 0.0, true, 3.6},
  }};
  return kJoints;
}

const std::array<JointSpec, 7>& Pr2LeftArmJoints() {
  static const std::array<JointSpec, 7> kJoints = {{
      {"l_shoulder_pan_joint", -0.7146, 2.2854, false, 2.088},
      {"l_shoulder_lift_joint", -0.5236, 1.3963, false, 2.082},
      {"l_upper_arm_roll_joint", -0.8, 3.9, false, 3.27},
      {"l_elbow_flex_joint", -2.3213, 0.0, false, 3.3},
      {"l_forearm_roll_joint", 0.0, 0.0, true, 3.6},
      {"l_wrist_flex_joint", -2.18, 0.0, false, 3.078},
      {"l_wrist_roll_joint", 0.0, 0.0, true, 3.6},
  }};
  return kJoints;
}

bool WithinLimits(const JointSpec& joint, double value, double slack) {
  if (!std::isfinite(value)) return false;
  return joint.continuous || (value >= joint.lower - slack && value <= joint.upper + slack);
}

Eigen::Isometry3d TorsoLiftPose(double torso_m) {
  return Translation(kBaseToTorso + Eigen::Vector3d(0, 0, torso_m));
}

Eigen::Isometry3d HeadPlatePose(double torso_m, double head_pan, double head_tilt) {
  return TorsoLiftPose(torso_m) * Translation(kTorsoToHeadPan) *
         RotationAbout(Eigen::Vector3d::UnitZ(), head_pan) * Translation(kPanToTilt) *
         RotationAbout(Eigen::Vector3d::UnitY(), head_tilt) * Translation(kTiltToHeadPlate);
}

Eigen::Isometry3d NarrowStereoOpticalPose(double torso_m, double head_pan, double head_tilt) {
  // head_plate_frame = sensor_mount_link = double_stereo_link; the optical frame is rotated
  // rpy (-pi/2, 0, -pi/2) from the camera link.
  return HeadPlatePose(torso_m, head_pan, head_tilt) * Translation(kDoubleStereoToNarrow) *
         MakePose(0, 0, 0, -M_PI / 2, 0, -M_PI / 2);
}

Eigen::Vector3d NarrowStereoRightCameraOffset() {
  // The right camera sits 0.09 m along the camera link's -y, which is the optical frame's +x.
  return {NarrowStereoIntrinsics{}.baseline_m, 0.0, 0.0};
}

Eigen::Isometry3d LaserTiltMountPose(double torso_m, double laser_tilt) {
  return TorsoLiftPose(torso_m) * Translation(kTorsoToLaserMount) *
         RotationAbout(Eigen::Vector3d::UnitY(), laser_tilt);
}

std::pair<double, double> HeadAnglesToLookAt(double torso_m, const Eigen::Vector3d& p_base) {
  double pan = 0.0, tilt = 0.0;
  // Fixed-point iteration: aim from where the camera currently is; converges in a few steps
  // because the camera's offset from the pan/tilt axes is small against the target distance.
  for (int i = 0; i < 50; ++i) {
    const Eigen::Isometry3d X = NarrowStereoOpticalPose(torso_m, pan, tilt);
    const Eigen::Vector3d d = p_base - X.translation();
    const Eigen::Vector3d axis = X.linear().col(2);
    const double target_pan = std::atan2(d.y(), d.x());
    const double target_tilt = std::atan2(-d.z(), std::hypot(d.x(), d.y()));
    const double axis_pan = std::atan2(axis.y(), axis.x());
    const double axis_tilt = std::atan2(-axis.z(), std::hypot(axis.x(), axis.y()));
    const double dpan = target_pan - axis_pan;
    const double dtilt = target_tilt - axis_tilt;
    pan += dpan;
    tilt += dtilt;
    if (std::abs(dpan) < 1e-7 && std::abs(dtilt) < 1e-7) break;
  }
  return {pan, tilt};
}

}  // namespace pickplace::worldmodel
