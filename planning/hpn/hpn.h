#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "planning/hpn/abstraction.h"
#include "planning/hpn/executor.h"
#include "planning/hpn/goal.h"
#include "planning/hpn/operator.h"
#include "planning/hpn/plan_tree.h"
#include "planning/hpn/search.h"

namespace pickplace::planning::hpn {

/// Parameters of an HPN run.
struct HpnParams {
  SearchParams search;  ///< every regression search
  /// Replanning episodes allowed over the whole run; one more ends the run with kReplanLimit. A
  /// replan starts an episode unless it follows the previous replan with no primitive executed in
  /// between: a refinement failure climbing the levels (one replan per level, each backtracking
  /// to the step's next candidate) is one episode.
  int max_replans = 5;
  /// Replans of any kind allowed over the run (a bound on the climbs themselves).
  int max_total_replans = 40;
  /// Deepest refinement (0 = the top plan); deeper ends the run with kDepthLimit.
  int max_depth = 40;
  /// Steps in a row a plan may take without moving the world past the pre-image it was in
  /// before (a failed primitive, an object that slipped back) before it is replanned.
  int max_retries_without_progress = 1;
};

/// How a run ended.
enum class HpnStatus { kSuccess, kNoPlan, kSearchLimit, kReplanLimit, kDepthLimit };

/// "success", "no plan", "search limit", "replan limit", "depth limit".
const char* HpnStatusName(HpnStatus status);

/// What a progress callback is told.
enum class ProgressKind {
  kPlanning,    ///< a search starts (goal, abstraction)
  kPlanned,     ///< a plan was found (detail: the plan)
  kNoPlan,      ///< a search failed (detail: why)
  kRefining,    ///< a step is refined at the next level
  kExecuting,   ///< a primitive is about to run
  kExecuted,    ///< a primitive ran (detail: the executor's message)
  kSkipped,     ///< a step is skipped: the world is already past it
  kReplanning,  ///< the monitor replans (detail: why)
  kAchieved,    ///< a (sub)goal holds
};

/// "planning", "planned", "no plan", "refining", "executing", "executed", "skipped",
/// "replanning", "achieved".
const char* ProgressKindName(ProgressKind kind);

/// One progress report.
struct ProgressEvent {
  ProgressKind kind = ProgressKind::kPlanning;
  int depth = 0;            ///< refinement depth, 0 = the top plan
  std::string abstraction;  ///< the abstraction of the plan concerned
  std::string goal;         ///< the (sub)goal being planned or achieved
  std::string step;         ///< the step concerned, with its level, if any
  std::string detail;
  int tree_node = -1;  ///< the plan-tree node concerned, if any
};

/// Called with every progress event, in order.
using ProgressCallback = std::function<void(const ProgressEvent&)>;

/// One primitive the run executed.
struct ExecutedPrimitive {
  Primitive primitive;
  ExecutionResult result;
  int tree_node = -1;
  int depth = 0;
};

/// One replan and its reason.
struct ReplanRecord {
  int depth = 0;  ///< the depth of the plan that was replanned
  std::string goal;
  std::string abstraction;
  std::string reason;
  int tree_node = -1;  ///< the node the replan is marked on
};

/// Counters and times of a run.
struct HpnStatistics {
  SearchStats search;                 ///< every search of the run
  std::vector<SearchStats> by_depth;  ///< [d]: the searches at refinement depth d
  int refinements = 0;
  int primitives = 0;
  int skipped = 0;
  int replans = 0;
  int replan_episodes = 0;        ///< what HpnParams::max_replans bounds
  double execution_time_s = 0.0;  ///< wall-clock time inside Executor::Execute
  /// Process CPU time of the run outside Executor::Execute: every search, refinement and the
  /// monitor's fluent checks (which may plan motions and build collision checkers).
  double planning_cpu_s = 0.0;
  double total_time_s = 0.0;  ///< wall-clock time of the run
};

/// The outcome of a run.
struct HpnResult {
  HpnStatus status = HpnStatus::kNoPlan;
  bool success = false;
  std::string reason;  ///< why it failed; empty on success
  std::vector<ExecutedPrimitive> executed;
  std::vector<ReplanRecord> replans;
  PlanTree tree;
  HpnStatistics stats;
};

/// Hierarchical planning in the now (Kaelbling & Lozano-Pérez, ICRA 2011), with execution
/// monitoring. Plans for the goal at the most abstract level; refines each step that is not a
/// primitive at its deepest level by planning for its post-condition with that step one level
/// deeper; executes primitives as soon as they are reached. Before each step it finds the last
/// pre-image of the plan the world is in and continues from there (so steps whose results
/// already hold are skipped); when the world is in none, or a refinement finds no plan, it
/// replans at that level (a step whose refinement failed before anything was executed is
/// excluded from the replan, so the search backtracks to other candidates; and until the next
/// primitive runs, no level plans a step whose refinement failed again), up to
/// HpnParams::max_replans episodes over the run. Non-copyable; keeps a reference to `domain`.
class Hpn {
 public:
  explicit Hpn(const Domain& domain, HpnParams params = {});
  Hpn(const Hpn&) = delete;
  Hpn& operator=(const Hpn&) = delete;
  ~Hpn();

  /// Sets the progress callback (none by default).
  void SetProgressCallback(ProgressCallback callback) { callback_ = std::move(callback); }

  /// Achieves `goal` in the world behind `executor`. Expected failures (no plan, limits) come
  /// back in the result; exceptions from the domain's fluents, schemas, suggestors or the
  /// executor pass through.
  HpnResult Run(const Goal& goal, Executor& executor);

  /// The parameters the runs use.
  const HpnParams& params() const { return params_; }

 private:
  struct Outcome;
  struct PlanRun;
  /// Plans for `goal` at `abstraction` and executes the plan with monitoring, replanning at this
  /// level until the goal holds or the run must end.
  Outcome Achieve(const Goal& goal, const Abstraction& abstraction, int depth, int tree_parent);
  /// The plan's steps as children of `tree_parent` in the plan tree, each marked planned; their
  /// ids.
  std::vector<int> AddToTree(const Plan& plan, const Abstraction& abstraction, int attempt,
                             int tree_parent);
  /// Executes the plan from the last pre-image the world is in, step by step: the goal's outcome
  /// (achieved, or a fatal end from a refinement), or nullopt when the plan is to be replanned
  /// (why and where in `execution`).
  std::optional<Outcome> ExecutePlan(PlanRun& execution, const Goal& goal,
                                     const Abstraction& abstraction, int depth, int tree_parent,
                                     std::set<std::string>& excluded);
  /// Runs a primitive step through the executor; the world has changed after it.
  void RunPrimitive(const OperatorInstance& instance, int node, const Goal& goal,
                    const Abstraction& abstraction, int depth);
  /// Refines an abstract step one level deeper; when that fails, the step is excluded from the
  /// replans until the world changes.
  Outcome Refine(const PlanStep& step, int node, const Goal& goal, const Abstraction& abstraction,
                 int depth, std::set<std::string>& excluded);
  /// Marks the steps not reached abandoned and records the replan: a fatal outcome when the
  /// replan limits are reached, else nullopt.
  std::optional<Outcome> Replan(const PlanRun& execution, const Goal& goal,
                                const Abstraction& abstraction, int depth);
  void Emit(ProgressKind kind, int depth, const Abstraction& abstraction, const Goal& goal,
            std::string step, std::string detail, int tree_node) const;

  const Domain& domain_;
  HpnParams params_;
  ProgressCallback callback_;
  // Per run.
  Executor* executor_ = nullptr;
  HpnResult* result_ = nullptr;
  std::unique_ptr<PlanningCache> cache_;
  /// Labels of the steps whose refinement failed in the current world; emptied when a primitive
  /// runs.
  std::set<std::string> failed_refinements_;
  int replan_episodes_ = 0;
  double execution_cpu_s_ = 0.0;
  std::size_t executed_at_last_replan_ = 0;
};

}  // namespace pickplace::planning::hpn
