#include "planning/hpn/goal.h"

#include <unordered_set>

#include <gtest/gtest.h>

#include "tests/planning/hpn/toy_domain.h"

namespace pickplace::planning::hpn {
namespace {

using toy::At;
using toy::ClearCells;
using toy::Holding;
using toy::kNothing;
using toy::RobotAt;

TEST(GoalTest, NormalisedRegardlessOfOrderAndDuplicates) {
  const Goal g1{At("a", 3), RobotAt(1), At("a", 3)};
  const Goal g2{RobotAt(1), At("a", 3)};
  EXPECT_EQ(g1, g2);
  EXPECT_EQ(g1.Hash(), g2.Hash());
  EXPECT_EQ(g1.size(), 2u);
  EXPECT_EQ(g1.Name(), "{At(a,3), RobotAt(1)}");
  std::unordered_set<Goal, GoalHash> set = {g1, g2, Goal{RobotAt(1)}};
  EXPECT_EQ(set.size(), 2u);
}

TEST(GoalTest, DropsEntailedMembers) {
  const Goal goal{ClearCells(3, 3, {"a", "b"}), ClearCells(3, 3, {"a"}), RobotAt(2)};
  ASSERT_EQ(goal.size(), 2u);
  EXPECT_TRUE(goal.Contains(ClearCells(3, 3, {"a"})));
  EXPECT_FALSE(goal.Contains(ClearCells(3, 3, {"a", "b"})));
  EXPECT_TRUE(goal.Entails(ClearCells(3, 3, {"a", "b"})));
  EXPECT_TRUE(goal.Entails(Goal{ClearCells(3, 3, {"a", "b", "c"}), RobotAt(2)}));
  EXPECT_FALSE(goal.Entails(Goal{RobotAt(3)}));
  EXPECT_EQ(goal, (Goal{ClearCells(3, 3, {"a"}), RobotAt(2)}));
}

TEST(GoalTest, FindsContradictions) {
  EXPECT_TRUE((Goal{At("a", 3), RobotAt(1)}).IsConsistent());
  const Goal bad{Holding("a"), At("a", 3), RobotAt(1)};
  const auto contradiction = bad.FindContradiction();
  ASSERT_TRUE(contradiction.has_value());
  EXPECT_TRUE((contradiction->first == Holding("a") && contradiction->second == At("a", 3)) ||
              (contradiction->first == At("a", 3) && contradiction->second == Holding("a")));
  EXPECT_FALSE((Goal{Holding("a"), Holding(kNothing)}).IsConsistent());
}

TEST(GoalTest, HoldsWhenEveryMemberHolds) {
  toy::ToyWorld w;
  w.robot = 1;
  w.position = {{"a", 3}};
  EXPECT_TRUE(Goal().Holds(w));
  EXPECT_TRUE((Goal{At("a", 3), RobotAt(1)}).Holds(w));
  EXPECT_FALSE((Goal{At("a", 3), RobotAt(2)}).Holds(w));
  EXPECT_EQ(Goal().Name(), "{}");
}

TEST(GoalTest, AndConjoins) {
  const Goal g = Goal{At("a", 3)}.And(Goal{RobotAt(1), At("a", 3)});
  EXPECT_EQ(g, (Goal{At("a", 3), RobotAt(1)}));
}

}  // namespace
}  // namespace pickplace::planning::hpn
