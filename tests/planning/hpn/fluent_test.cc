#include "planning/hpn/fluent.h"

#include <stdexcept>
#include <unordered_set>

#include <gtest/gtest.h>

#include "tests/planning/hpn/toy_domain.h"

namespace pickplace::planning::hpn {
namespace {

using toy::At;
using toy::ClearCells;
using toy::Holding;
using toy::InCells;
using toy::kNothing;
using toy::RobotAt;
using toy::ToyWorld;

ToyWorld World1() {
  ToyWorld w;
  w.robot = 2;
  w.position = {{"a", 1}, {"b", 3}};
  return w;
}

TEST(FluentTest, NameHashAndEqualityAreByValue) {
  const Fluent x = At("a", 3);
  const Fluent y = At("a", 3);
  EXPECT_EQ(x.Name(), "At(a,3)");
  EXPECT_EQ(x, y);
  EXPECT_EQ(x.Hash(), y.Hash());
  EXPECT_NE(x, At("a", 4));
  std::unordered_set<Fluent, FluentHash> set = {x, y, At("b", 3)};
  EXPECT_EQ(set.size(), 2u);
}

TEST(FluentTest, NullImplementationThrows) { EXPECT_THROW(Fluent(nullptr), std::invalid_argument); }

TEST(FluentTest, HoldsReadsTheWorld) {
  const ToyWorld w = World1();
  EXPECT_TRUE(At("a", 1).Holds(w));
  EXPECT_FALSE(At("a", 3).Holds(w));
  EXPECT_TRUE(RobotAt(2).Holds(w));
  EXPECT_TRUE(Holding(kNothing).Holds(w));
  EXPECT_TRUE(InCells("b", 2, 4).Holds(w));
  EXPECT_FALSE(ClearCells(0, 3, {"a"}).Holds(w));  // b at 3
  EXPECT_TRUE(ClearCells(0, 3, {"a", "b"}).Holds(w));
}

TEST(FluentTest, WorldOfAnotherDomainThrows) {
  struct OtherWorld : World {};
  const OtherWorld other;
  EXPECT_THROW(At("a", 1).Holds(other), std::invalid_argument);
}

// ClearCells entails by subsets, like ClearX(R, {exceptions}): a larger range with fewer
// exceptions is the stronger statement.
TEST(FluentTest, ClearCellsEntailsBySubsets) {
  EXPECT_TRUE(ClearCells(3, 3, {"a"}).Entails(ClearCells(3, 3, {"a", "b"})));
  EXPECT_FALSE(ClearCells(3, 3, {"a", "b"}).Entails(ClearCells(3, 3, {"a"})));
  EXPECT_TRUE(ClearCells(2, 5, {}).Entails(ClearCells(3, 4, {"c"})));
  EXPECT_FALSE(ClearCells(3, 4, {}).Entails(ClearCells(2, 4, {})));
  EXPECT_TRUE(ClearCells(2, 5, {"a"}).Entails(Not(InCells("b", 3, 3))));
  EXPECT_FALSE(ClearCells(2, 5, {"b"}).Entails(Not(InCells("b", 3, 3))));
  EXPECT_TRUE(ClearCells(2, 5, {}).Entails(ClearCells(2, 5, {})));  // identity
}

// Brute force: over every placement of a and b on cells 0..5, "A entails B" must mean B holds
// wherever A holds, and "A contradicts B" that they never hold together.
TEST(FluentTest, EntailsAndContradictsAgreeWithEnumeration) {
  const std::vector<Fluent> fluents = {
      ClearCells(2, 3, {}),
      ClearCells(2, 3, {"a"}),
      ClearCells(3, 3, {"a"}),
      ClearCells(1, 4, {"b"}),
      At("a", 3),
      At("a", 4),
      At("b", 3),
      InCells("a", 2, 4),
      Not(InCells("a", 2, 4)),
      Not(InCells("b", 3, 3)),
      Holding("a"),
      Holding(kNothing),
      Holding("b"),
      Not(At("a", 3)),
  };
  std::vector<ToyWorld> worlds;
  for (int a = -1; a < 6; ++a) {
    for (int b = -1; b < 6; ++b) {
      if (a >= 0 && a == b) continue;
      if (a < 0 && b < 0) continue;  // one hand
      ToyWorld w;
      if (a >= 0) w.position["a"] = a;
      if (b >= 0) w.position["b"] = b;
      w.held = a < 0 ? "a" : (b < 0 ? "b" : kNothing);
      worlds.push_back(w);
    }
  }
  for (const Fluent& x : fluents) {
    for (const Fluent& y : fluents) {
      bool y_whenever_x = true;
      bool ever_both = false;
      for (const ToyWorld& w : worlds) {
        const bool hx = x.Holds(w);
        const bool hy = y.Holds(w);
        if (hx && !hy) y_whenever_x = false;
        if (hx && hy) ever_both = true;
      }
      // Entailment and contradiction claims must be sound (they may be incomplete).
      if (x.Entails(y)) {
        EXPECT_TRUE(y_whenever_x) << x << " claims to entail " << y;
      }
      if (x.Contradicts(y)) {
        EXPECT_FALSE(ever_both) << x << " claims to contradict " << y;
      }
      EXPECT_EQ(x.Contradicts(y), y.Contradicts(x)) << "Contradicts is symmetric";
    }
  }
  // And the claims the planner relies on are made.
  EXPECT_TRUE(Holding("a").Contradicts(Holding(kNothing)));
  EXPECT_TRUE(At("a", 3).Contradicts(Holding("a")));
  EXPECT_TRUE(ClearCells(2, 3, {}).Contradicts(At("b", 3)));
  EXPECT_TRUE(At("a", 4).Entails(Not(InCells("a", 3, 3))));
}

TEST(FluentTest, NotNegates) {
  const ToyWorld w = World1();
  const Fluent in = InCells("b", 3, 3);
  const Fluent out = Not(in);
  EXPECT_EQ(out.Name(), "not InCells(b,3..3)");
  EXPECT_FALSE(out.Holds(w));
  EXPECT_TRUE(Not(At("a", 3)).Holds(w));
  EXPECT_EQ(Not(out), in);  // double negation simplified
  EXPECT_TRUE(out.Contradicts(in));
  EXPECT_TRUE(in.Contradicts(out));
  EXPECT_TRUE(out.Contradicts(At("b", 3)));  // At(b,3) entails InCells(b,3..3)
  EXPECT_TRUE(out.Entails(Not(InCells("b", 3, 3))));
  // ¬f ⊨ ¬g when g ⊨ f: At(b,3) ⊨ InCells(b,3..3).
  EXPECT_TRUE(Not(InCells("b", 3, 3)).Entails(Not(At("b", 3))));
  EXPECT_FALSE(Not(At("b", 3)).Entails(Not(InCells("b", 3, 3))));
  EXPECT_NE(out, in);
  const auto* negated = out.As<NotFluent>();
  ASSERT_NE(negated, nullptr);
  EXPECT_EQ(negated->inner(), in);
}

}  // namespace
}  // namespace pickplace::planning::hpn
