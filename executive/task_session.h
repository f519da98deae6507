#pragma once

// One task on one robot: the goal, the pickplace domain, the HPN planner and the executor built
// together, so that `pickplace run`, `pickplace trials` and the live node plan in the same way.

#include <memory>
#include <string>
#include <vector>

#include "drivers/robot.h"
#include "executive/primitive_runner.h"
#include "executive/robot_executor.h"
#include "planning/hpn/goal.h"
#include "planning/hpn/hpn.h"
#include "planning/motion/pick_place.h"
#include "planning/pickplace/domain.h"
#include "planning/pickplace/goal_parser.h"
#include "worldmodel/region.h"

namespace pickplace::executive {

/// What a session is built from.
struct TaskSessionConfig {
  /// The goal: fluents joined by ∧ (planning/pickplace/goal_parser.h).
  std::string goal_text;
  /// Which of the goal's objects should reach its region first (DomainParams::placement_order).
  planning::pickplace::GoalOrder order = planning::pickplace::GoalOrder::kAsWritten;
  /// The named regions goals refer to, in base_link (worldmodel::RegionsInBase of a scene).
  std::vector<worldmodel::Region> regions_base;
  PrimitiveRunnerParams runner;
  /// The domain's parameters (its motions' too, DomainParams::motion); the session sets their
  /// placement order from `order`.
  planning::pickplace::DomainParams domain;
  planning::hpn::HpnParams hpn;
};

/// The goal, the domain, HPN and a RobotExecutor on `robot`. Non-copyable; keeps a reference to
/// the robot.
class TaskSession {
 public:
  /// Parses the goal. Throws std::invalid_argument for a goal that does not parse.
  TaskSession(drivers::Robot& robot, TaskSessionConfig config);
  TaskSession(const TaskSession&) = delete;
  TaskSession& operator=(const TaskSession&) = delete;

  /// Perceives the first world (RobotExecutor::Start) and checks the goal against it. Throws
  /// std::invalid_argument for a goal naming an object or region the world does not know.
  void Start();

  /// HPN's progress events (none by default).
  void SetProgressCallback(planning::hpn::ProgressCallback callback);

  /// Plans and executes the goal in the now through the session's executor, or through
  /// `executor` (one that wraps it, e.g. a preview that stops before the robot moves).
  planning::hpn::HpnResult Run();
  planning::hpn::HpnResult Run(planning::hpn::Executor& executor);

  RobotExecutor& executor() { return *executor_; }
  const RobotExecutor& executor() const { return *executor_; }
  const planning::hpn::Goal& goal() const { return goal_; }
  const std::vector<planning::hpn::Fluent>& fluents() const { return fluents_; }
  const planning::pickplace::DomainParams& domain_params() const { return config_.domain; }
  /// The domain's counters (motions planned, memo hits, parking CPU, the motion log).
  const planning::pickplace::DomainStats& domain_stats() const { return domain_stats_; }

 private:
  TaskSessionConfig config_;
  std::vector<planning::hpn::Fluent> fluents_;
  planning::hpn::Goal goal_;
  std::unique_ptr<RobotExecutor> executor_;
  planning::pickplace::DomainStats domain_stats_;
  planning::hpn::Domain domain_;
  std::unique_ptr<planning::hpn::Hpn> planner_;
};

}  // namespace pickplace::executive
