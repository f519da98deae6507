#pragma once

// The JSON reports of task runs, one writer per record type, shared by `pickplace run`
// (report.json) and `pickplace trials` (trials.json and its per-run records).

#include <string>
#include <vector>

#include "executive/json_writer.h"
#include "executive/profile.h"
#include "executive/task_outcome.h"
#include "executive/trials.h"
#include "planning/hpn/hpn.h"
#include "planning/pickplace/domain.h"

namespace pickplace::executive {

class RobotExecutor;

/// What report.json says beyond the outcome: the planner's result and counters, and what was
/// written beside it.
struct TaskReportContext {
  std::string command = "run";
  std::string goal_text;
  std::string order;
  std::string scene_name;
  std::string scene_file;
  unsigned long long seed = 0;
  const planning::hpn::HpnResult* result = nullptr;
  const Profile* profile = nullptr;  ///< the parameters it ran with
  const planning::pickplace::DomainStats* domain_stats = nullptr;
  const RobotExecutor* executor = nullptr;
  /// handled_true[i]: the true object primitive i handled ("" when none).
  std::vector<std::string> handled_true;
  bool final_goal_holds = false;  ///< the goal in the final perceived world
  // Outputs written beside the report.
  bool plan_tree = false;
  bool svg_ok = false;
  std::string svg_error;
  bool world_outputs = false;
  bool animation = false;
  int animation_frames = 0;
};

/// report.json of one task run.
std::string TaskReportJson(const TaskOutcome& outcome, const TaskReportContext& context);

/// One primitive of a report's "primitives" array.
void WritePrimitiveRecord(JsonWriter& j, const PrimitiveRecord& record,
                          const planning::hpn::ExecutedPrimitive* executed,
                          const std::string& true_object);

/// One fault of a report's "faults" array.
void WriteFaultEvent(JsonWriter& j, const FaultEvent& fault);

/// One contact of a report's "collisions" array.
void WriteCollision(JsonWriter& j, const ClassifiedCollision& collision);

/// One run's record of trials.json's "records" array (`keep_runs`: it names the run's report).
void WriteTrialRecord(JsonWriter& j, const TrialResult& result, const TrialsConfig& config);

/// trials.json: the series' settings and summary, and one record per run.
std::string TrialsJson(const TrialsConfig& config, const TrialsSummary& summary,
                       const std::vector<TrialResult>& results);

}  // namespace pickplace::executive
