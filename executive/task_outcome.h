#pragma once

// What a task run came to, judged against the true simulated world: the outcome `pickplace run`
// reports and `pickplace trials` records per run.

#include <cstddef>
#include <string>
#include <vector>

#include "drivers/robot.h"
#include "executive/primitive_runner.h"

namespace pickplace::executive {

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

/// "PickPrimitive" -> "Pick".
std::string ShortName(const std::string& primitive);

/// "Pick(thing1)", "Place(thing1, loc_back)".
std::string Describe(const PrimitiveRecord& record);

/// `s` cut to `n` characters, "..." marking the cut.
std::string Clip(const std::string& s, std::size_t n = 150);

}  // namespace pickplace::executive
