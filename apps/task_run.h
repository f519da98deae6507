#pragma once

// One task in the simulated world, in process: what `pickplace run` does once and `pickplace
// trials` does N times (issues 5 and 7).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "apps/primitive_runner.h"
#include "drivers/robot.h"
#include "drivers/sim/simulated_robot.h"
#include "worldmodel/scene.h"

namespace pickplace::apps {

/// The swap goal of datasets/scenes/swap.yaml.
inline constexpr char kSwapGoal[] = "KIn(thing1, loc_back) \xE2\x88\xA7 KIn(thing0, loc_front)";

/// What to run and what to write.
struct TaskConfig {
  worldmodel::Scene scene;  ///< the true scene (possibly varied by the caller)
  std::string scene_path;   ///< for reports and the world outputs
  std::string goal_text = kSwapGoal;
  /// "box-first"/"as-written" or "soup-first"/"reversed". RunTask throws std::invalid_argument
  /// for anything else.
  std::string order = "box-first";
  std::uint64_t seed = 1;  ///< sensor noise, settle errors, the motion planner (first run only:
                           ///< OMPL takes one seed per process)
  int max_replans = 5;
  drivers::sim::SimulatedRobotParams sim;  ///< the simulated robot, its faults included
  /// Injected planner fault: the k-th pick or place motion sent (counting from 1; 0 never) has
  /// its free-space move routed through a fixed solid of the world model.
  int corrupt_motion = 0;
  bool safety_gate = true;  ///< the runner's gate (PrimitiveRunner::Execute)
  /// Outputs: none when `out` is empty; else report.json, and the others when asked for.
  std::filesystem::path out;
  bool write_world_outputs = true;  ///< before/ and after/ collision maps
  bool write_plan_tree = true;      ///< plan_tree.dot and .svg
  bool animation = true;            ///< execution.gif
  bool verbose = false;             ///< perceived objects and notes after every primitive
  /// Progress lines (HPN's events); none when empty.
  std::function<void(const std::string&)> say;
};

/// A goal fluent checked against the true scene.
struct TruthFluent {
  std::string fluent;
  std::string object;       ///< the planner's id
  std::string true_object;  ///< the scene's object it stands for
  std::string region;
  bool checked = false;
  bool holds = false;
  std::string note;
};

/// A contact of the true robot, classified.
struct ClassifiedCollision {
  int primitive = 0;  ///< 1-based index of the primitive it happened in
  drivers::RobotContact contact;
  bool allowed = false;
  bool with_fixed = false;  ///< with a non-movable solid (table, cabinet part, book)
  std::string why;
};

/// A fault that happened in the run and what came of it.
struct FaultEvent {
  std::string kind;     ///< "slip", "stereo_hole", "missing_sweep", "stop", "colliding_path"
  int count = 0;        ///< the k of its schedule
  int primitive = 0;    ///< 1-based primitive it happened in; 0 the first scan, -1 the final one
  std::string during;   ///< "Pick(thing1)", "start scan", "final scan"
  std::string detail;   ///< what it did
  std::string handled;  ///< how the runner and the planner dealt with it
};

/// A replan, as HPN recorded it.
struct ReplanInfo {
  int depth = 0;
  std::string goal;
  std::string reason;
};

/// What a task came to.
struct TaskOutcome {
  bool success = false;
  std::string reason;  ///< why not, when not
  std::string hpn_status;
  std::vector<std::string> placement_order;
  std::vector<PrimitiveRecord> records;
  std::vector<ReplanInfo> replans;
  std::vector<TruthFluent> truth;
  bool truth_holds = false;
  std::vector<ClassifiedCollision> collisions;
  int forbidden_collisions = 0;
  int collisions_with_fixed = 0;
  std::vector<FaultEvent> faults;
  double task_planning_s = 0, motion_planning_s = 0, perception_s = 0;
  double planning_cpu_s = 0;  ///< HPN's search CPU time
  /// All of planning's CPU time: HPN outside the execution of primitives (searches, refinements,
  /// the monitor's checks) plus every perception update.
  double planning_cpu_total_s = 0;
  double robot_s = 0;  ///< simulated robot time
  double wall_s = 0, cpu_s = 0;
  std::string report_json;  ///< report.json's text (also written when TaskConfig::out is set)
  bool svg_written = false;
};

/// Runs the task: the simulated PR2 in `config.scene`, HPN on the perceived world, every
/// primitive through the gate and the robot, success judged against the true scene (the goal
/// holds there, no forbidden collision). Throws std::invalid_argument for a bad goal or order,
/// std::runtime_error when an output cannot be written; the planner's failures are outcomes.
TaskOutcome RunTask(const TaskConfig& config);

}  // namespace pickplace::apps
