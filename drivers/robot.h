#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "pipeline/sensor_frame.h"
#include "worldmodel/robot/pr2_arm.h"

namespace pickplace::drivers {

/// One step of an arm command: a joint path of the right arm (waypoints joined by straight lines
/// in joint space, the first one where the arm is), or opening or closing the gripper.
struct ArmStep {
  enum class Kind { kPath, kOpenGripper, kCloseGripper };
  Kind kind = Kind::kPath;
  std::string name;  ///< "move", "approach", "lift", "retreat", "grasp", "release"
  std::vector<worldmodel::ArmJoints> path;  ///< kPath only; radians, chain order

  /// A joint path step.
  static ArmStep Path(std::string name, std::vector<worldmodel::ArmJoints> path) {
    return {Kind::kPath, std::move(name), std::move(path)};
  }
  /// Opens the gripper fully.
  static ArmStep Open(std::string name = "release") { return {Kind::kOpenGripper, name, {}}; }
  /// Closes the gripper until it meets something (or closes completely).
  static ArmStep Close(std::string name = "grasp") { return {Kind::kCloseGripper, name, {}}; }
};

/// A collision the robot had while it moved: which part of it touched what, where in the
/// command. Robot parts: "arm" (a link's collision sphere), "gripper" (finger spheres), "held"
/// (the object in the gripper), robot world parts by their names ("table_top", "cabinet_shelf0",
/// an object's id, "floor", "robot_body").
struct RobotContact {
  std::string step;    ///< the ArmStep's name
  std::string part;    ///< "arm", "gripper" or "held"
  int link = -1;       ///< worldmodel::ArmLink or kGripperFingerLink for arm and gripper parts
  std::string hit;     ///< what it touched
  double depth_m = 0;  ///< deepest penetration seen (0 when only an overlap is known)
  double first_fraction = 0;  ///< where along the step it started, 0 ... 1
  int samples = 0;            ///< how many checked configurations collided
};

/// How an arm command ended.
enum class ArmStatus {
  kDone,         ///< every step ran
  kRejected,     ///< not started: the path does not start where the arm is, or leaves limits
  kGraspFailed,  ///< ran, but the gripper closed on nothing (it closed completely)
  /// Stopped part-way through a path step (a controller fault or a preempted goal): the arm stays
  /// where it stopped and the remaining steps did not run; the joints tell where it is.
  kStopped,
};

/// "done", "rejected", "grasp failed", "stopped".
const char* ArmStatusName(ArmStatus status);

/// What running an arm command came to, with the sensor frame taken afterwards.
struct ArmResult {
  ArmStatus status = ArmStatus::kDone;
  std::string message;                 ///< why it failed, or a note (e.g. how far an object fell)
  std::vector<RobotContact> contacts;  ///< every collision while moving (the command still ran)
  double gripper_opening_m = 0.0;      ///< after the command
  /// The gripper closed on something and is still closed on it (false after an object slipped
  /// out of it, whatever the status).
  bool holding = false;
  double duration_s = 0.0;      ///< robot time the command took
  pipeline::SensorFrame frame;  ///< a laser sweep and a stereo frame after the command
};

/// The robot as the executor reaches it (docs/architecture.md, "The loop"): sensing, pointing the
/// head, running the right arm. Implemented by the simulated PR2 (drivers/sim) and the PR2 over
/// ROS. Every call returns the sensor frame taken after it, which pipeline::Perception turns into
/// the next world model. Frames are in base_link, units SI. Non-copyable.
class Robot {
 public:
  virtual ~Robot() = default;
  Robot(const Robot&) = delete;
  Robot& operator=(const Robot&) = delete;

  /// Scans the table: a full tilting-laser sweep and a narrow-stereo frame from the head's
  /// current pose.
  virtual pipeline::SensorFrame Scan() = 0;

  /// Points the head (pan/tilt, worldmodel::HeadAnglesToLookAt) at `p_base` and takes a new
  /// narrow-stereo frame (no laser sweep). Throws std::invalid_argument for a non-finite point.
  virtual pipeline::SensorFrame LookAt(const Eigen::Vector3d& p_base) = 0;

  /// Runs the steps in order. A command whose first path does not start at the arm's current
  /// configuration (or leaves the joint limits) is rejected before anything moves. Collisions
  /// are reported, not thrown.
  virtual ArmResult RunArm(const std::vector<ArmStep>& steps) = 0;

  /// A narrow-stereo frame from where the head points now (no laser sweep, nothing moves).
  virtual pipeline::SensorFrame Sense() = 0;

  /// The current joint state, named as in pr2_description (torso, head, both arms,
  /// r_gripper_joint as the opening in metres).
  virtual pipeline::JointState Joints() const = 0;

 protected:
  Robot() = default;
};

/// Right-arm joints (r_shoulder_pan ... r_wrist_roll) read from a joint state. Throws
/// std::invalid_argument when one is missing.
worldmodel::ArmJoints RightArmFromJoints(const pipeline::JointState& joints);

/// A named joint of a joint state, or `fallback` when it is missing.
double JointOr(const pipeline::JointState& joints, const std::string& name, double fallback);

}  // namespace pickplace::drivers
