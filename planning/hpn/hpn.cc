#include "planning/hpn/hpn.h"

#include <chrono>
#include <ctime>
#include <optional>
#include <set>
#include <utility>

namespace pickplace::planning::hpn {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The fluents of `goal` that do not hold in `world`, as "A, B".
std::string Unsatisfied(const Goal& goal, const World& world) {
  std::string text;
  for (const Fluent& fluent : goal.fluents()) {
    if (fluent.Holds(world)) continue;
    if (!text.empty()) text += ", ";
    text += fluent.Name();
  }
  return text;
}

std::string Join(const std::vector<Fluent>& fluents) {
  std::string text;
  for (const Fluent& fluent : fluents) {
    if (!text.empty()) text += ", ";
    text += fluent.Name();
  }
  return text;
}

std::string StepText(const OperatorInstance& step) {
  return step.Label() + "@" + std::to_string(step.level);
}

}  // namespace

const char* HpnStatusName(HpnStatus status) {
  switch (status) {
    case HpnStatus::kSuccess:
      return "success";
    case HpnStatus::kNoPlan:
      return "no plan";
    case HpnStatus::kSearchLimit:
      return "search limit";
    case HpnStatus::kReplanLimit:
      return "replan limit";
    case HpnStatus::kDepthLimit:
      return "depth limit";
  }
  return "unknown";
}

const char* ProgressKindName(ProgressKind kind) {
  switch (kind) {
    case ProgressKind::kPlanning:
      return "planning";
    case ProgressKind::kPlanned:
      return "planned";
    case ProgressKind::kNoPlan:
      return "no plan";
    case ProgressKind::kRefining:
      return "refining";
    case ProgressKind::kExecuting:
      return "executing";
    case ProgressKind::kExecuted:
      return "executed";
    case ProgressKind::kSkipped:
      return "skipped";
    case ProgressKind::kReplanning:
      return "replanning";
    case ProgressKind::kAchieved:
      return "achieved";
  }
  return "unknown";
}

// kFailed: this goal could not be achieved, the caller may replan. kFatal: the run ends.
struct Hpn::Outcome {
  enum class Kind { kAchieved, kFailed, kFatal };
  Kind kind = Kind::kAchieved;
  HpnStatus status = HpnStatus::kSuccess;
  std::string reason;
};

Hpn::Hpn(const Domain& domain, HpnParams params) : domain_(domain), params_(std::move(params)) {}

Hpn::~Hpn() = default;

void Hpn::Emit(ProgressKind kind, int depth, const Abstraction& abstraction, const Goal& goal,
               std::string step, std::string detail, int tree_node) const {
  if (!callback_) return;
  ProgressEvent event;
  event.kind = kind;
  event.depth = depth;
  event.abstraction = abstraction.Describe();
  event.goal = goal.Name();
  event.step = std::move(step);
  event.detail = std::move(detail);
  event.tree_node = tree_node;
  callback_(event);
}

HpnResult Hpn::Run(const Goal& goal, Executor& executor) {
  const Clock::time_point start = Clock::now();
  const std::clock_t cpu_start = std::clock();
  execution_cpu_s_ = 0.0;
  HpnResult result;
  result.tree = PlanTree(goal.Name());
  executor_ = &executor;
  result_ = &result;
  cache_ = std::make_unique<PlanningCache>();
  failed_refinements_.clear();
  replan_episodes_ = 0;
  executed_at_last_replan_ = 0;
  const Outcome outcome = Achieve(goal, Abstraction(), 0, 0);
  result.success = outcome.kind == Outcome::Kind::kAchieved;
  result.status = result.success ? HpnStatus::kSuccess : outcome.status;
  result.reason = outcome.reason;
  result.stats.primitives = static_cast<int>(result.executed.size());
  result.stats.replans = static_cast<int>(result.replans.size());
  result.stats.replan_episodes = replan_episodes_;
  result.stats.total_time_s = SecondsSince(start);
  result.stats.planning_cpu_s =
      static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC - execution_cpu_s_;
  executor_ = nullptr;
  result_ = nullptr;
  cache_.reset();
  return result;
}

// One plan's execution at one level: its steps' plan-tree nodes, the last step attempted, and
// why and where the plan is replanned when its execution stops short of the goal.
struct Hpn::PlanRun {
  const Plan& plan;
  std::vector<int> ids;       // ids[k - 1]: step k's node
  std::size_t last_step = 0;  // the last step attempted, 0 for none
  int no_progress = 0;
  std::string replan_reason;
  int replan_node = -1;
};

Hpn::Outcome Hpn::Achieve(const Goal& goal, const Abstraction& abstraction, int depth,
                          int tree_parent) {
  HpnResult& run = *result_;
  if (depth > params_.max_depth) {
    return {Outcome::Kind::kFatal, HpnStatus::kDepthLimit,
            "refinement deeper than " + std::to_string(params_.max_depth) + " levels for " +
                goal.Name()};
  }
  std::set<std::string> excluded;
  for (int attempt = 0;; ++attempt) {
    Emit(ProgressKind::kPlanning, depth, abstraction, goal, {}, {}, tree_parent);
    std::set<std::string> avoid = excluded;
    avoid.insert(failed_refinements_.begin(), failed_refinements_.end());
    const SearchResult search = SearchPlan(domain_, executor_->CurrentWorld(), goal, abstraction,
                                           params_.search, cache_.get(), avoid);
    run.stats.search.Add(search.stats);
    if (static_cast<int>(run.stats.by_depth.size()) <= depth) run.stats.by_depth.resize(depth + 1);
    run.stats.by_depth[depth].Add(search.stats);
    if (search.status != SearchStatus::kSolved) {
      Emit(ProgressKind::kNoPlan, depth, abstraction, goal, {}, search.message, tree_parent);
      return {Outcome::Kind::kFailed,
              search.status == SearchStatus::kLimitReached ? HpnStatus::kSearchLimit
                                                           : HpnStatus::kNoPlan,
              search.message};
    }
    const Plan& plan = search.plan;
    std::vector<int> ids = AddToTree(plan, abstraction, attempt, tree_parent);
    PlanRun execution{plan, std::move(ids), 0, 0, {}, tree_parent};
    Emit(ProgressKind::kPlanned, depth, abstraction, goal, {}, plan.Describe(), tree_parent);
    if (std::optional<Outcome> done =
            ExecutePlan(execution, goal, abstraction, depth, tree_parent, excluded)) {
      return *done;
    }
    if (std::optional<Outcome> fatal = Replan(execution, goal, abstraction, depth)) return *fatal;
  }
}

std::vector<int> Hpn::AddToTree(const Plan& plan, const Abstraction& abstraction, int attempt,
                                int tree_parent) {
  PlanTree& tree = result_->tree;
  const std::size_t n = plan.steps.size();
  std::vector<int> ids(n);
  for (std::size_t k = 0; k < n; ++k) {
    const PlanStep& step = plan.steps[k];
    PlanTreeNode node;
    node.attempt = attempt;
    node.op = step.instance->Label();
    node.level = step.instance->level;
    node.max_level = step.instance->op->max_level;
    node.primitive = step.instance->IsPrimitive();
    node.goal = Join(step.achieves);
    node.pre_image = step.pre_image.Name();
    node.abstraction = abstraction.Describe();
    ids[k] = tree.AddStep(tree_parent, std::move(node));
    tree.Record(ids[k], PlanTreeEventKind::kPlanned);
  }
  return ids;
}

std::optional<Hpn::Outcome> Hpn::ExecutePlan(PlanRun& execution, const Goal& goal,
                                             const Abstraction& abstraction, int depth,
                                             int tree_parent, std::set<std::string>& excluded) {
  HpnResult& run = *result_;
  PlanTree& tree = run.tree;
  const Plan& plan = execution.plan;
  const std::size_t n = plan.steps.size();
  const std::vector<int>& ids = execution.ids;
  std::size_t& last_step = execution.last_step;
  int& no_progress = execution.no_progress;
  std::string& replan_reason = execution.replan_reason;
  int& replan_node = execution.replan_node;
  // Execution with monitoring. Steps are numbered 1..n; step k goes from g_{k-1} to g_k.
  while (true) {
    const World& world = executor_->CurrentWorld();
    long in = -1;  // the last pre-image the world is in
    for (long i = static_cast<long>(n); i >= 0; --i) {
      if (cache_->Holds(plan.PreImage(static_cast<std::size_t>(i)), world)) {
        in = i;
        break;
      }
    }
    const std::string after =
        last_step > 0 ? " after " + StepText(*plan.steps[last_step - 1].instance) : "";
    if (in < 0) {
      const Goal& expected = plan.PreImage(last_step);
      replan_reason = "the world is in no pre-image of the plan" + after +
                      " (unsatisfied: " + Unsatisfied(expected, world) + ")";
      replan_node = last_step > 0 ? ids[last_step - 1] : tree_parent;
      return std::nullopt;
    }
    if (last_step > 0 && static_cast<std::size_t>(in) < last_step) {
      if (++no_progress > params_.max_retries_without_progress) {
        replan_reason = StepText(*plan.steps[last_step - 1].instance) +
                        " did not achieve its result (unsatisfied: " +
                        Unsatisfied(plan.PreImage(last_step), world) + ")";
        replan_node = ids[last_step - 1];
        return std::nullopt;
      }
    } else {
      no_progress = 0;
    }
    // Steps between the last one attempted and where the world is now are not needed.
    for (std::size_t k = last_step + 1; k <= static_cast<std::size_t>(in); ++k) {
      const PlanTreeNode& node = tree.node(ids[k - 1]);
      if (node.executed || node.refined || node.skipped) continue;
      tree.Record(ids[k - 1], PlanTreeEventKind::kSkipped);
      ++run.stats.skipped;
      Emit(ProgressKind::kSkipped, depth, abstraction, goal, StepText(*plan.steps[k - 1].instance),
           "its result already holds", ids[k - 1]);
    }
    if (static_cast<std::size_t>(in) == n) {
      Emit(ProgressKind::kAchieved, depth, abstraction, goal, {}, {}, tree_parent);
      return Outcome{};
    }
    const std::size_t k = static_cast<std::size_t>(in) + 1;
    const PlanStep& step = plan.steps[k - 1];
    const OperatorInstance& instance = *step.instance;
    const int node = ids[k - 1];
    if (instance.IsExecutable()) {
      RunPrimitive(instance, node, goal, abstraction, depth);
    } else if (!instance.AtMaxLevel()) {
      const Outcome sub = Refine(step, node, goal, abstraction, depth, excluded);
      if (sub.kind == Outcome::Kind::kFatal) return sub;
      if (sub.kind == Outcome::Kind::kFailed) {
        replan_reason = "refining " + StepText(instance) + " failed: " + sub.reason;
        replan_node = node;
        last_step = k;
        return std::nullopt;
      }
    }
    // An abstract step at its deepest level has nothing to do: its result follows from its
    // preconditions, and the monitor sees whether it did.
    last_step = k;
  }
}

void Hpn::RunPrimitive(const OperatorInstance& instance, int node, const Goal& goal,
                       const Abstraction& abstraction, int depth) {
  HpnResult& run = *result_;
  PlanTree& tree = run.tree;
  const Primitive primitive = instance.MakePrimitive();
  Emit(ProgressKind::kExecuting, depth, abstraction, goal, StepText(instance), primitive.Describe(),
       node);
  const Clock::time_point start = Clock::now();
  const std::clock_t cpu_before = std::clock();
  ExecutionResult executed = executor_->Execute(primitive);
  run.stats.execution_time_s += SecondsSince(start);
  execution_cpu_s_ += static_cast<double>(std::clock() - cpu_before) / CLOCKS_PER_SEC;
  cache_->Clear();  // the world has changed
  failed_refinements_.clear();
  tree.Record(node, PlanTreeEventKind::kExecuted, primitive.Describe());
  if (!executed.success) tree.Record(node, PlanTreeEventKind::kFailed, executed.message);
  Emit(ProgressKind::kExecuted, depth, abstraction, goal, StepText(instance),
       (executed.success ? "ok" : "failed") +
           (executed.message.empty() ? std::string() : ": " + executed.message),
       node);
  run.executed.push_back(ExecutedPrimitive{primitive, std::move(executed), node, depth});
}

Hpn::Outcome Hpn::Refine(const PlanStep& step, int node, const Goal& goal,
                         const Abstraction& abstraction, int depth,
                         std::set<std::string>& excluded) {
  HpnResult& run = *result_;
  PlanTree& tree = run.tree;
  const OperatorInstance& instance = *step.instance;
  tree.Record(node, PlanTreeEventKind::kRefined);
  ++run.stats.refinements;
  Emit(ProgressKind::kRefining, depth, abstraction, goal, StepText(instance),
       "at level " + std::to_string(instance.level + 1), node);
  const std::size_t executed_before = run.executed.size();
  const Outcome sub =
      Achieve(step.post, abstraction.Next(instance.Name(), instance.level), depth + 1, node);
  if (sub.kind == Outcome::Kind::kFatal) return sub;
  if (sub.kind == Outcome::Kind::kFailed) {
    tree.Record(node, PlanTreeEventKind::kFailed, sub.reason);
    // Refining the step failed in the very world it was planned in: it cannot be done from
    // here (e.g. its suggestor's candidate fails deeper), so the replan must not use it
    // again. After the world has changed, the same step may well work.
    if (run.executed.size() == executed_before) excluded.insert(instance.Label());
    // Whatever ran on the way, the step cannot be refined in the world as it is now: no
    // level (this one's replan, or a caller's after this level gives up) plans it again
    // before the world changes. (The goals it would be refined for differ in detail from
    // level to level, a knowledge fluent more or less; what fails is the step itself.)
    failed_refinements_.insert(instance.Label());
  }
  return sub;
}

std::optional<Hpn::Outcome> Hpn::Replan(const PlanRun& execution, const Goal& goal,
                                        const Abstraction& abstraction, int depth) {
  HpnResult& run = *result_;
  PlanTree& tree = run.tree;
  const std::size_t n = execution.plan.steps.size();
  const std::vector<int>& ids = execution.ids;
  const std::size_t last_step = execution.last_step;
  const std::string& replan_reason = execution.replan_reason;
  const int replan_node = execution.replan_node;
  for (std::size_t k = last_step + 1; k <= n; ++k) {
    const PlanTreeNode& node = tree.node(ids[k - 1]);
    if (!node.executed && !node.refined && !node.skipped) tree.MarkAbandoned(ids[k - 1]);
  }
  const bool new_episode = run.replans.empty() || run.executed.size() != executed_at_last_replan_;
  const bool episodes_spent = new_episode && replan_episodes_ >= params_.max_replans;
  if (episodes_spent || static_cast<int>(run.replans.size()) >= params_.max_total_replans) {
    tree.Record(replan_node, PlanTreeEventKind::kFailed, "replan limit reached: " + replan_reason);
    const std::string limit =
        episodes_spent
            ? "replan limit (" + std::to_string(params_.max_replans) + ")"
            : "replan limit (" + std::to_string(params_.max_total_replans) + " replans in all)";
    return Outcome{Outcome::Kind::kFatal, HpnStatus::kReplanLimit,
                   limit + " reached at depth " + std::to_string(depth) + " for " + goal.Name() +
                       ": " + replan_reason};
  }
  if (new_episode) ++replan_episodes_;
  executed_at_last_replan_ = run.executed.size();
  tree.Record(replan_node, PlanTreeEventKind::kReplanned, replan_reason);
  run.replans.push_back(
      ReplanRecord{depth, goal.Name(), abstraction.Describe(), replan_reason, replan_node});
  Emit(ProgressKind::kReplanning, depth, abstraction, goal, {}, replan_reason, replan_node);
  return std::nullopt;
}

}  // namespace pickplace::planning::hpn
