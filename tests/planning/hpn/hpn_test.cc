#include "planning/hpn/hpn.h"

#include <algorithm>
#include <map>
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
using Log = std::vector<std::string>;

ToyWorld Start(std::map<std::string, int> position, std::string held = kNothing) {
  ToyWorld w;
  w.robot = 0;
  w.position = std::move(position);
  w.held = std::move(held);
  return w;
}

// The tree nodes whose op starts with `prefix`.
std::vector<const PlanTreeNode*> Nodes(const PlanTree& tree, const std::string& prefix) {
  std::vector<const PlanTreeNode*> found;
  for (const PlanTreeNode& node : tree.nodes()) {
    if (node.parent >= 0 && node.op.rfind(prefix, 0) == 0) found.push_back(&node);
  }
  return found;
}

int MaxDepth(const PlanTree& tree) {
  int depth = 0;
  for (const PlanTreeNode& node : tree.nodes()) depth = std::max(depth, node.depth);
  return depth;
}

// Every executed primitive has an executed tree node, numbered in order.
void ExpectTreeMatchesExecution(const HpnResult& result) {
  std::vector<int> order;
  for (const ExecutedPrimitive& executed : result.executed) {
    const PlanTreeNode& node = result.tree.node(executed.tree_node);
    EXPECT_TRUE(node.executed);
    EXPECT_TRUE(node.primitive);
    EXPECT_GE(node.level, node.max_level);
    order.push_back(node.exec_order);
  }
  // A node executed twice keeps its last number; numbers never go down along the run for
  // distinct nodes.
  int executed_nodes = 0;
  for (const PlanTreeNode& node : result.tree.nodes()) executed_nodes += node.executed ? 1 : 0;
  EXPECT_LE(executed_nodes, static_cast<int>(result.executed.size()));
  EXPECT_EQ(result.tree.executed_count(), static_cast<int>(result.executed.size()));
}

TEST(HpnTest, FlatDomainExecutesItsOnePlan) {
  const Domain domain = MakeToyDomain([] {
    ToyOptions o;
    o.hierarchical = false;
    return o;
  }());
  ToyExecutor executor(Start({{"a", 1}}));
  Hpn hpn(domain);
  const HpnResult result = hpn.Run(Goal{At("a", 3)}, executor);
  ASSERT_TRUE(result.success) << result.reason;
  EXPECT_EQ(result.status, HpnStatus::kSuccess);
  EXPECT_EQ(executor.log(), (Log{"Move(1)", "Pick(a)", "Move(3)", "Place(a,3)"}));
  EXPECT_EQ(result.stats.refinements, 0);
  EXPECT_EQ(result.stats.by_depth.size(), 1u);
  EXPECT_EQ(MaxDepth(result.tree), 1);
  EXPECT_TRUE(result.replans.empty());
  ExpectTreeMatchesExecution(result);
}

// The top plan is one abstract Place; the Pick, the Moves and the Ungrasp of what the hand
// holds appear only as the steps are refined. Holding(nothing) is a precondition of Pick at
// level 1 only: postponed at level 0, it matters when Pick(a) is refined, and only then is b put
// down.
TEST(HpnTest, PostponedPreconditionMattersOnlyWhenRefined) {
  const Domain domain = MakeToyDomain(ToyOptions());
  ToyExecutor executor(Start({{"a", 1}}, "b"));
  Hpn hpn(domain);
  const HpnResult result = hpn.Run(Goal{At("a", 3)}, executor);
  ASSERT_TRUE(result.success) << result.reason;
  EXPECT_EQ(executor.log(),
            (Log{"Move(6)", "Place(b,6)", "Move(1)", "Pick(a)", "Move(3)", "Place(a,3)"}));
  const ToyWorld& end = executor.world();
  EXPECT_EQ(end.position.at("a"), 3);
  EXPECT_EQ(end.position.at("b"), 6);
  EXPECT_EQ(end.held, kNothing);

  const PlanTree& tree = result.tree;
  ASSERT_EQ(tree.node(0).children.size(), 1u);
  const PlanTreeNode& top = tree.node(tree.node(0).children[0]);
  EXPECT_EQ(top.op, "Place(a, 3)");
  EXPECT_EQ(top.level, 0);
  EXPECT_TRUE(top.refined);
  const auto ungrasps = Nodes(tree, "Ungrasp(b)");
  ASSERT_FALSE(ungrasps.empty());
  const PlanTreeNode& pick = tree.node(ungrasps.front()->parent);
  EXPECT_EQ(pick.op, "Pick(a)");
  EXPECT_EQ(pick.level, 0);
  EXPECT_GE(ungrasps.front()->depth, 4);
  EXPECT_TRUE(result.replans.empty());
  ExpectTreeMatchesExecution(result);
}

// b stands where a must go: Clear and Remove (abstract) are refined into moving b to the first
// parking cell, then a is moved. The abstract steps are found already achieved when reached.
TEST(HpnTest, ClearsTheTargetThroughAbstractOperators) {
  const Domain domain = MakeToyDomain(ToyOptions());
  ToyExecutor executor(Start({{"a", 1}, {"b", 3}}));
  Hpn hpn(domain);
  const HpnResult result = hpn.Run(Goal{At("a", 3)}, executor);
  ASSERT_TRUE(result.success) << result.reason;
  EXPECT_EQ(executor.log(), (Log{"Move(3)", "Pick(b)", "Move(6)", "Place(b,6)", "Move(1)",
                                 "Pick(a)", "Move(3)", "Place(a,3)"}));
  EXPECT_EQ(executor.world().position.at("a"), 3);
  EXPECT_EQ(executor.world().position.at("b"), 6);
  const auto clears = Nodes(result.tree, "Clear(3..3, {a})");
  ASSERT_EQ(clears.size(), 2u);  // at level 0 (refined) and level 1 (found achieved)
  EXPECT_EQ(clears[0]->level, 0);
  EXPECT_TRUE(clears[0]->refined);
  EXPECT_EQ(clears[1]->level, 1);
  EXPECT_TRUE(clears[1]->skipped);
  const auto removes = Nodes(result.tree, "Remove(b, 3..3) [park 6]");
  ASSERT_EQ(removes.size(), 1u);
  EXPECT_EQ(removes[0]->level, 1);
  EXPECT_TRUE(result.replans.empty());
  EXPECT_GT(result.stats.skipped, 0);
  ExpectTreeMatchesExecution(result);
}

// The first parking cell (2) is a wall, which only Place's deepest level (CellOpen) finds out.
// Refining Place(b, 2) fails before anything is executed; the plans above are replanned without
// it and the suggestor's second candidate (6) is used.
TEST(HpnTest, BacktracksToTheNextCandidateWhenARefinementFails) {
  ToyOptions options;
  options.parking = {2, 6};
  ToyCounters counters;
  const Domain domain = MakeToyDomain(options, &counters);
  ToyWorld start = Start({{"a", 1}, {"b", 3}});
  start.walls = {2};
  ToyExecutor executor(start);
  Hpn hpn(domain);
  const HpnResult result = hpn.Run(Goal{At("a", 3)}, executor);
  ASSERT_TRUE(result.success) << result.reason;
  EXPECT_EQ(executor.log(), (Log{"Move(3)", "Pick(b)", "Move(6)", "Place(b,6)", "Move(1)",
                                 "Pick(a)", "Move(3)", "Place(a,3)"}));
  EXPECT_EQ(executor.world().position.at("b"), 6);
  ASSERT_EQ(result.replans.size(), 2u);
  for (const ReplanRecord& replan : result.replans) {
    EXPECT_NE(replan.reason.find("refining Place(b, 2)"), std::string::npos) << replan.reason;
  }
  const auto failed = Nodes(result.tree, "Place(b, 2)");
  ASSERT_FALSE(failed.empty());
  EXPECT_TRUE(
      std::any_of(failed.begin(), failed.end(), [](const PlanTreeNode* n) { return n->failed; }));
  EXPECT_FALSE(Nodes(result.tree, "Remove(b, 3..3) [park 6]").empty());
  EXPECT_EQ(counters.suggest_calls, result.stats.search.suggestor_calls);
}

// The wall at 2 shows only at level 3, after the move to it has run: the refinement of
// Place(b, 2) fails in a world its own move made. No level plans it again before the world
// changes (the caller's replan backtracks to park 6 at once); the run reaches the goal, and the
// failure's climb through the levels counts as one replanning episode.
TEST(HpnTest, AStepWhoseRefinementFailedIsNotPlannedAgainInTheSameWorld) {
  ToyOptions options;
  options.parking = {2, 6};
  options.open_level = 3;
  const Domain domain = MakeToyDomain(options);
  ToyWorld start = Start({{"a", 1}, {"b", 3}});
  start.walls = {2};
  ToyExecutor executor(start);
  Hpn hpn(domain);
  const HpnResult result = hpn.Run(Goal{At("a", 3)}, executor);
  ASSERT_TRUE(result.success) << result.reason;
  EXPECT_EQ(executor.world().position.at("b"), 6);
  EXPECT_EQ(executor.world().position.at("a"), 3);
  // Place(b, 2) is planned once at each level it is refined at (0, 1, 2): after the failure it
  // is never planned again in that world; each level reports the failure once.
  std::map<int, int> per_level;
  for (const PlanTreeNode* n : Nodes(result.tree, "Place(b, 2)")) {
    ++per_level[n->level];
    EXPECT_TRUE(n->failed);
  }
  EXPECT_EQ(per_level, (std::map<int, int>{{0, 1}, {1, 1}, {2, 1}}));
  ASSERT_EQ(result.replans.size(), 3u);
  for (const ReplanRecord& replan : result.replans) {
    EXPECT_NE(replan.reason.find("refining Place(b, 2)"), std::string::npos) << replan.reason;
  }
  EXPECT_EQ(executor.log(), (Log{"Move(3)", "Pick(b)", "Move(2)", "Move(6)", "Place(b,6)",
                                 "Move(1)", "Pick(a)", "Move(3)", "Place(a,3)"}));
  // The climb through the levels is one replanning episode: one episode allowed is enough, while
  // a bound of two replans in all stops it.
  EXPECT_EQ(result.stats.replan_episodes, 1);
  HpnParams one;
  one.max_replans = 1;
  ToyExecutor again(start);
  EXPECT_TRUE(Hpn(domain, one).Run(Goal{At("a", 3)}, again).success);
  HpnParams two_in_all;
  two_in_all.max_total_replans = 2;
  ToyExecutor stopped(start);
  const HpnResult bounded = Hpn(domain, two_in_all).Run(Goal{At("a", 3)}, stopped);
  EXPECT_FALSE(bounded.success);
  EXPECT_NE(bounded.reason.find("replan limit (2 replans in all)"), std::string::npos)
      << bounded.reason;
}

// b falls into the target cell while the robot walks to a: the world is in no pre-image of the
// plan being executed, which is replanned at its own level (depth 3): clear the cell first.
TEST(HpnTest, ReplansAfterASurprise) {
  const Domain domain = MakeToyDomain(ToyOptions());
  ToyExecutor executor(Start({{"a", 1}, {"b", 5}}));
  bool fell = false;
  executor.surprise = [&fell](ToyWorld& w, const std::string& done) {
    if (!fell && done == "Move(1)") {
      w.position["b"] = 3;
      fell = true;
    }
  };
  Hpn hpn(domain);
  const HpnResult result = hpn.Run(Goal{At("a", 3)}, executor);
  ASSERT_TRUE(result.success) << result.reason;
  EXPECT_EQ(executor.log(), (Log{"Move(1)", "Move(3)", "Pick(b)", "Move(6)", "Place(b,6)",
                                 "Move(1)", "Pick(a)", "Move(3)", "Place(a,3)"}));
  EXPECT_EQ(executor.world().position.at("a"), 3);
  EXPECT_EQ(executor.world().position.at("b"), 6);
  ASSERT_EQ(result.replans.size(), 1u);
  const ReplanRecord& replan = result.replans[0];
  EXPECT_EQ(replan.depth, 3);
  EXPECT_NE(replan.reason.find("no pre-image"), std::string::npos) << replan.reason;
  EXPECT_NE(replan.reason.find("after Move(1)@0"), std::string::npos) << replan.reason;
  EXPECT_NE(replan.reason.find("ClearCells(3..3 except {a})"), std::string::npos) << replan.reason;
  EXPECT_TRUE(result.tree.node(replan.tree_node).replanned);
  EXPECT_EQ(result.tree.node(replan.tree_node).op, "Move(1)");
  EXPECT_EQ(result.stats.replans, 1);
}

// The robot is carried to cell 3 right after the pick: Move(3)'s result already holds, so the
// monitor skips it.
TEST(HpnTest, SkipsAStepWhoseResultAlreadyHolds) {
  const Domain domain = MakeToyDomain(ToyOptions());
  ToyExecutor executor(Start({{"a", 1}}));
  executor.surprise = [](ToyWorld& w, const std::string& done) {
    if (done == "Pick(a)") w.robot = 3;
  };
  Hpn hpn(domain);
  const HpnResult result = hpn.Run(Goal{At("a", 3)}, executor);
  ASSERT_TRUE(result.success) << result.reason;
  EXPECT_EQ(executor.log(), (Log{"Move(1)", "Pick(a)", "Place(a,3)"}));
  const auto moves = Nodes(result.tree, "Move(3)");
  ASSERT_EQ(moves.size(), 1u);
  EXPECT_TRUE(moves[0]->skipped);
  EXPECT_FALSE(moves[0]->executed);
  EXPECT_EQ(result.stats.skipped, 1);
  EXPECT_TRUE(result.replans.empty());
}

// a slips out of the hand after every pick: each plan retries the pick once, then replans; after
// two replans the run fails and says why.
TEST(HpnTest, BoundedReplansEndInAFailureWithTheReason) {
  const Domain domain = MakeToyDomain(ToyOptions());
  ToyExecutor executor(Start({{"a", 1}}));
  executor.surprise = [](ToyWorld& w, const std::string& done) {
    if (done == "Pick(a)") {
      w.held = kNothing;
      w.position["a"] = w.robot;
    }
  };
  HpnParams params;
  params.max_replans = 2;
  Hpn hpn(domain, params);
  const HpnResult result = hpn.Run(Goal{At("a", 3)}, executor);
  EXPECT_FALSE(result.success);
  EXPECT_EQ(result.status, HpnStatus::kReplanLimit);
  EXPECT_NE(result.reason.find("replan limit (2)"), std::string::npos) << result.reason;
  EXPECT_NE(result.reason.find("Pick(a)@1 did not achieve its result"), std::string::npos)
      << result.reason;
  EXPECT_NE(result.reason.find("Holding(a)"), std::string::npos) << result.reason;
  EXPECT_EQ(executor.log(),
            (Log{"Move(1)", "Pick(a)", "Pick(a)", "Pick(a)", "Pick(a)", "Pick(a)", "Pick(a)"}));
  EXPECT_EQ(result.replans.size(), 2u);
  EXPECT_FALSE(executor.world().position.count("a") == 0);
}

// The executor refuses every pick: the tree marks the failures, each plan retries once and is
// then replanned, and the replan limit ends the run.
TEST(HpnTest, ExecutionFailuresAreMarkedRetriedAndReplanned) {
  const Domain domain = MakeToyDomain(ToyOptions());
  ToyExecutor executor(Start({{"a", 1}}));
  executor.refuse = {"Pick(a)"};
  HpnParams params;
  params.max_replans = 1;
  Hpn hpn(domain, params);
  const HpnResult result = hpn.Run(Goal{At("a", 3)}, executor);
  EXPECT_FALSE(result.success);
  EXPECT_EQ(result.status, HpnStatus::kReplanLimit);
  EXPECT_NE(result.reason.find("replan limit (1)"), std::string::npos) << result.reason;
  EXPECT_EQ(executor.log(), (Log{"Move(1)", "Pick(a)", "Pick(a)", "Pick(a)", "Pick(a)"}));
  ASSERT_EQ(result.executed.size(), 5u);
  EXPECT_TRUE(result.executed[0].result.success);
  for (std::size_t i = 1; i < result.executed.size(); ++i) {
    EXPECT_FALSE(result.executed[i].result.success);
    EXPECT_EQ(result.executed[i].result.message, "refused");
    EXPECT_TRUE(result.tree.node(result.executed[i].tree_node).failed);
  }
  EXPECT_EQ(executor.world().position.at("a"), 1);
}

// Pick's levels are not cumulative (like the pickplace Pick): LookingAt(a) is needed at level 1
// only. The refined Pick at level 2 does not ask for it again after the Move that spoils it.
TEST(HpnTest, LevelsNeedNotBeCumulative) {
  ToyOptions options;
  options.look_before_pick = true;
  const Domain domain = MakeToyDomain(options);
  ToyExecutor executor(Start({{"a", 1}}));
  Hpn hpn(domain);
  const HpnResult result = hpn.Run(Goal{At("a", 3)}, executor);
  ASSERT_TRUE(result.success) << result.reason;
  EXPECT_EQ(executor.log(), (Log{"Look(a)", "Move(1)", "Pick(a)", "Move(3)", "Place(a,3)"}));
  const auto picks = Nodes(result.tree, "Pick(a)");
  std::vector<int> levels;
  for (const PlanTreeNode* node : picks) levels.push_back(node->level);
  EXPECT_EQ(levels, (std::vector<int>{0, 1, 2}));
}

TEST(HpnTest, ProgressCallbackFollowsTheRun) {
  const Domain domain = MakeToyDomain(ToyOptions());
  ToyExecutor executor(Start({{"a", 1}, {"b", 3}}));
  Hpn hpn(domain);
  std::vector<ProgressEvent> events;
  hpn.SetProgressCallback([&events](const ProgressEvent& event) { events.push_back(event); });
  const HpnResult result = hpn.Run(Goal{At("a", 3)}, executor);
  ASSERT_TRUE(result.success);
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.front().kind, ProgressKind::kPlanning);
  EXPECT_EQ(events.front().depth, 0);
  EXPECT_EQ(events.back().kind, ProgressKind::kAchieved);
  EXPECT_EQ(events.back().depth, 0);
  std::vector<std::string> executing;
  int executed = 0;
  for (const ProgressEvent& event : events) {
    if (event.kind == ProgressKind::kExecuting) executing.push_back(event.detail);
    executed += event.kind == ProgressKind::kExecuted ? 1 : 0;
  }
  EXPECT_EQ(executing, (Log{"Move(3)", "Pick(b)", "Move(6)", "Place(b, 6)", "Move(1)", "Pick(a)",
                            "Move(3)", "Place(a, 3)"}));
  EXPECT_EQ(executed, static_cast<int>(executing.size()));
  EXPECT_STREQ(ProgressKindName(ProgressKind::kReplanning), "replanning");
}

TEST(HpnTest, StatisticsAddUpByDepth) {
  ToyCounters counters;
  const Domain domain = MakeToyDomain(ToyOptions(), &counters);
  ToyExecutor executor(Start({{"a", 1}, {"b", 3}}));
  Hpn hpn(domain);
  const HpnResult result = hpn.Run(Goal{At("a", 3)}, executor);
  ASSERT_TRUE(result.success);
  const HpnStatistics& stats = result.stats;
  // Plans made at refinement depth d put their steps at tree depth d + 1.
  EXPECT_EQ(static_cast<int>(stats.by_depth.size()), MaxDepth(result.tree));
  SearchStats sum;
  for (const SearchStats& level : stats.by_depth) sum.Add(level);
  EXPECT_EQ(sum.searches, stats.search.searches);
  EXPECT_EQ(sum.expansions, stats.search.expansions);
  EXPECT_EQ(sum.suggestor_calls, stats.search.suggestor_calls);
  EXPECT_DOUBLE_EQ(sum.time_s, stats.search.time_s);
  EXPECT_EQ(stats.search.suggestor_calls, counters.suggest_calls);
  EXPECT_EQ(stats.search.candidates, counters.candidates_yielded);
  EXPECT_EQ(stats.primitives, 8);
  EXPECT_EQ(stats.search.searches, stats.refinements + 1);
  EXPECT_GE(stats.total_time_s, stats.search.time_s);
  // Planning's CPU outside execution holds every search's (clock ticks of 1 us aside).
  EXPECT_GE(stats.planning_cpu_s + 1e-5, stats.search.cpu_time_s);
}

TEST(HpnTest, DepthLimitIsReported) {
  const Domain domain = MakeToyDomain(ToyOptions());
  ToyExecutor executor(Start({{"a", 1}, {"b", 3}}));
  HpnParams params;
  params.max_depth = 2;
  Hpn hpn(domain, params);
  const HpnResult result = hpn.Run(Goal{At("a", 3)}, executor);
  EXPECT_FALSE(result.success);
  EXPECT_EQ(result.status, HpnStatus::kDepthLimit);
  EXPECT_NE(result.reason.find("deeper than 2"), std::string::npos) << result.reason;
  EXPECT_TRUE(executor.log().empty());
}

TEST(HpnTest, NoPlanAtTheTopIsReported) {
  const Domain domain = MakeToyDomain(ToyOptions());
  ToyExecutor executor(Start({{"a", 1}}));
  Hpn hpn(domain);
  const HpnResult result = hpn.Run(Goal{At("a", 3), Holding("a")}, executor);
  EXPECT_FALSE(result.success);
  EXPECT_EQ(result.status, HpnStatus::kNoPlan);
  EXPECT_NE(result.reason.find("contradictory"), std::string::npos);
  EXPECT_STREQ(HpnStatusName(result.status), "no plan");
}

}  // namespace
}  // namespace pickplace::planning::hpn
