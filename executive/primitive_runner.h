#pragma once

#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "drivers/robot.h"
#include "pipeline/object_tracker.h"
#include "pipeline/perception.h"
#include "planning/hpn/executor.h"
#include "planning/hpn/operator.h"
#include "planning/motion/pick_place.h"
#include "worldmodel/world_model.h"

namespace pickplace::executive {

/// The robot's side of one primitive: what the robot did and saw, for reports.
struct PrimitiveRecord {
  std::string name;               ///< "ScanPrimitive", ...
  std::vector<std::string> args;  ///< {"thing1", "loc_back"}
  bool success = true;
  std::string message;
  std::vector<drivers::RobotContact> contacts;  ///< collisions while it ran
  /// The object the primitive handled (picked or placed); contacts with it are expected.
  std::string handled;
  double perception_s = 0.0;  ///< wall-clock time of the perception update after it
  double robot_s = 0.0;       ///< robot time it took
  /// Arm commands: how the robot ended it (kDone when none was sent).
  drivers::ArmStatus arm_status = drivers::ArmStatus::kDone;
  /// The bound motion was corrupted before it was sent (an injected planner fault).
  bool motion_corrupted = false;
  /// The safety gate refused the motion: it collides in the current world model.
  bool gate_rejected = false;
  /// What the runner noticed and did about it: a missing laser sweep (the previous one kept), a
  /// stereo hole over a known object (remembered), an object that slipped, an arm that stopped.
  std::vector<std::string> notes;
};

/// Parameters of the runner; printed in reports.
struct PrimitiveRunnerParams {
  pipeline::PerceptionParams perception;
  /// Which perceived object is which, and what became of those not perceived.
  pipeline::ObjectTrackerParams tracker;
  /// A kept laser sweep (the newer one did not arrive) still shows the objects where they were
  /// when it was taken. An object that has moved more than this since (or is held now) leaves
  /// its old returns behind as phantom laser cells; they are dropped from the kept sweep, within
  /// the map's laser_known_margin_m of the object's old shape (metres).
  double sweep_moved_m = 0.02;
  bool drop_moved_from_kept_sweep = true;
  /// An object believed where a place set it down and not seen since (out of view) is grown by
  /// this much in the collision map (metres; its world model is not): the settle error and the
  /// grasp's own error, so that a move planned past it before it is looked at again keeps clear
  /// of where it truly is.
  double set_down_margin_m = 0.01;
};

/// Converts a planned pick or place (motion::ArmMotion) into robot steps: its segments in order,
/// the gripper closed where the motion starts holding the object and opened where it stops; a
/// pick (a motion that starts holding) opens the gripper where its approach starts when
/// `open_first` (the move runs with the gripper as it is, as it was planned).
std::vector<drivers::ArmStep> ArmStepsOf(const planning::motion::ArmMotion& motion,
                                         bool open_first);

/// The safety gate in front of every arm command: re-checks the motion's free-space moves
/// ("move" segments, the part a sampling planner answers) densely against `checker` (built on
/// the current world model's collision map, as the planner's) with the planner's validity rules
/// for moves (planning::motion::PathIsValid at `resolution_m`; movable objects in `movable` are
/// excepted, as the planner's tiers may pass through them: ClearX guards those). `arm` is the
/// robot as it is now (torso, gripper, held object). Returns nullopt when the motion may run,
/// else "planned path collides with <what> (<segment>, between waypoints i and i+1)".
std::optional<std::string> GateMotion(const planning::motion::CollisionChecker& checker,
                                      const planning::motion::RobotState& arm,
                                      const planning::motion::ArmMotion& motion,
                                      const std::set<std::string>& movable, double resolution_m);

/// Runs the pickplace domain's primitives on a drivers::Robot and re-perceives after each
/// (docs/architecture.md, "The loop": a Robot followed by Perception): ScanPrimitive scans,
/// LookPrimitive points the head at the object's perceived centre, PickPrimitive and PlacePrimitive
/// run the motion bound by SuggestPickMotion / SuggestPlaceMotion. Keeps what the robot knows of
/// itself (the arm, the gripper, the object it holds and in what grasp); which object is which is
/// the pipeline::ObjectTracker's, told what the robot picked, set down or let slip: an object set
/// down keeps its id where perception sees it anew, and objects out of the camera's view are
/// remembered (the collision map is rebuilt with them). Never reads ground truth. Non-copyable;
/// keeps a reference to the robot.
class PrimitiveRunner {
 public:
  PrimitiveRunner(drivers::Robot& robot, PrimitiveRunnerParams params = {});
  PrimitiveRunner(const PrimitiveRunner&) = delete;
  PrimitiveRunner& operator=(const PrimitiveRunner&) = delete;

  /// Called after every perception update with its result (ids already stable) and the frame
  /// it came from, before the world model is handed on.
  using PerceivedCallback =
      std::function<void(const pipeline::PerceptionResult&, const pipeline::SensorFrame&)>;
  void SetPerceivedCallback(PerceivedCallback callback) { perceived_ = std::move(callback); }

  /// Perceives the first world model: from a full scan (Robot::Scan: a laser sweep and a stereo
  /// frame, as the PR2's continuously tilting laser gives it) or, without `full_scan`, from the
  /// current stereo frame alone (Robot::Sense).
  worldmodel::WorldModel Start(bool full_scan = true);

  /// Runs one primitive and re-perceives; the new world model is returned through `world`.
  /// Expected failures (an unknown object, a failed grasp, a rejected path, nothing held to
  /// place, a motion the gate refuses, an object that slipped, an arm that stopped) are in the
  /// result. With `gate` (a checker on the current world model's collision map) every pick and
  /// place motion passes GateMotion first. Throws std::invalid_argument for an unknown primitive
  /// name or a primitive without its motion binding.
  planning::hpn::ExecutionResult Execute(const planning::hpn::Primitive& primitive,
                                         worldmodel::WorldModel* world,
                                         const planning::motion::CollisionChecker* gate = nullptr);

  /// An injected planner fault (pickplace trials): called with each pick or place primitive and
  /// a copy of its bound motion just before the gate and the robot; returns true when it
  /// changed the motion.
  using MotionFault =
      std::function<bool(const planning::hpn::Primitive&, planning::motion::ArmMotion*)>;
  void SetMotionFault(MotionFault fault) { motion_fault_ = std::move(fault); }
  /// The resolution of the gate's dense check, metres (the planner's move check by default).
  void SetGateResolution(double resolution_m) { gate_resolution_m_ = resolution_m; }

  /// Tracks objects with `tracker` (and its parameters) instead of a tracker of its own made from
  /// params().tracker: the live node's, so that the ids it publishes are the ones planning uses.
  /// Call before Start; `tracker` must outlive the runner.
  void ShareTracker(pipeline::ObjectTracker& tracker) { tracker_ = &tracker; }

  /// A final scan (laser sweep and stereo frame) and perception update, without a primitive.
  worldmodel::WorldModel Rescan();

  /// The arm as the robot knows it: torso, joints, gripper opening, held object and grasp.
  const planning::motion::RobotState& arm() const { return arm_; }
  /// Where the held object stood before it was picked (its pose in base_link), while holding.
  std::optional<Eigen::Isometry3d> X_base_picked_from() const;
  double head_pan() const { return head_pan_; }
  double head_tilt() const { return head_tilt_; }
  /// The perceived objects now (ids stable), base_link.
  const std::vector<worldmodel::ObjectModel>& objects() const { return objects_; }
  /// Every primitive run so far, in order.
  const std::vector<PrimitiveRecord>& records() const { return records_; }
  /// The objects the world model has lost (not seen where they were believed to be, or slipped
  /// and not seen since), with the note that says why, by id.
  std::map<std::string, std::string> lost() const { return tracker_->lost(); }
  /// Wall-clock seconds in perception updates so far (Start included).
  double perception_time_s() const { return perception_time_s_; }
  /// Process CPU time of the perception updates (and id keeping), seconds.
  double perception_cpu_s() const { return perception_cpu_s_; }
  int perception_updates() const { return perception_updates_; }
  const PrimitiveRunnerParams& params() const { return params_; }

 private:
  worldmodel::WorldModel Perceive(const pipeline::SensorFrame& frame, double* seconds);
  /// With a new sweep in `frame`, keeps the objects as it shows them; with a kept one, drops from
  /// laser_base_ the returns of those that have moved since it was taken, a note for each in
  /// `world` (drop_moved_from_kept_sweep).
  void CarveKeptSweep(const pipeline::SensorFrame& frame, worldmodel::WorldModel& world);
  /// Runs a pick or place primitive (Execute); returns whether the robot sent a frame back.
  bool RunArmPrimitive(const planning::hpn::Primitive& primitive,
                       const planning::motion::CollisionChecker* gate, PrimitiveRecord& rec,
                       pipeline::SensorFrame& frame);
  const worldmodel::ObjectModel* FindObject(const std::string& id) const;
  void ReadJoints(const pipeline::JointState& joints);
  /// Notes a frame whose laser sweep did not arrive; false when there is no earlier sweep.
  bool NoteMissingSweep(const pipeline::SensorFrame& frame, std::vector<std::string>* notes);

  drivers::Robot& robot_;
  PrimitiveRunnerParams params_;
  pipeline::Perception perception_;
  PerceivedCallback perceived_;
  MotionFault motion_fault_;
  double gate_resolution_m_ = planning::motion::MoveParams{}.check_resolution_m;
  bool have_sweep_ = false;  // a laser sweep has arrived
  pipeline::ObjectTracker own_tracker_;
  pipeline::ObjectTracker* tracker_ = &own_tracker_;  // own_tracker_ or a shared one
  /// The object the frame being perceived looked at (LookPrimitive), else empty.
  std::string looking_at_;
  std::vector<std::string> frame_notes_;  // notes of the current frame, for the world model
  planning::motion::RobotState arm_;
  double head_pan_ = 0.0;
  double head_tilt_ = 0.0;
  std::vector<worldmodel::ObjectModel> objects_;  // the last world model's
  /// The picked object's model at the time of the pick.
  std::optional<worldmodel::ObjectModel> picked_;
  std::vector<Eigen::Vector3d> laser_base_;  // the last sweep, cropped, base_link
  Eigen::Vector3d laser_origin_base_ = Eigen::Vector3d::Zero();
  /// The objects as they were perceived with the last sweep; those that moved since have their
  /// old returns dropped from laser_base_ (then `laser_carved_`: perception's own copy of the
  /// sweep still has them, so every map until the next sweep takes laser_base_ instead).
  std::vector<worldmodel::ObjectModel> sweep_objects_;
  bool laser_carved_ = false;
  std::vector<PrimitiveRecord> records_;
  double perception_time_s_ = 0.0;
  double perception_cpu_s_ = 0.0;
  int perception_updates_ = 0;
};

}  // namespace pickplace::executive
