#include "planning/hpn/search.h"

#include <chrono>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/planning/hpn/toy_domain.h"

namespace pickplace::planning::hpn {
namespace {

using toy::At;
using toy::Holding;
using toy::kNothing;
using toy::MakeToyDomain;
using toy::ToyCounters;
using toy::ToyExecutor;
using toy::ToyOptions;
using toy::ToyWorld;

ToyOptions Flat() {
  ToyOptions options;
  options.hierarchical = false;
  return options;
}

std::vector<std::string> Labels(const Plan& plan) {
  std::vector<std::string> labels;
  for (const PlanStep& step : plan.steps) labels.push_back(step.instance->Label());
  return labels;
}

// Executes the plan's primitives on a simulator, checking before every step that the world is
// in the step's pre-image, as the plan claims; returns the simulator's log.
std::vector<std::string> ExecuteChecked(const Plan& plan, const ToyWorld& start,
                                        ToyWorld* end = nullptr) {
  ToyExecutor executor(start);
  for (const PlanStep& step : plan.steps) {
    EXPECT_TRUE(step.pre_image.Holds(executor.CurrentWorld()))
        << step.instance->Label() << " pre-image " << step.pre_image << " in "
        << executor.world().Describe();
    if (step.instance->IsPrimitive()) {
      EXPECT_TRUE(executor.Execute(step.instance->MakePrimitive()).success);
    }
    EXPECT_TRUE(step.post.Holds(executor.CurrentWorld())) << step.instance->Label();
  }
  EXPECT_TRUE(plan.goal.Holds(executor.CurrentWorld()));
  if (end != nullptr) *end = executor.world();
  return executor.log();
}

ToyWorld OneObject() {
  ToyWorld w;
  w.robot = 0;
  w.position = {{"a", 1}};
  return w;
}

TEST(SearchTest, PlainPlanAtOneLevel) {
  const Domain domain = MakeToyDomain(Flat());
  const ToyWorld w = OneObject();
  const Goal goal{At("a", 3)};
  const SearchResult result = SearchPlan(domain, w, goal, Abstraction(), SearchParams());
  ASSERT_EQ(result.status, SearchStatus::kSolved) << result.message;
  EXPECT_EQ(Labels(result.plan),
            (std::vector<std::string>{"Move(1)", "Pick(a)", "Move(3)", "Place(a, 3)"}));
  EXPECT_DOUBLE_EQ(result.plan.cost, 4.0);
  EXPECT_EQ(result.plan.PreImage(4), goal);
  EXPECT_EQ(result.plan.steps.back().achieves, std::vector<Fluent>{At("a", 3)});
  // Independent: forward breadth-first search finds no shorter plan.
  EXPECT_EQ(toy::ShortestPrimitivePlan(w, goal, 6), 4);
  ToyWorld end;
  EXPECT_EQ(ExecuteChecked(result.plan, w, &end),
            (std::vector<std::string>{"Move(1)", "Pick(a)", "Move(3)", "Place(a,3)"}));
  EXPECT_EQ(end.position.at("a"), 3);
  EXPECT_GT(result.stats.expansions, 0);
  EXPECT_EQ(result.stats.searches, 1);
}

TEST(SearchTest, GoalThatHoldsGivesEmptyPlan) {
  const Domain domain = MakeToyDomain(Flat());
  const SearchResult result =
      SearchPlan(domain, OneObject(), Goal{At("a", 1)}, Abstraction(), SearchParams());
  ASSERT_EQ(result.status, SearchStatus::kSolved);
  EXPECT_TRUE(result.plan.steps.empty());
  EXPECT_EQ(result.plan.Describe(), "(empty)");
  EXPECT_EQ(result.plan.PreImage(0), (Goal{At("a", 1)}));
  EXPECT_THROW(result.plan.PreImage(1), std::out_of_range);
}

// Place's side effect Holding(nothing) contradicts Holding(b): Place(a, 3) cannot come after
// Pick(b), so the plan puts a down first.
TEST(SearchTest, SideEffectsPruneSteps) {
  const Domain domain = MakeToyDomain(Flat());
  ToyWorld w = OneObject();
  w.position["b"] = 5;
  const Goal goal{At("a", 3), Holding("b")};
  const SearchResult result = SearchPlan(domain, w, goal, Abstraction(), SearchParams());
  ASSERT_EQ(result.status, SearchStatus::kSolved) << result.message;
  EXPECT_EQ(Labels(result.plan), (std::vector<std::string>{"Move(1)", "Pick(a)", "Move(3)",
                                                           "Place(a, 3)", "Move(5)", "Pick(b)"}));
  EXPECT_GT(result.stats.pruned, 0);
  EXPECT_EQ(toy::ShortestPrimitivePlan(w, goal, 7), 6);
  ExecuteChecked(result.plan, w);
}

// A domain of bare flags, to see pruning in isolation.
struct FlagWorld : World {
  std::set<std::string> flags;
};

class FlagFluent : public FluentBase {
 public:
  explicit FlagFluent(std::string name) : name_(std::move(name)) {}
  std::string Name() const override { return name_; }
  bool Holds(const World& world) const override {
    return WorldAs<FlagWorld>(world).flags.count(name_) > 0;
  }

 private:
  std::string name_;
};

Fluent Flag(const std::string& name) { return Fluent::Make<FlagFluent>(name); }

// Operator `name` achieving `result`, with side effects and preconditions at level 0.
OperatorSchema FlagOperator(const std::string& name, const std::string& result,
                            std::vector<Fluent> side_effects, std::vector<Fluent> pre) {
  return {name, [=](const Fluent& fluent, const Goal&, const World&) {
            std::vector<Operator> ops;
            if (fluent != Flag(result)) return ops;
            Operator op;
            op.name = name;
            op.results = {Flag(result)};
            op.side_effects = side_effects;
            op.preconditions = [pre](const LevelQuery&) { return pre; };
            op.primitive = name;
            ops.push_back(op);
            return ops;
          }};
}

TEST(SearchTest, MutuallyClobberingOperatorsHaveNoPlan) {
  Domain domain;
  domain.schemas.push_back(FlagOperator("A", "P", {Not(Flag("Q"))}, {}));
  domain.schemas.push_back(FlagOperator("B", "Q", {Not(Flag("P"))}, {}));
  const FlagWorld w;
  const SearchResult result =
      SearchPlan(domain, w, Goal{Flag("P"), Flag("Q")}, Abstraction(), SearchParams());
  EXPECT_EQ(result.status, SearchStatus::kNoPlan);
  EXPECT_NE(result.message.find("no plan"), std::string::npos);
  EXPECT_GE(result.stats.pruned, 2);

  // With a third way to Q that needs P and clobbers nothing: A, then C.
  domain.schemas.push_back(FlagOperator("C", "Q", {}, {Flag("P")}));
  const SearchResult with_c =
      SearchPlan(domain, w, Goal{Flag("P"), Flag("Q")}, Abstraction(), SearchParams());
  ASSERT_EQ(with_c.status, SearchStatus::kSolved);
  EXPECT_EQ(Labels(with_c.plan), (std::vector<std::string>{"A()", "C()"}));
  EXPECT_EQ(with_c.plan.steps[1].pre_image, (Goal{Flag("P")}));
}

TEST(SearchTest, ClobbersPrunes) {
  Domain domain;
  OperatorSchema a = FlagOperator("A", "P", {}, {});
  auto achievers = a.achievers;
  a.achievers = [achievers](const Fluent& f, const Goal& g, const World& w) {
    std::vector<Operator> ops = achievers(f, g, w);
    for (Operator& op : ops) {
      op.clobbers = [](const Fluent& x) { return x.Name().rfind("Look", 0) == 0; };
    }
    return ops;
  };
  domain.schemas.push_back(a);
  domain.schemas.push_back(FlagOperator("L", "LookQ", {}, {}));
  const FlagWorld w;
  // A must come before L: after A, no "Look..." fluent survives.
  const SearchResult result =
      SearchPlan(domain, w, Goal{Flag("P"), Flag("LookQ")}, Abstraction(), SearchParams());
  ASSERT_EQ(result.status, SearchStatus::kSolved);
  EXPECT_EQ(Labels(result.plan), (std::vector<std::string>{"A()", "L()"}));
}

TEST(SearchTest, ContradictoryGoalHasNoPlan) {
  const Domain domain = MakeToyDomain(Flat());
  const SearchResult result = SearchPlan(domain, OneObject(), Goal{Holding("a"), At("a", 1)},
                                         Abstraction(), SearchParams());
  EXPECT_EQ(result.status, SearchStatus::kNoPlan);
  EXPECT_NE(result.message.find("contradictory"), std::string::npos);
}

TEST(SearchTest, UnreachableGoalHasNoPlan) {
  const Domain domain = MakeToyDomain(Flat());
  ToyWorld w = OneObject();
  w.walls = {2};
  const SearchResult result =
      SearchPlan(domain, w, Goal{At("a", 2)}, Abstraction(), SearchParams());
  EXPECT_EQ(result.status, SearchStatus::kNoPlan);
}

ToyWorld Blocked() {
  ToyWorld w;
  w.robot = 0;
  w.position = {{"a", 1}, {"b", 3}};
  return w;
}

// The first parking candidate (cell 2, cheaper) is a wall: Place(b, 2) needs CellOpen(2), which
// nothing achieves, two regressions below the choice. The search backtracks to cell 6.
TEST(SearchTest, BacktracksOverSuggestorCandidates) {
  ToyOptions options = Flat();
  options.parking = {2, 6};
  options.parking_cost = {0.0, 5.0};
  ToyCounters counters;
  const Domain domain = MakeToyDomain(options, &counters);
  ToyWorld w = Blocked();
  w.walls = {2};
  const SearchResult result =
      SearchPlan(domain, w, Goal{At("a", 3)}, Abstraction(), SearchParams());
  ASSERT_EQ(result.status, SearchStatus::kSolved) << result.message;
  EXPECT_EQ(Labels(result.plan),
            (std::vector<std::string>{"Move(3)", "Pick(b)", "Move(6)", "Place(b, 6)",
                                      "Remove(b, 3..3) [park 6]", "Clear(3..3, {a})", "Move(1)",
                                      "Pick(a)", "Move(3)", "Place(a, 3)"}));
  EXPECT_DOUBLE_EQ(result.plan.cost, 8 + 2 + 5.0);
  EXPECT_EQ(counters.candidates_yielded, 2);
  ToyWorld end;
  ExecuteChecked(result.plan, w, &end);
  EXPECT_EQ(end.position.at("b"), 6);
  EXPECT_EQ(end.position.at("a"), 3);
}

// Costs on: of two good parking cells the search takes the cheaper one, though it comes second,
// and never asks for the expensive tail of the list.
TEST(SearchTest, PrefersCheaperCandidatesAndPullsLazily) {
  ToyOptions options = Flat();
  options.parking = {7, 6, 5, 4};
  options.parking_cost = {3.0, 0.0, 10.0, 10.0};
  ToyCounters counters;
  const Domain domain = MakeToyDomain(options, &counters);
  const SearchResult result =
      SearchPlan(domain, Blocked(), Goal{At("a", 3)}, Abstraction(), SearchParams());
  ASSERT_EQ(result.status, SearchStatus::kSolved) << result.message;
  EXPECT_EQ(result.plan.steps[4].instance->Label(), "Remove(b, 3..3) [park 6]");
  EXPECT_DOUBLE_EQ(result.plan.cost, 10.0);
  EXPECT_LE(counters.candidates_yielded, 3);  // cell 4 is never pulled
  EXPECT_EQ(counters.suggest_calls, result.stats.suggestor_calls);
  EXPECT_EQ(counters.candidates_yielded, result.stats.candidates);
}

// Suggestors are called once per (operator, world), however many goals reach the operator, and
// a cache shared by two searches on the same world calls them no more.
TEST(SearchTest, SuggestorResultsAreCachedPerWorld) {
  ToyCounters counters;
  const Domain domain = MakeToyDomain(Flat(), &counters);
  const ToyWorld w = Blocked();
  PlanningCache cache;
  const SearchResult first =
      SearchPlan(domain, w, Goal{At("a", 3)}, Abstraction(), SearchParams(), &cache);
  ASSERT_EQ(first.status, SearchStatus::kSolved);
  EXPECT_EQ(counters.suggest_calls, first.stats.suggestor_calls);
  EXPECT_LE(counters.suggest_calls, static_cast<int>(counters.remove_instances.size()));
  EXPECT_GT(first.stats.holds_cache_hits, 0);
  const int calls = counters.suggest_calls;
  const SearchResult second =
      SearchPlan(domain, w, Goal{At("a", 3)}, Abstraction(), SearchParams(), &cache);
  ASSERT_EQ(second.status, SearchStatus::kSolved);
  EXPECT_EQ(counters.suggest_calls, calls);
  EXPECT_EQ(second.stats.suggestor_calls, 0);
  EXPECT_EQ(second.stats.holds_evaluations, 0);
  EXPECT_EQ(Labels(first.plan), Labels(second.plan));
  cache.Clear();
  const SearchResult third =
      SearchPlan(domain, w, Goal{At("a", 3)}, Abstraction(), SearchParams(), &cache);
  EXPECT_GT(third.stats.suggestor_calls, 0);
}

TEST(SearchTest, LimitsAreReportedNotThrown) {
  const Domain domain = MakeToyDomain(Flat());
  SearchParams params;
  params.max_expansions = 2;
  const SearchResult expansions =
      SearchPlan(domain, Blocked(), Goal{At("a", 3)}, Abstraction(), params);
  EXPECT_EQ(expansions.status, SearchStatus::kLimitReached);
  EXPECT_NE(expansions.message.find("expansion limit"), std::string::npos);
  EXPECT_EQ(expansions.stats.expansions, 2);

  params = SearchParams();
  params.max_nodes = 5;
  const SearchResult nodes = SearchPlan(domain, Blocked(), Goal{At("a", 3)}, Abstraction(), params);
  EXPECT_EQ(nodes.status, SearchStatus::kLimitReached);
  EXPECT_NE(nodes.message.find("node limit"), std::string::npos);

  params = SearchParams();
  params.deadline = std::chrono::steady_clock::now() - std::chrono::seconds(1);
  const SearchResult late = SearchPlan(domain, Blocked(), Goal{At("a", 3)}, Abstraction(), params);
  EXPECT_EQ(late.status, SearchStatus::kLimitReached);
  EXPECT_NE(late.message.find("deadline"), std::string::npos);

  params = SearchParams();
  params.time_limit_s = 1e-12;  // over before the first expansion
  const SearchResult brief = SearchPlan(domain, Blocked(), Goal{At("a", 3)}, Abstraction(), params);
  EXPECT_EQ(brief.status, SearchStatus::kLimitReached);
  EXPECT_EQ(brief.stats.expansions, 0);
}

TEST(SearchTest, ExcludedInstancesAreNotUsed) {
  ToyOptions options = Flat();
  options.parking = {6, 7};
  const Domain domain = MakeToyDomain(options);
  const SearchResult result = SearchPlan(domain, Blocked(), Goal{At("a", 3)}, Abstraction(),
                                         SearchParams(), nullptr, {"Remove(b, 3..3) [park 6]"});
  ASSERT_EQ(result.status, SearchStatus::kSolved);
  EXPECT_EQ(result.plan.steps[4].instance->Label(), "Remove(b, 3..3) [park 7]");
}

TEST(SearchTest, SchemaOfferingAWrongAchieverThrows) {
  Domain domain;
  domain.schemas.push_back({"Wrong", [](const Fluent&, const Goal&, const World&) {
                              Operator op;
                              op.name = "Wrong";
                              op.results = {Flag("other")};
                              return std::vector<Operator>{op};
                            }});
  const FlagWorld w;
  EXPECT_THROW(SearchPlan(domain, w, Goal{Flag("P")}, Abstraction(), SearchParams()),
               std::logic_error);
}

// Independent check of costs and completeness: with the heuristic off (uniform-cost search) and
// zero-cost abstract steps, the number of primitives in the plan equals the length of the
// shortest plan forward breadth-first search finds, on random one-object-move problems.
TEST(SearchTest, UniformCostPlansAreAsShortAsForwardSearch) {
  std::mt19937 rng(7);
  ToyOptions options = Flat();
  options.parking = {0, 1, 2, 3, 4, 5, 6, 7};
  options.abstract_cost = 0.0;
  const Domain domain = MakeToyDomain(options);
  SearchParams params;
  params.heuristic_weight = 0.0;
  const std::vector<std::string> names = {"a", "b", "c"};
  for (int trial = 0; trial < 12; ++trial) {
    std::vector<int> cells = {0, 1, 2, 3, 4, 5, 6, 7};
    std::shuffle(cells.begin(), cells.end(), rng);
    ToyWorld w;
    for (std::size_t i = 0; i < names.size(); ++i) w.position[names[i]] = cells[i];
    w.robot = std::uniform_int_distribution<int>(0, 7)(rng);
    const std::string& x = names[trial % names.size()];
    int target = w.position[x];
    while (target == w.position[x]) target = std::uniform_int_distribution<int>(0, 7)(rng);
    const Goal goal{At(x, target)};
    const SearchResult result = SearchPlan(domain, w, goal, Abstraction(), params);
    ASSERT_EQ(result.status, SearchStatus::kSolved) << w.Describe() << " -> " << goal;
    int primitives = 0;
    for (const PlanStep& step : result.plan.steps) primitives += step.instance->IsPrimitive();
    EXPECT_EQ(primitives, toy::ShortestPrimitivePlan(w, goal, 9)) << w.Describe() << " -> " << goal;
    EXPECT_DOUBLE_EQ(result.plan.cost, primitives);
    ExecuteChecked(result.plan, w);
  }
}

}  // namespace
}  // namespace pickplace::planning::hpn
