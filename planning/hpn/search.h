#pragma once

#include <chrono>
#include <cstddef>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "planning/hpn/abstraction.h"
#include "planning/hpn/fluent.h"
#include "planning/hpn/goal.h"
#include "planning/hpn/operator.h"
#include "planning/hpn/world.h"

namespace pickplace::planning::hpn {

/// Limits and weights of one regression search.
struct SearchParams {
  int max_expansions = 20000;  ///< goals expanded
  int max_nodes = 200000;      ///< goals generated
  /// Stop when this time passes (steady clock); none by default.
  std::optional<std::chrono::steady_clock::time_point> deadline;
  /// Stop after this many seconds of one search; 0 for no limit.
  double time_limit_s = 0.0;
  /// f = g + heuristic_weight * (number of unsatisfied fluents); 0 gives uniform-cost search
  /// (cheapest plan), 1 the usual best-first A*, larger is greedier.
  double heuristic_weight = 1.0;
};

/// How a search ended. Expected outcomes, never exceptions.
enum class SearchStatus { kSolved, kNoPlan, kLimitReached };

/// "solved", "no plan", "limit reached".
const char* SearchStatusName(SearchStatus status);

/// Counters and times of searches (summed with Add).
struct SearchStats {
  int searches = 0;
  int expansions = 0;             ///< goals expanded
  int generated = 0;              ///< goals generated (after pruning and duplicate detection)
  int pruned = 0;                 ///< successors pruned (side effects, results, contradictions)
  int suggestor_calls = 0;        ///< suggestors invoked (a fresh candidate stream opened)
  int suggestor_cache_hits = 0;   ///< candidate streams reused from the cache
  int candidates = 0;             ///< candidates pulled from suggestors
  int holds_evaluations = 0;      ///< Fluent::Holds calls
  int holds_cache_hits = 0;       ///< holds answered from the cache
  double time_s = 0.0;            ///< wall-clock time in the search, suggestors included
  double cpu_time_s = 0.0;        ///< process CPU time in the search, suggestors included
  double suggestor_time_s = 0.0;  ///< wall-clock time inside suggestors
  double holds_time_s = 0.0;      ///< wall-clock time inside Fluent::Holds

  /// Adds `other`'s counters and times to this.
  void Add(const SearchStats& other);
};

/// One step of a plan with its pre-image: HPN's (ω_i, g_i) pair, plus g_{i-1}.
struct PlanStep {
  std::shared_ptr<const OperatorInstance> instance;
  Goal pre_image;  ///< g_{i-1}: must hold before the step for the rest of the plan to work
  Goal post;       ///< g_i: holds after the step; the pre-image of the rest of the plan
  std::vector<Fluent> achieves;  ///< the fluents of `post` the step's results entail
};

/// A plan at one abstraction level, in execution order.
struct Plan {
  Goal goal;
  Abstraction abstraction;
  std::vector<PlanStep> steps;
  double cost = 0.0;

  /// g_i for i in [0, steps.size()]: g_0 is the first step's pre-image (the goal itself for an
  /// empty plan), g_i the i-th step's post; g_n is the goal. Throws std::out_of_range past n.
  const Goal& PreImage(std::size_t i) const;
  /// "Move(1) -> Pick(a) -> ..." with levels; "(empty)" when the goal holds.
  std::string Describe() const;
};

/// The outcome of a search.
struct SearchResult {
  SearchStatus status = SearchStatus::kNoPlan;
  std::string message;  ///< why there is no plan, which limit was reached
  Plan plan;            ///< when solved
  SearchStats stats;
};

/// Holds answers and suggestor candidates for one world, shared by the searches on that world.
/// Clear it whenever the world changes (Hpn does after every primitive); a search on a world at
/// another address clears it by itself. Non-copyable.
class PlanningCache {
 public:
  PlanningCache();
  ~PlanningCache();
  PlanningCache(const PlanningCache&) = delete;
  PlanningCache& operator=(const PlanningCache&) = delete;

  /// Forgets everything.
  void Clear();

  /// fluent.Holds(world), answered from the cache when it was asked on this world before (the
  /// execution monitor's pre-image checks share the searches' answers).
  bool Holds(const Fluent& fluent, const World& world);
  /// True when every fluent of `goal` holds in `world`, through the cache.
  bool Holds(const Goal& goal, const World& world);

  struct Impl;

 private:
  friend SearchResult SearchPlan(const Domain&, const World&, const Goal&, const Abstraction&,
                                 const SearchParams&, PlanningCache*, const std::set<std::string>&);
  std::unique_ptr<Impl> impl_;
};

/// Regression search for `goal` from `world` at abstraction `abstraction` (HPN's PLAN): best-first
/// (A*) over goals. Expanding a goal, every operator instance whose result entails one of its
/// fluents replaces the fluents its results and side effects entail by its preconditions at its
/// level; a step is pruned when a result, side effect or clobber contradicts a goal fluent it
/// leaves standing, or when the regressed goal contradicts itself. A goal is reached when all its
/// fluents hold in `world`. Suggestors are called lazily and backtracked over. Instances whose
/// Label() is in `excluded` are not used. `cache` may be null (a fresh one is used). Never throws
/// for "no plan" or limits; throws std::logic_error when a schema returns an operator whose results
/// do not entail the fluent it was asked for (a domain bug).
SearchResult SearchPlan(const Domain& domain, const World& world, const Goal& goal,
                        const Abstraction& abstraction, const SearchParams& params,
                        PlanningCache* cache = nullptr, const std::set<std::string>& excluded = {});

}  // namespace pickplace::planning::hpn
