// Goal parsing: the three spellings of "and", every fluent kind, and bad strings with the
// position of the error.
#include "planning/pickplace/goal_parser.h"

#include <gtest/gtest.h>

#include "planning/pickplace/fluents.h"
#include "tests/planning/pickplace/swap_world.h"

namespace pickplace::planning::pickplace {
namespace {

std::string ErrorOf(const std::string& text) {
  try {
    ParseGoalFluents(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(GoalParserTest, TheSwapGoalInEverySpelling) {
  const hpn::Goal expected{KIn("thing1", "loc_back"), KIn("thing0", "loc_front")};
  EXPECT_EQ(ParseGoal("KIn(thing1, loc_back) ∧ KIn(thing0, loc_front)"), expected);
  EXPECT_EQ(ParseGoal("KIn(thing1,loc_back)&KIn(thing0,loc_front)"), expected);
  EXPECT_EQ(ParseGoal("KIn(thing1, loc_back) && KIn(thing0, loc_front)"), expected);
  EXPECT_EQ(ParseGoal("  KIn( thing1 , loc_back )  AND KIn(thing0, loc_front) "), expected);
  const auto written = ParseGoalFluents("KIn(thing1, loc_back) ∧ KIn(thing0, loc_front)");
  ASSERT_EQ(written.size(), 2u);
  EXPECT_EQ(written[0].Name(), "KIn(thing1, loc_back)");
  EXPECT_EQ(PlacementOrder(written, GoalOrder::kAsWritten),
            (std::vector<std::string>{"thing1", "thing0"}));
  EXPECT_EQ(PlacementOrder(written, GoalOrder::kReversed),
            (std::vector<std::string>{"thing0", "thing1"}));
}

TEST(GoalParserTest, EveryFluentKind) {
  const auto f = ParseGoalFluents(
      "ScannedTable and ScannedTable() and LookingAt(a) and LookedAt(a) and In(a, r) and "
      "Holding(nothing) and Holding(b) and ClearX(r) and ClearX(r, {a, b}) and ClearX(r, {}) and "
      "Overlaps(a, r) and ¬Overlaps(b, r) and not Overlaps(c, r) and !Overlaps(d, r)");
  std::vector<std::string> names;
  for (const auto& x : f) names.push_back(x.Name());
  EXPECT_EQ(names, (std::vector<std::string>{
                       "ScannedTable", "ScannedTable", "LookingAt(a)", "LookedAt(a)", "In(a, r)",
                       "Holding(Nothing)", "Holding(b)", "ClearX(r, {})", "ClearX(r, {a, b})",
                       "ClearX(r, {})", "Overlaps(a, r)", "not Overlaps(b, r)",
                       "not Overlaps(c, r)", "not Overlaps(d, r)"}));
  EXPECT_EQ(ParseGoalFluents("In(a, r)", {true})[0].Name(), "In(a, r, strict)");
}

TEST(GoalParserTest, BadStringsSayWhatAndWhere) {
  EXPECT_NE(ErrorOf("").find("empty"), std::string::npos);
  EXPECT_NE(ErrorOf("   ").find("at character 4"), std::string::npos);
  EXPECT_NE(ErrorOf("KIn(thing1 loc_back)").find("expected ','"), std::string::npos);
  EXPECT_NE(ErrorOf("KIn(thing1 loc_back)").find("at character 12"), std::string::npos);
  EXPECT_NE(ErrorOf("KIn(thing1, loc_back").find("to close KIn"), std::string::npos);
  EXPECT_NE(ErrorOf("Kin(thing1, loc_back)").find("unknown fluent 'Kin'"), std::string::npos);
  EXPECT_NE(ErrorOf("Kin(thing1, loc_back)").find("at character 1"), std::string::npos);
  // Characters, not bytes: "∧" is three bytes and one character.
  EXPECT_NE(ErrorOf("KIn(a, r) ∧ Foo(b)").find("at character 13"), std::string::npos);
  EXPECT_NE(ErrorOf("KIn(a, r) ∧").find("after the conjunction"), std::string::npos);
  EXPECT_NE(ErrorOf("KIn(a, r) KIn(b, s)").find("between fluents"), std::string::npos);
  EXPECT_NE(ErrorOf("KIn(a, r, s)").find("takes 2"), std::string::npos);
  EXPECT_NE(ErrorOf("In(, r)").find("expected an object name"), std::string::npos);
  EXPECT_NE(ErrorOf("ClearX(r, {a,})").find("expected an object name"), std::string::npos);
  EXPECT_NE(ErrorOf("ClearX(r, a)").find("expected '{'"), std::string::npos);
  EXPECT_NE(ErrorOf("¬In(a, r)").find("only Overlaps can be negated"), std::string::npos);
  EXPECT_NE(ErrorOf("ScannedTable(x)").find("no arguments"), std::string::npos);
  EXPECT_NE(ErrorOf("andKIn(a, r)").find("unknown fluent 'andKIn'"), std::string::npos);
}

TEST(GoalParserTest, ValidateNamesTheUnknownObjectOrRegion) {
  const auto w = testing::MakeWorld(testing::SwapScene());
  EXPECT_NO_THROW(ValidateGoal(ParseGoal("KIn(thing1, loc_back) ∧ KIn(thing0, loc_front)"), *w));
  try {
    ValidateGoal(ParseGoal("KIn(thing7, loc_back)"), *w);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no object 'thing7'"), std::string::npos) << e.what();
  }
  try {
    ValidateGoal(ParseGoal("KIn(thing1, loc_side)"), *w);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no region 'loc_side'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("park_a"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pickplace::planning::pickplace
