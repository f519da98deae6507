#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "drivers/robot.h"
#include "drivers/sim/simulated_pr2.h"
#include "worldmodel/robot/pr2_arm.h"
#include "worldmodel/scene.h"

namespace pickplace::drivers::sim {

/// Faults the simulated robot injects (issue 7, `pickplace trials`), each scheduled by count,
/// counting from 1 over the robot's lifetime (0: never). Each fires at most once.
struct SimulatedFaults {
  /// The held object slips out of the gripper part-way through the first path step after the
  /// k-th successful grasp (the pick's lift), at `slip_fraction` of that step: it falls and
  /// settles on the support below it as a released object does, and the fingers close on
  /// nothing.
  int slip_on_grasp = 0;
  double slip_fraction = 0.5;
  /// The k-th stereo frame has a hole: a rectangle of NaN pixels, the image's aspect, covering
  /// `hole_area_fraction` of it; `hole_u`, `hole_v` place it from the left/top (0) to the
  /// right/bottom (1) of the room left for it.
  int stereo_hole_on_frame = 0;
  double hole_area_fraction = 0.3;
  double hole_u = 0.5;
  double hole_v = 0.5;
  /// The k-th laser sweep (of a scan or at the end of an arm command) never arrives: the frame
  /// has no laser cloud and SensorFrame::laser_missing set.
  int missing_sweep = 0;
  /// The k-th path step stops at `stop_fraction` of its samples: ArmStatus::kStopped, the arm
  /// left where it stopped (holding what it held), the remaining steps not run.
  int stop_on_path_step = 0;
  double stop_fraction = 0.5;
};

/// The kinds of SimulatedFaults.
enum class SimFault { kSlip, kStereoHole, kMissingSweep, kStop };

/// "slip", "stereo_hole", "missing_sweep", "stop".
const char* SimFaultName(SimFault fault);

/// A fault that fired: which, its count (the k of its schedule), when (robot time) and what it
/// did.
struct FiredFault {
  SimFault kind = SimFault::kSlip;
  int count = 0;
  double robot_time_s = 0.0;
  std::string detail;
};

/// Parameters of primitive execution in the simulated world; printed in reports.
struct SimulatedRobotParams {
  SensorSimParams sensors;
  /// The true arm: MoveIt's spheres without the planner's padding (the planner pads them).
  worldmodel::RobotCollisionParams true_arm{0.0, worldmodel::kGripperMaxOpening};
  /// Dense check: no point of the arm or the held object moves more than this between two
  /// checked configurations, metres.
  double check_resolution_m = 0.005;
  /// Interpenetration up to this depth is resting contact, not a collision, metres.
  double contact_tolerance_m = 0.001;
  /// A path whose first waypoint is farther than this (joint distance, rad) from the arm is
  /// rejected.
  double start_tolerance_rad = 1e-3;
  /// The pads' gripping zone in r_gripper_tool_frame: x from -depth/2 to +depth/2 around
  /// `pad_centre_x_m`, z within +-pad_half_height_m, y between the fingers.
  double pad_centre_x_m = 0.005;
  double pad_depth_m = 0.05;
  double pad_half_height_m = 0.012;
  /// A released object settles on the support under it with a uniform random error of up to
  /// this much in x and y (metres) and in yaw (radians).
  double settle_position_error_m = 0.004;
  double settle_yaw_error_rad = 0.03;
  /// A released object that falls farther than this is reported (metres).
  double report_fall_m = 0.02;
  /// The arm moves at this fraction of its joints' velocity limits.
  double velocity_fraction = 0.5;
  double gripper_time_s = 1.0;  ///< opening or closing
  double head_time_s = 0.5;     ///< pointing the head
  /// Points of the held object are cut from the clouds, as the PR2's robot self filter does.
  bool self_filter_held = true;
  /// The observer sees the robot every time the tool has moved this far (and at every step's
  /// end), metres.
  double observe_step_m = 0.03;
  /// Injected faults (none by default).
  SimulatedFaults faults;
};

/// What the observer is shown: the true scene (the arm, head, gripper and object poses as they
/// are now) and what the robot is doing.
struct SimulatedMoment {
  const worldmodel::Scene& truth;
  const std::string& step;                 ///< "scan", "look", an ArmStep's name
  const std::optional<std::string>& held;  ///< the true id of the held object
};

/// The simulated PR2 executing primitives (issue 5; docs/architecture.md, "The loop"): it runs the
/// right arm along joint paths, checks every motion densely against the true scene (the unpadded
/// arm spheres and the held object against the table, cabinet and every object, the floor, and the
/// robot's own body boxes) and reports each collision with what was hit; closing the gripper on
/// an object attaches it at its true relative pose (centred between the pads), opening it
/// releases the object, which settles upright on the support below with a small seeded random
/// pose error. Its sensors (SimulatedPr2) then see the new true scene. Faults scheduled in
/// SimulatedRobotParams::faults fire at their counts and are recorded (fired_faults()).
/// Deterministic for a seed. Non-copyable.
class SimulatedRobot : public Robot {
 public:
  /// Throws std::invalid_argument when the scene's solids cannot be built.
  SimulatedRobot(worldmodel::Scene scene, SimulatedRobotParams params, std::uint64_t seed);

  pipeline::SensorFrame Scan() override;
  pipeline::SensorFrame Sense() override;
  pipeline::SensorFrame LookAt(const Eigen::Vector3d& p_base) override;
  ArmResult RunArm(const std::vector<ArmStep>& steps) override;
  pipeline::JointState Joints() const override;

  /// Every collision of the arm at `q` (with the gripper and held object as they are now)
  /// against the true scene; what RunArm checks at each sample. Throws std::invalid_argument for
  /// non-finite joints.
  std::vector<RobotContact> ContactsAt(const worldmodel::ArmJoints& q) const;

  /// Called at every observed moment (see SimulatedRobotParams::observe_step_m); none by default.
  void SetObserver(std::function<void(const SimulatedMoment&)> observer) {
    observer_ = std::move(observer);
  }

  /// Ground truth, for tests, reports and the final check; the planner never reads it.
  const worldmodel::Scene& truth() const { return scene_; }
  /// The true id of the held object, if any.
  const std::optional<std::string>& held() const { return held_; }
  /// X_tool_object of the held object (valid while held()).
  const Eigen::Isometry3d& X_tool_held() const { return X_tool_held_; }
  /// X_base_tool now.
  Eigen::Isometry3d ToolPose() const;
  const SimulatedRobotParams& params() const { return params_; }
  /// Robot time, seconds.
  double now_s() const { return sensors_.now_s(); }
  /// The injected faults that fired so far, in order.
  const std::vector<FiredFault>& fired_faults() const { return fired_; }
  /// Counts so far (what the fault schedules count): successful grasps, stereo frames, laser
  /// sweeps asked for, path steps started.
  int grasps() const { return grasps_; }
  int stereo_frames() const { return stereo_frames_; }
  int laser_sweeps() const { return laser_sweeps_; }
  int path_steps() const { return path_steps_; }

 private:
  struct Solids;
  Solids SolidsInBase() const;
  std::vector<RobotContact> Check(const Solids& solids, const worldmodel::ArmJoints& q) const;
  /// Rejects (ArmStatus::kRejected, with why) steps with a waypoint that is not finite or
  /// outside the joint limits, or whose first path does not start where the arm is.
  void ValidateSteps(const std::vector<ArmStep>& steps, ArmResult* result) const;
  /// Runs one path step, checked densely, adding its time, contacts and notes to `result` and
  /// `notes`; false when the scheduled stop fault ended it there.
  bool RunPath(const ArmStep& step, ArmResult* result, std::vector<std::string>* notes);
  /// The scheduled slip at `sample` of `total`: the held object drops and becomes a solid.
  void Slip(const ArmStep& step, int sample, int total, Solids* solids,
            std::vector<std::string>* notes);
  void MoveHeld();
  bool Grasp(std::string* message);
  void Release(std::string* message);
  void Fired(SimFault kind, int count, std::string detail);
  pipeline::SensorFrame Capture(bool laser);
  void Observe(const std::string& step);

  worldmodel::Scene scene_;
  SimulatedRobotParams params_;
  SimulatedPr2 sensors_;
  bool sensors_stale_ = false;
  std::mt19937_64 rng_;
  std::optional<std::string> held_;
  Eigen::Isometry3d X_tool_held_ = Eigen::Isometry3d::Identity();
  std::function<void(const SimulatedMoment&)> observer_;
  int grasps_ = 0;
  int stereo_frames_ = 0;
  int laser_sweeps_ = 0;
  int path_steps_ = 0;
  bool slip_armed_ = false;  // the scheduled grasp happened: the next path step slips
  std::vector<FiredFault> fired_;
};

}  // namespace pickplace::drivers::sim
