#include "worldmodel/robot/pr2_arm.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace pickplace::worldmodel {
namespace {

Eigen::Isometry3d Translation(double x, double y, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

Eigen::Isometry3d RotationAbout(const Eigen::Vector3d& axis, double angle) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  return X;
}

// The seven-joint chain from a shoulder pan origin given in torso_lift_link. Both arms share the
// axes (z, y, x, y, x, y, x) and the offsets; only the shoulder's y differs.
ArmLinkPoses ArmChain(double torso_m, double shoulder_y, const ArmJoints& q) {
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d y = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  ArmLinkPoses out;
  Eigen::Isometry3d X =
      TorsoLiftPose(torso_m) * Translation(0, shoulder_y, 0) * RotationAbout(z, q[0]);
  out.X_base_link[kShoulderPanLink] = X;
  X = X * Translation(kShoulderLiftX, 0, 0) * RotationAbout(y, q[1]);
  out.X_base_link[kShoulderLiftLink] = X;
  X = X * RotationAbout(x, q[2]);
  out.X_base_link[kUpperArmRollLink] = X;
  X = X * Translation(kUpperArmLength, 0, 0) * RotationAbout(y, q[3]);
  out.X_base_link[kElbowFlexLink] = X;
  X = X * RotationAbout(x, q[4]);
  out.X_base_link[kForearmRollLink] = X;
  X = X * Translation(kForearmLength, 0, 0) * RotationAbout(y, q[5]);
  out.X_base_link[kWristFlexLink] = X;
  X = X * RotationAbout(x, q[6]);
  out.X_base_link[kWristRollLink] = X;
  out.X_base_tool = X * Translation(kToolOffsetX, 0, 0);
  return out;
}

// In-place right multiplication of a rotation matrix by an elementary rotation: only two columns
// change, which is what makes RightArmToolPose cheap.
inline void PostRotateZ(Eigen::Matrix3d& R, double a) {
  const double c = std::cos(a), s = std::sin(a);
  const Eigen::Vector3d c0 = R.col(0);
  R.col(0) = c * c0 + s * R.col(1);
  R.col(1) = c * R.col(1) - s * c0;
}
inline void PostRotateY(Eigen::Matrix3d& R, double a) {
  const double c = std::cos(a), s = std::sin(a);
  const Eigen::Vector3d c0 = R.col(0);
  R.col(0) = c * c0 - s * R.col(2);
  R.col(2) = s * c0 + c * R.col(2);
}
inline void PostRotateX(Eigen::Matrix3d& R, double a) {
  const double c = std::cos(a), s = std::sin(a);
  const Eigen::Vector3d c1 = R.col(1);
  R.col(1) = c * c1 + s * R.col(2);
  R.col(2) = c * R.col(2) - s * c1;
}

struct LocalSphere {
  Eigen::Vector3d centre;
  double radius_m;
};

// The MoveIt PR2 sphere set (shared PR2.md), per link, plus the fillers this model adds where the
// MoveIt set leaves the real link uncovered. The nominal link cross-sections the fillers are sized
// for (radius about the link's axis): upper arm 0.06 m, forearm 0.04 m, wrist and palm 0.03 m,
// fingers 0.01 m; tests/worldmodel/robot/pr2_arm_test.cc samples those tubes and checks that the
// unpadded union covers them.
//
// Upper arm (lift axis -> elbow): the pan link's 0.18 m sphere is centred 0.01 m from the lift
// axis, so it covers the first ~0.16 m of the upper arm at any lift angle, and MoveIt's four
// upper-arm spheres overlap enough for the rest and the elbow (0.40 / 0.105): no filler needed.
const LocalSphere kShoulderPanSpheres[] = {{{0.09, 0, 0}, 0.18}};
const LocalSphere kUpperArmSpheres[] = {
    {{0.18, 0, 0}, 0.11}, {{0.26, 0, 0}, 0.08}, {{0.3275, 0, 0}, 0.08}, {{0.40, 0, 0}, 0.105}};
// Forearm (elbow -> wrist): MoveIt's off-axis pairs are only ~0.04 m thick along z and leave a
// 0.04 m tube uncovered between them (a 0.05 m sphere 0.0275 m off axis reaches only 0.042 m up
// from the axis, and only within 0.012 m of its own x); three on-axis fillers of 0.05 m, 0.06 m
// apart, close the forearm down to the wrist.
const LocalSphere kForearmSpheres[] = {{{0.13, 0, 0.005}, 0.075},   {{0.20, 0.025, 0}, 0.055},
                                       {{0.20, -0.025, 0}, 0.055},  {{0.265, 0.0275, 0}, 0.05},
                                       {{0.265, -0.0275, 0}, 0.05}, {{0.32, 0.0225, 0}, 0.05},
                                       {{0.32, -0.0225, 0}, 0.05},  {{0.20, 0, 0}, 0.05},
                                       {{0.26, 0, 0}, 0.05},        {{0.32, 0, 0}, 0.05}};
// Wrist flex link: MoveIt has no sphere here; the joint housing at the wrist centre gets one, so
// the wrist stays covered however far it flexes.
const LocalSphere kWristFlexSpheres[] = {{{0, 0, 0}, 0.05}};
// Palm (wrist roll link): MoveIt's spheres start 0.0325 m past the wrist centre; a filler at
// 0.03 m bridges the wrist sphere and the palm.
const LocalSphere kPalmSpheres[] = {{{0.0725, 0.0175, 0}, 0.04},
                                    {{0.0725, -0.0175, 0}, 0.04},
                                    {{0.0925, 0, 0}, 0.04},
                                    {{0.03, 0, 0}, 0.04}};
// Fingers, in r_gripper_l_finger_link / r_gripper_l_finger_tip_link (the +y finger); the -y finger
// is its mirror image in the palm's xz-plane.
const LocalSphere kFingerSpheres[] = {{{0.03, 0.025, 0}, 0.04}, {{0.08, 0.0175, 0}, 0.035}};
const LocalSphere kFingertipSpheres[] = {{{0.015, -0.005, 0}, 0.03}, {{0.035, -0.005, 0}, 0.02}};

template <size_t N>
void AppendSpheres(const Eigen::Isometry3d& X_base_link, const LocalSphere (&local)[N], int link,
                   double padding_m, std::vector<RobotSphere>& out) {
  for (const LocalSphere& s : local) {
    out.push_back({X_base_link * s.centre, s.radius_m + padding_m, link});
  }
}

// Finger and fingertip sphere centres (and radii) in the palm frame for a finger angle.
std::vector<LocalSphere> FingerSpheresInPalm(double finger_angle) {
  std::vector<LocalSphere> out;
  for (const double side : {1.0, -1.0}) {
    // The +y finger opens by +angle about z and its tip counter-rotates to stay parallel; the -y
    // finger mirrors it.
    const Eigen::Isometry3d X_palm_finger =
        Translation(kFingerJointX, side * kFingerJointY, 0) *
        RotationAbout(Eigen::Vector3d::UnitZ(), side * finger_angle);
    const Eigen::Isometry3d X_palm_tip =
        X_palm_finger * Translation(kFingerLength, side * kFingerTipY, 0) *
        RotationAbout(Eigen::Vector3d::UnitZ(), -side * finger_angle);
    const Eigen::Vector3d mirror(1.0, side, 1.0);
    for (const LocalSphere& s : kFingerSpheres) {
      out.push_back({X_palm_finger * s.centre.cwiseProduct(mirror), s.radius_m});
    }
    for (const LocalSphere& s : kFingertipSpheres) {
      out.push_back({X_palm_tip * s.centre.cwiseProduct(mirror), s.radius_m});
    }
  }
  return out;
}

void CheckFinite(double torso_m, const ArmJoints& q, const char* what) {
  bool finite = std::isfinite(torso_m);
  for (const double v : q) finite = finite && std::isfinite(v);
  if (!finite) {
    throw std::invalid_argument(std::string(what) + ": torso and joint values must be finite");
  }
}

void CheckParams(const RobotCollisionParams& params, const char* what) {
  if (!std::isfinite(params.padding_m) || params.padding_m < 0.0) {
    throw std::invalid_argument(std::string(what) + ": padding_m must be finite and >= 0, got " +
                                std::to_string(params.padding_m));
  }
  if (!std::isfinite(params.gripper_opening_m)) {
    throw std::invalid_argument(std::string(what) + ": gripper_opening_m must be finite");
  }
}

// The axis-aligned bounding box, in a link's frame, of spheres given in that frame, as an
// oriented box in base_link, grown by `padding_m`.
template <typename Spheres>
OrientedBox BoundingBoxOf(const Eigen::Isometry3d& X_base_link, const Spheres& spheres,
                          double padding_m) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = Eigen::Vector3d::Constant(-1e9);
  for (const LocalSphere& s : spheres) {
    lo = lo.cwiseMin(s.centre - Eigen::Vector3d::Constant(s.radius_m));
    hi = hi.cwiseMax(s.centre + Eigen::Vector3d::Constant(s.radius_m));
  }
  Eigen::Isometry3d X = X_base_link;
  X.translation() = X_base_link * (0.5 * (lo + hi));
  return OrientedBox(X, 0.5 * (hi - lo) + Eigen::Vector3d::Constant(padding_m));
}

// A box given by its corner ranges in a frame F (lo, hi in F), as an oriented box in base_link.
OrientedBox BoxFromRange(const Eigen::Isometry3d& X_base_F, const Eigen::Vector3d& lo_F,
                         const Eigen::Vector3d& hi_F, double padding_m) {
  Eigen::Isometry3d X = X_base_F;
  X.translation() = X_base_F * (0.5 * (lo_F + hi_F));
  return OrientedBox(X, 0.5 * (hi_F - lo_F) + Eigen::Vector3d::Constant(padding_m));
}

}  // namespace

ArmLinkPoses RightArmForwardKinematics(double torso_m, const ArmJoints& q) {
  return ArmChain(torso_m, kRightShoulderY, q);
}

ArmLinkPoses LeftArmForwardKinematics(double torso_m, const ArmJoints& q) {
  return ArmChain(torso_m, -kRightShoulderY, q);
}

Eigen::Isometry3d RightArmToolPose(double torso_m, const ArmJoints& q) {
  // Every link offset after the pan is along the parent's x axis, so the position accumulates
  // first columns of the partial rotations: p = p_pan + R0 x 0.1 + R2 x 0.4 + R4 x 0.321 + R6 x
  // 0.18.
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  PostRotateZ(R, q[0]);
  Eigen::Vector3d p(-0.05, kRightShoulderY, 0.739675 + torso_m);
  p += kShoulderLiftX * R.col(0);
  PostRotateY(R, q[1]);
  PostRotateX(R, q[2]);
  p += kUpperArmLength * R.col(0);
  PostRotateY(R, q[3]);
  PostRotateX(R, q[4]);
  p += kForearmLength * R.col(0);
  PostRotateY(R, q[5]);
  PostRotateX(R, q[6]);
  p += kToolOffsetX * R.col(0);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = p;
  return X;
}

double FingerAngleFromOpening(double gripper_opening_m) {
  if (!std::isfinite(gripper_opening_m)) {
    throw std::invalid_argument("FingerAngleFromOpening: the gripper opening must be finite");
  }
  const double opening = std::clamp(gripper_opening_m, 0.0, kGripperMaxOpening);
  return std::asin(opening / (2.0 * kFingerLength));
}

std::vector<RobotSphere> RightArmSpheres(double torso_m, const ArmJoints& q,
                                         const RobotCollisionParams& params) {
  CheckFinite(torso_m, q, "RightArmSpheres");
  CheckParams(params, "RightArmSpheres");
  const ArmLinkPoses poses = RightArmForwardKinematics(torso_m, q);
  const double pad = params.padding_m;
  std::vector<RobotSphere> out;
  out.reserve(32);
  AppendSpheres(poses.X_base_link[kShoulderPanLink], kShoulderPanSpheres, kShoulderPanLink, pad,
                out);
  AppendSpheres(poses.X_base_link[kUpperArmRollLink], kUpperArmSpheres, kUpperArmRollLink, pad,
                out);
  AppendSpheres(poses.X_base_link[kForearmRollLink], kForearmSpheres, kForearmRollLink, pad, out);
  AppendSpheres(poses.X_base_link[kWristFlexLink], kWristFlexSpheres, kWristFlexLink, pad, out);
  AppendSpheres(poses.X_base_link[kWristRollLink], kPalmSpheres, kWristRollLink, pad, out);
  const Eigen::Isometry3d& X_base_palm = poses.X_base_link[kWristRollLink];
  for (const LocalSphere& s :
       FingerSpheresInPalm(FingerAngleFromOpening(params.gripper_opening_m))) {
    out.push_back({X_base_palm * s.centre, s.radius_m + pad, kGripperFingerLink});
  }
  return out;
}

std::vector<OrientedBox> RobotBodyBoxes(double torso_m, const RobotCollisionParams& params) {
  if (!std::isfinite(torso_m)) {
    throw std::invalid_argument("RobotBodyBoxes: torso_m must be finite");
  }
  CheckParams(params, "RobotBodyBoxes");
  const double pad = params.padding_m;
  const Eigen::Isometry3d X_base_torso = TorsoLiftPose(torso_m);
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  std::vector<OrientedBox> out;

  // Base: pr2_description's 0.65 x 0.65 footprint, from the floor (base_link is 0.051 above it) to
  // the base's top surface at z = base_size_z = 0.23 in base_link (the URDF places its thin
  // collision plate so that its top matches the top of the base).
  out.push_back(
      BoxFromRange(I, {-0.325, -0.325, -kFootprintToBaseLinkZ}, {0.325, 0.325, 0.23}, pad));
  // Base laser (hokuyo at (0.275, 0, 0.252), a 0.06 x 0.06 x 0.03 box 0.023 above it): from the
  // base top to the top of the scanner.
  out.push_back(BoxFromRange(I, {0.245, -0.03, 0.23}, {0.305, 0.03, 0.29}, pad));

  // Everything near the shoulders is kept out of the swept volume of the right shoulder pan
  // link's sphere (0.18 m + padding about a point 0.09 m from the pan axis, over the pan range), so
  // that the pan link, which is mounted on the torso, never registers a self-collision: the
  // collision checker can test every arm sphere against every box. The part of the chest inside
  // that sweep is represented by the shoulder spheres themselves.
  //
  // Torso column (the fixed spine plus the lower torso_lift_link, which slides inside it): behind
  // the shoulder axes (torso_lift_link x -0.275 ... -0.05, the base's back edge to 5 cm behind the
  // shoulders; its centre of mass is at x -0.1), 0.32 m wide, from the base top up to 0.21 m below
  // the shoulder axes. Its top moves with the torso.
  out.push_back(BoxFromRange(X_base_torso, {-0.275, -0.16, 0.23 - 0.739675 - torso_m},
                             {-0.05, 0.16, -0.21}, pad));
  // Tilting laser (laser_tilt_mount_link at (0.09893, 0, 0.227) in torso_lift_link): a Hokuyo
  // UTM-30LX (0.06 x 0.06 x 0.087) on its tilting bracket, enveloped for all tilt angles.
  out.push_back(BoxFromRange(X_base_torso, {0.09893 - 0.05, -0.04, 0.227 - 0.035},
                             {0.09893 + 0.05, 0.04, 0.227 + 0.065}, pad));
  // Head: an envelope of head_pan_link, head_tilt_link and the sensor head (stereo cameras and
  // projector reach about 0.15 m ahead of the tilt axis) for every pan and tilt: 0.2 m around the
  // pan axis (at (-0.01707, 0, 0.38145) in torso_lift_link), from 5 cm below the pan origin to
  // 0.25 m above it.
  out.push_back(BoxFromRange(X_base_torso, {-0.01707 - 0.2, -0.2, 0.38145 - 0.05},
                             {-0.01707 + 0.2, 0.2, 0.38145 + 0.25}, pad));

  // The left arm, tucked (kLeftArmTucked), from the same MoveIt sphere set mirrored in y: each
  // link's spheres bounded by a box in that link's frame.
  const ArmJoints q_left = kLeftArmTucked;
  const ArmLinkPoses left = LeftArmForwardKinematics(torso_m, q_left);
  // Left shoulder pan link: the bounding box of its 0.18 m sphere, cut 0.08 m left of the torso's
  // centre plane, where the right shoulder's sweep begins.
  {
    const Eigen::Isometry3d& X_base_pan = left.X_base_link[kShoulderPanLink];
    // Left shoulder at y = +0.188; in the pan link's frame the cut lies at about y = 0.08 - 0.188
    // (the tucked pan angle is only 0.06 rad).
    out.push_back(BoxFromRange(X_base_pan, {0.09 - 0.18, 0.08 + kRightShoulderY, -0.18},
                               {0.09 + 0.18, 0.18, 0.18}, pad));
  }
  // Left upper arm: the bounding box of its four spheres.
  out.push_back(BoundingBoxOf(left.X_base_link[kUpperArmRollLink], kUpperArmSpheres, pad));
  // Left forearm and wrist.
  {
    std::vector<LocalSphere> spheres(std::begin(kForearmSpheres), std::end(kForearmSpheres));
    for (const LocalSphere& s : kWristFlexSpheres) {
      spheres.push_back({s.centre + Eigen::Vector3d(kForearmLength, 0, 0), s.radius_m});
    }
    out.push_back(BoundingBoxOf(left.X_base_link[kForearmRollLink], spheres, pad));
  }
  // Left gripper, closed (it is tucked empty): palm and fingers.
  {
    std::vector<LocalSphere> spheres(std::begin(kPalmSpheres), std::end(kPalmSpheres));
    for (const LocalSphere& s : FingerSpheresInPalm(0.0)) spheres.push_back(s);
    out.push_back(BoundingBoxOf(left.X_base_link[kWristRollLink], spheres, pad));
  }
  return out;
}

}  // namespace pickplace::worldmodel
