#include "planning/hpn/search.h"

#include <algorithm>
#include <ctime>
#include <functional>
#include <queue>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>
#include <utility>

namespace pickplace::planning::hpn {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The candidates one suggestor produced for one (operator, earlier bindings[, goal]) on one
// world, shared by every search node that reaches that instance. The query's references point
// at the copies kept here, so a stream may keep the query for as long as it lives.
struct MemoStream {
  Goal goal;
  std::shared_ptr<const Operator> op;
  Bindings earlier;
  std::unique_ptr<SuggestQuery> query;
  CandidateStream source;
  std::vector<Candidate> produced;
  bool exhausted = false;
};

}  // namespace

struct PlanningCache::Impl {
  const World* world = nullptr;
  std::unordered_map<Fluent, bool, FluentHash> holds;
  std::unordered_map<std::string, std::shared_ptr<MemoStream>> streams;

  void Clear() {
    world = nullptr;
    holds.clear();
    streams.clear();
  }
  void UseWorld(const World& used) {
    if (world == &used) return;
    Clear();
    world = &used;
  }
};

PlanningCache::PlanningCache() : impl_(std::make_unique<Impl>()) {}
PlanningCache::~PlanningCache() = default;
void PlanningCache::Clear() { impl_->Clear(); }

bool PlanningCache::Holds(const Fluent& fluent, const World& world) {
  impl_->UseWorld(world);
  const auto it = impl_->holds.find(fluent);
  if (it != impl_->holds.end()) return it->second;
  const bool holds = fluent.Holds(world);
  impl_->holds.emplace(fluent, holds);
  return holds;
}

bool PlanningCache::Holds(const Goal& goal, const World& world) {
  return std::all_of(goal.fluents().begin(), goal.fluents().end(),
                     [&](const Fluent& fluent) { return Holds(fluent, world); });
}

const char* SearchStatusName(SearchStatus status) {
  switch (status) {
    case SearchStatus::kSolved:
      return "solved";
    case SearchStatus::kNoPlan:
      return "no plan";
    case SearchStatus::kLimitReached:
      return "limit reached";
  }
  return "unknown";
}

void SearchStats::Add(const SearchStats& other) {
  searches += other.searches;
  expansions += other.expansions;
  generated += other.generated;
  pruned += other.pruned;
  suggestor_calls += other.suggestor_calls;
  suggestor_cache_hits += other.suggestor_cache_hits;
  candidates += other.candidates;
  holds_evaluations += other.holds_evaluations;
  holds_cache_hits += other.holds_cache_hits;
  time_s += other.time_s;
  cpu_time_s += other.cpu_time_s;
  suggestor_time_s += other.suggestor_time_s;
  holds_time_s += other.holds_time_s;
}

const Goal& Plan::PreImage(std::size_t i) const {
  if (i > steps.size()) throw std::out_of_range("hpn::Plan::PreImage: index past the plan");
  if (steps.empty()) return goal;
  return i == 0 ? steps.front().pre_image : steps[i - 1].post;
}

std::string Plan::Describe() const {
  if (steps.empty()) return "(empty)";
  std::string text;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    if (i > 0) text += " -> ";
    const OperatorInstance& step = *steps[i].instance;
    text += step.Label() + "@" + std::to_string(step.level);
  }
  return text;
}

namespace {

class Search {
 public:
  Search(const Domain& domain, const World& world, const Goal& goal, const Abstraction& abstraction,
         const SearchParams& params, PlanningCache::Impl& cache,
         const std::set<std::string>& excluded)
      : domain_(domain),
        world_(world),
        goal_(goal),
        abstraction_(abstraction),
        params_(params),
        cache_(cache),
        excluded_(excluded) {}

  SearchResult Run();

 private:
  struct Node {
    Goal goal;
    double g = 0.0;
    int parent = -1;
    std::shared_ptr<const OperatorInstance> step;  // the step whose pre-image `goal` is
    int unsatisfied = 0;
    int redundant = 0;  // steps on the way here that achieve only what holds already
  };

  // The lazily enumerated successors of one node through one operator: the product of its active
  // suggestors' candidate streams, depth first.
  struct Branch {
    int node = -1;
    std::shared_ptr<const Operator> op;
    int level = 0;
    std::vector<const Suggestor*> active;
    std::vector<std::shared_ptr<MemoStream>> streams;
    std::vector<std::size_t> index;
    std::vector<Candidate> chosen;
    std::vector<Fluent> remaining;  // goal fluents neither results nor side effects entail
    bool redundant = false;         // every goal fluent its results entail holds already
    bool started = false;
  };

  struct Entry {
    double f = 0.0;
    int redundant = 0;
    long order = 0;
    bool is_branch = false;
    int index = -1;
  };
  struct EntryAfter {
    bool operator()(const Entry& a, const Entry& b) const {
      if (a.f != b.f) return a.f > b.f;
      // Of equally good goals, prefer those reached by steps that achieve something not yet
      // true: re-achieving a fluent that holds is needed only after a later step clobbers it.
      if (a.redundant != b.redundant) return a.redundant > b.redundant;
      return a.order > b.order;
    }
  };

  bool Holds(const Fluent& fluent);
  int Unsatisfied(const Goal& goal);
  void Push(double f, int redundant, bool is_branch, int index) {
    open_.push(Entry{f, redundant, next_order_++, is_branch, index});
  }
  double Priority(double g, int unsatisfied) const {
    return g + params_.heuristic_weight * unsatisfied;
  }
  void Expand(int node_index);
  // Pulls the branch's next successor; false when the branch is exhausted.
  bool Advance(int branch_index);
  std::optional<Bindings> NextBindings(Branch& branch);
  std::shared_ptr<MemoStream> OpenStream(const Branch& branch, std::size_t k);
  static bool EntailedBy(const std::vector<Fluent>& fluents, const Fluent& fluent);
  bool Contradicts(const std::vector<Fluent>& remaining, const Fluent& fluent) const;
  SearchResult Finish(SearchStatus status, std::string message, int solution);

  const Domain& domain_;
  const World& world_;
  const Goal& goal_;
  const Abstraction& abstraction_;
  const SearchParams& params_;
  PlanningCache::Impl& cache_;
  const std::set<std::string>& excluded_;

  std::vector<Node> nodes_;
  std::vector<Branch> branches_;
  std::priority_queue<Entry, std::vector<Entry>, EntryAfter> open_;
  std::unordered_map<Goal, double, GoalHash> best_g_;
  long next_order_ = 0;
  SearchStats stats_;
  Clock::time_point start_;
  std::clock_t cpu_start_ = 0;
};

bool Search::Holds(const Fluent& fluent) {
  const auto it = cache_.holds.find(fluent);
  if (it != cache_.holds.end()) {
    ++stats_.holds_cache_hits;
    return it->second;
  }
  const Clock::time_point start = Clock::now();
  const bool holds = fluent.Holds(world_);
  stats_.holds_time_s += SecondsSince(start);
  ++stats_.holds_evaluations;
  cache_.holds.emplace(fluent, holds);
  return holds;
}

int Search::Unsatisfied(const Goal& goal) {
  int count = 0;
  for (const Fluent& fluent : goal.fluents()) count += Holds(fluent) ? 0 : 1;
  return count;
}

bool Search::EntailedBy(const std::vector<Fluent>& fluents, const Fluent& fluent) {
  return std::any_of(fluents.begin(), fluents.end(),
                     [&](const Fluent& f) { return f.Entails(fluent); });
}

bool Search::Contradicts(const std::vector<Fluent>& remaining, const Fluent& fluent) const {
  return std::any_of(remaining.begin(), remaining.end(),
                     [&](const Fluent& g) { return fluent.Contradicts(g); });
}

void Search::Expand(int node_index) {
  ++stats_.expansions;
  // Copy: nodes_ may grow below.
  const Goal goal = nodes_[node_index].goal;
  const double g = nodes_[node_index].g;
  const int unsatisfied = nodes_[node_index].unsatisfied;
  std::unordered_set<std::string> seen;
  for (const Fluent& fluent : goal.fluents()) {
    for (const OperatorSchema& schema : domain_.schemas) {
      if (!schema.achievers) continue;
      for (Operator& op : schema.achievers(fluent, goal, world_)) {
        const bool achieves = std::any_of(op.results.begin(), op.results.end(),
                                          [&](const Fluent& r) { return r.Entails(fluent); });
        if (!achieves) {
          throw std::logic_error("hpn::SearchPlan: schema " + schema.name + " offered " + op.Key() +
                                 " for " + fluent.Name() + " but none of its results entails it");
        }
        std::string key = op.Key();
        if (!seen.insert(key).second) continue;
        if (op.suggestors.empty() && excluded_.count(key) > 0) continue;

        Branch branch;
        branch.node = node_index;
        branch.level = std::min(abstraction_.LevelOf(key), op.max_level);
        branch.redundant = true;
        for (const Fluent& member : goal.fluents()) {
          const bool achieved = EntailedBy(op.results, member);
          if (achieved && !Holds(member)) branch.redundant = false;
          if (!achieved && !EntailedBy(op.side_effects, member)) {
            branch.remaining.push_back(member);
          }
        }
        // Pruning that does not depend on the candidates, before any suggestor is called.
        bool pruned = false;
        for (const Fluent& result : op.results)
          pruned = pruned || Contradicts(branch.remaining, result);
        for (const Fluent& effect : op.side_effects) {
          pruned = pruned || Contradicts(branch.remaining, effect);
        }
        if (!pruned && op.clobbers) {
          pruned = std::any_of(branch.remaining.begin(), branch.remaining.end(), op.clobbers);
        }
        if (pruned) {
          ++stats_.pruned;
          continue;
        }
        const double op_cost = op.cost;
        branch.op = std::make_shared<const Operator>(std::move(op));
        for (const Suggestor& suggestor : branch.op->suggestors) {
          if (suggestor.from_level <= branch.level) branch.active.push_back(&suggestor);
        }
        const int redundant = nodes_[node_index].redundant + (branch.redundant ? 1 : 0);
        branches_.push_back(std::move(branch));
        Push(Priority(g + op_cost, unsatisfied), redundant, true,
             static_cast<int>(branches_.size()) - 1);
      }
    }
  }
}

std::shared_ptr<MemoStream> Search::OpenStream(const Branch& branch, std::size_t k) {
  const Suggestor& suggestor = *branch.active[k];
  Bindings earlier;
  for (std::size_t i = 0; i < k; ++i) earlier.Add(branch.active[i]->name, branch.chosen[i]);
  std::string key = suggestor.name + "|" + branch.op->Key() + "|" + earlier.Describe();
  const Goal& goal = nodes_[branch.node].goal;
  if (suggestor.depends_on_goal) key += "|" + goal.Name();
  const auto it = cache_.streams.find(key);
  if (it != cache_.streams.end()) {
    ++stats_.suggestor_cache_hits;
    return it->second;
  }
  auto memo = std::make_shared<MemoStream>();
  memo->goal = goal;
  memo->op = branch.op;
  memo->earlier = std::move(earlier);
  memo->query =
      std::make_unique<SuggestQuery>(SuggestQuery{world_, memo->goal, *memo->op, memo->earlier});
  ++stats_.suggestor_calls;
  if (suggestor.suggest) {
    const Clock::time_point start = Clock::now();
    memo->source = suggestor.suggest(*memo->query);
    stats_.suggestor_time_s += SecondsSince(start);
  }
  if (!memo->source) memo->exhausted = true;
  cache_.streams.emplace(std::move(key), memo);
  return memo;
}

std::optional<Bindings> Search::NextBindings(Branch& branch) {
  const std::size_t n = branch.active.size();
  if (n == 0) {
    if (branch.started) return std::nullopt;
    branch.started = true;
    return Bindings();
  }
  long k = 0;
  if (!branch.started) {
    branch.started = true;
    branch.streams.assign(n, nullptr);
    branch.index.assign(n, 0);
    branch.chosen.assign(n, Candidate());
  } else {
    k = static_cast<long>(n) - 1;
    ++branch.index[k];
  }
  while (k >= 0 && k < static_cast<long>(n)) {
    if (branch.streams[k] == nullptr) {
      branch.streams[k] = OpenStream(branch, static_cast<std::size_t>(k));
      branch.index[k] = 0;
    }
    MemoStream& memo = *branch.streams[k];
    const std::size_t i = branch.index[k];
    while (memo.produced.size() <= i && !memo.exhausted) {
      const Clock::time_point start = Clock::now();
      std::optional<Candidate> next = memo.source();
      stats_.suggestor_time_s += SecondsSince(start);
      if (next) {
        ++stats_.candidates;
        memo.produced.push_back(std::move(*next));
      } else {
        memo.exhausted = true;
      }
    }
    if (i < memo.produced.size()) {
      branch.chosen[k] = memo.produced[i];
      ++k;
      if (k < static_cast<long>(n)) branch.streams[k] = nullptr;
    } else {
      branch.streams[k] = nullptr;
      --k;
      if (k >= 0) ++branch.index[k];
    }
  }
  if (k < 0) return std::nullopt;
  Bindings bindings;
  for (std::size_t i = 0; i < n; ++i) bindings.Add(branch.active[i]->name, branch.chosen[i]);
  return bindings;
}

bool Search::Advance(int branch_index) {
  while (true) {
    std::optional<Bindings> bindings = NextBindings(branches_[branch_index]);
    if (!bindings) return false;
    const Branch& branch = branches_[branch_index];
    const Operator& op = *branch.op;
    const Node& parent = nodes_[branch.node];
    auto instance = std::make_shared<OperatorInstance>();
    instance->op = branch.op;
    instance->level = branch.level;
    instance->bindings = std::move(*bindings);
    instance->cost = op.cost + instance->bindings.Cost();
    if (excluded_.count(instance->Label()) > 0) continue;
    const LevelQuery query{world_, parent.goal, branch.level, instance->bindings};
    if (op.preconditions) instance->preconditions = op.preconditions(query);
    instance->side_effects = op.side_effects;
    if (op.side_effects_fn) {
      for (Fluent& effect : op.side_effects_fn(query)) {
        instance->side_effects.push_back(std::move(effect));
      }
    }
    // Side effects computed from the candidates: they too satisfy and contradict.
    const std::vector<Fluent> computed(instance->side_effects.begin() + op.side_effects.size(),
                                       instance->side_effects.end());
    std::vector<Fluent> members;
    members.reserve(branch.remaining.size() + instance->preconditions.size());
    for (const Fluent& member : branch.remaining) {
      if (!EntailedBy(computed, member)) members.push_back(member);
    }
    bool pruned = false;
    for (const Fluent& effect : computed) pruned = pruned || Contradicts(members, effect);
    members.insert(members.end(), instance->preconditions.begin(), instance->preconditions.end());
    Goal regressed(std::move(members));
    pruned = pruned || !regressed.IsConsistent();
    if (pruned) {
      ++stats_.pruned;
      continue;
    }
    const double g = parent.g + instance->cost;
    const auto best = best_g_.find(regressed);
    if (best != best_g_.end() && best->second <= g) continue;
    best_g_[regressed] = g;
    Node child;
    child.redundant = parent.redundant + (branch.redundant ? 1 : 0);
    child.unsatisfied = Unsatisfied(regressed);
    child.goal = std::move(regressed);
    child.g = g;
    child.parent = branch.node;
    child.step = std::move(instance);
    const double f = Priority(g, child.unsatisfied);
    const int redundant = child.redundant;
    nodes_.push_back(std::move(child));
    ++stats_.generated;
    Push(f, redundant, false, static_cast<int>(nodes_.size()) - 1);
    // The branch's next candidate is looked at when the search gets as far as this one.
    Push(f, redundant, true, branch_index);
    return true;
  }
}

SearchResult Search::Finish(SearchStatus status, std::string message, int solution) {
  SearchResult result;
  result.status = status;
  result.message = std::move(message);
  result.plan.goal = goal_;
  result.plan.abstraction = abstraction_;
  if (solution >= 0) {
    result.plan.cost = nodes_[solution].g;
    for (int n = solution; nodes_[n].parent >= 0; n = nodes_[n].parent) {
      PlanStep step;
      step.instance = nodes_[n].step;
      step.pre_image = nodes_[n].goal;
      step.post = nodes_[nodes_[n].parent].goal;
      for (const Fluent& fluent : step.post.fluents()) {
        const auto& results = step.instance->op->results;
        if (std::any_of(results.begin(), results.end(),
                        [&](const Fluent& r) { return r.Entails(fluent); })) {
          step.achieves.push_back(fluent);
        }
      }
      result.plan.steps.push_back(std::move(step));
    }
  }
  stats_.searches = 1;
  stats_.time_s = SecondsSince(start_);
  stats_.cpu_time_s = static_cast<double>(std::clock() - cpu_start_) / CLOCKS_PER_SEC;
  result.stats = stats_;
  return result;
}

SearchResult Search::Run() {
  start_ = Clock::now();
  cpu_start_ = std::clock();
  cache_.UseWorld(world_);
  std::optional<Clock::time_point> deadline = params_.deadline;
  if (params_.time_limit_s > 0.0) {
    const Clock::time_point limit =
        start_ + std::chrono::duration_cast<Clock::duration>(
                     std::chrono::duration<double>(params_.time_limit_s));
    if (!deadline || limit < *deadline) deadline = limit;
  }
  if (const auto contradiction = goal_.FindContradiction()) {
    return Finish(SearchStatus::kNoPlan,
                  "goal " + goal_.Name() + " is contradictory: " + contradiction->first.Name() +
                      " contradicts " + contradiction->second.Name(),
                  -1);
  }
  Node root;
  root.goal = goal_;
  root.unsatisfied = Unsatisfied(goal_);
  nodes_.push_back(root);
  best_g_[goal_] = 0.0;
  Push(Priority(0.0, root.unsatisfied), 0, false, 0);
  while (!open_.empty()) {
    if (deadline && Clock::now() >= *deadline) {
      return Finish(SearchStatus::kLimitReached,
                    "deadline passed after " + std::to_string(stats_.expansions) + " expansions",
                    -1);
    }
    const Entry entry = open_.top();
    open_.pop();
    if (entry.is_branch) {
      Advance(entry.index);
      continue;
    }
    const Node& node = nodes_[entry.index];
    if (node.g > best_g_[node.goal]) continue;  // reached more cheaply since
    if (node.unsatisfied == 0) return Finish(SearchStatus::kSolved, "", entry.index);
    if (stats_.expansions >= params_.max_expansions) {
      return Finish(SearchStatus::kLimitReached,
                    "expansion limit " + std::to_string(params_.max_expansions) + " reached", -1);
    }
    if (static_cast<int>(nodes_.size()) >= params_.max_nodes) {
      return Finish(SearchStatus::kLimitReached,
                    "node limit " + std::to_string(params_.max_nodes) + " reached", -1);
    }
    Expand(entry.index);
  }
  return Finish(SearchStatus::kNoPlan,
                "no plan for " + goal_.Name() + " at " + abstraction_.Describe() + " (" +
                    std::to_string(stats_.expansions) + " goals expanded)",
                -1);
}

}  // namespace

SearchResult SearchPlan(const Domain& domain, const World& world, const Goal& goal,
                        const Abstraction& abstraction, const SearchParams& params,
                        PlanningCache* cache, const std::set<std::string>& excluded) {
  PlanningCache local;
  PlanningCache& used = cache != nullptr ? *cache : local;
  Search search(domain, world, goal, abstraction, params, *used.impl_, excluded);
  return search.Run();
}

}  // namespace pickplace::planning::hpn
