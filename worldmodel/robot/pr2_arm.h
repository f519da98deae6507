#pragma once

#include <array>
#include <vector>

#include <Eigen/Geometry>

#include "worldmodel/oriented_box.h"
#include "worldmodel/robot/pr2_model.h"

namespace pickplace::worldmodel {

/// The PR2 right arm's seven joint values, r_shoulder_pan_joint ... r_wrist_roll_joint (chain
/// order of Pr2RightArmJoints()), in radians.
using ArmJoints = std::array<double, 7>;

/// Indices of the right arm's moving links, in chain order. Each link frame sits at its joint's
/// origin, rotated by the joint value (URDF convention); fixed children (upper_arm_link,
/// forearm_link, gripper_palm_link) coincide with their parents.
enum ArmLink : int {
  kShoulderPanLink = 0,
  kShoulderLiftLink = 1,
  kUpperArmRollLink = 2,
  kElbowFlexLink = 3,
  kForearmRollLink = 4,
  kWristFlexLink = 5,
  kWristRollLink = 6,
  kArmLinkCount = 7,
};

/// Fixed offsets of the right arm's chain (pr2_description, shared PR2.md), metres. Every joint
/// origin after the shoulder pan lies on its parent's x axis.
inline constexpr double kRightShoulderY = -0.188;  ///< r_shoulder_pan_joint in torso_lift_link (y)
inline constexpr double kShoulderLiftX = 0.1;      ///< pan -> lift, along the pan link's x
inline constexpr double kUpperArmLength = 0.4;     ///< upper-arm roll -> elbow flex
inline constexpr double kForearmLength = 0.321;    ///< forearm roll -> wrist flex
inline constexpr double kToolOffsetX = 0.18;       ///< wrist roll (palm) -> r_gripper_tool_frame
inline constexpr double kFingerJointX = 0.07691;   ///< palm -> finger joints, x (y is +-0.01)
inline constexpr double kFingerJointY = 0.01;
inline constexpr double kFingerLength = 0.09137;  ///< finger joint -> fingertip joint, x
inline constexpr double kFingerTipY = 0.00495;    ///< finger joint -> fingertip joint, y

/// The standard arm configurations of pr2_tuck_arms (radians, chain order): the right arm tucked
/// and at its side ("untucked"), and the left arm tucked (left-arm joint order, l_shoulder_pan
/// ...).
inline constexpr std::array<double, 7> kRightArmTucked = {
    -0.023593, 1.1072800, -1.5566882, -2.124408, -1.4175, -1.8417, 0.21436};
inline constexpr std::array<double, 7> kRightArmUntucked = {-0.4, 1.0, 0.0, -2.05, 0.0, -0.1, 0.0};
inline constexpr std::array<double, 7> kLeftArmTucked = {
    0.06024, 1.248526, 1.789070, -1.683386, -1.7343417, -0.0962141, -0.0864407};

/// Poses of the right arm's links and of r_gripper_tool_frame, all in base_link.
struct ArmLinkPoses {
  std::array<Eigen::Isometry3d, kArmLinkCount> X_base_link;
  Eigen::Isometry3d X_base_tool = Eigen::Isometry3d::Identity();
};

/// Forward kinematics of the PR2 right arm from the pr2_description numbers (shared PR2.md) for a
/// torso_lift_joint value (m) and joint values. Joint values outside their limits are computed
/// anyway (check limits with WithinLimits).
ArmLinkPoses RightArmForwardKinematics(double torso_m, const ArmJoints& q);

/// X_base_tool: r_gripper_tool_frame in base_link; the same as RightArmForwardKinematics(...)
/// .X_base_tool, faster.
Eigen::Isometry3d RightArmToolPose(double torso_m, const ArmJoints& q);

/// Forward kinematics of the PR2 left arm (the right arm mirrored in y: shoulder at y +0.188, the
/// same joint axes) for left-arm joint values; used for the tucked left arm's collision boxes.
ArmLinkPoses LeftArmForwardKinematics(double torso_m, const ArmJoints& q);

/// Finger joint angle (rad) of r_gripper_l_finger_joint for a gripper opening (m, clamped to
/// 0 ... kGripperMaxOpening): the fingertip pads stay parallel and each moves kFingerLength *
/// sin(angle) sideways, so opening = 2 * kFingerLength * sin(angle). Throws std::invalid_argument
/// on a non-finite opening.
double FingerAngleFromOpening(double gripper_opening_m);

/// A sphere of the robot's collision model, in base_link.
struct RobotSphere {
  Eigen::Vector3d centre;
  double radius_m = 0.0;
  int link = -1;  ///< ArmLink index, or kGripperFingerLink for finger spheres
};

/// Link index used for the finger and fingertip spheres (they move with the gripper opening).
inline constexpr int kGripperFingerLink = kArmLinkCount;

/// Padding and gripper state of the collision model.
struct RobotCollisionParams {
  /// Added to every sphere radius and box half-extent: covers the difference between the sphere
  /// model (MoveIt's PR2 configuration, shared PR2.md) and the real link meshes.
  double padding_m = 0.01;
  double gripper_opening_m = 0.09;  ///< 0 ... kGripperMaxOpening
};

/// The right arm (and gripper) as spheres in base_link for a configuration: MoveIt's PR2 sphere
/// set plus fillers where it leaves the links uncovered, each radius grown by params.padding_m;
/// finger spheres placed for params.gripper_opening_m (clamped to 0 ... kGripperMaxOpening).
/// Always the same number of spheres in the same order, each with the link it rides on. Throws
/// std::invalid_argument on non-finite input, a negative padding or a non-finite opening.
std::vector<RobotSphere> RightArmSpheres(double torso_m, const ArmJoints& q,
                                         const RobotCollisionParams& params = {});

/// Indices of the boxes RobotBodyBoxes returns, in order.
enum BodyBox : int {
  kBaseBox = 0,      ///< the mobile base, floor to its top at z 0.23
  kBaseLaserBox,     ///< the base laser on the base's front edge
  kTorsoColumnBox,   ///< spine and lower torso_lift_link, behind and below the shoulders
  kTiltLaserBox,     ///< the tilting laser below the head
  kHeadBox,          ///< head pan/tilt and the sensor head, for every pan and tilt
  kLeftShoulderBox,  ///< the left shoulder pan link
  kLeftUpperArmBox,  ///< the tucked left arm (kLeftArmTucked): upper arm,
  kLeftForearmBox,   ///< forearm and wrist,
  kLeftGripperBox,   ///< palm and closed fingers
  kBodyBoxCount,
};

/// The fixed body (base, torso, head, the tucked left arm) as oriented boxes in base_link, padded;
/// the arm must not enter them (self-collision). Indexed by BodyBox. The boxes stay clear of the
/// swept volume of the right shoulder pan link's sphere (at the default padding), so every arm
/// sphere may be tested against every box. Sources and choices: worldmodel/robot/pr2_arm.cc and
/// planning/README.md. Throws std::invalid_argument on a non-finite torso or bad params.
std::vector<OrientedBox> RobotBodyBoxes(double torso_m, const RobotCollisionParams& params = {});

}  // namespace pickplace::worldmodel
