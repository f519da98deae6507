#include "planning/hpn/operator.h"

#include <any>
#include <stdexcept>

#include <gtest/gtest.h>

#include "planning/hpn/abstraction.h"
#include "tests/planning/hpn/toy_domain.h"

namespace pickplace::planning::hpn {
namespace {

TEST(OperatorTest, BindingsFindAndGet) {
  Bindings bindings;
  EXPECT_TRUE(bindings.empty());
  bindings.Add("SuggestGrasps", Candidate{"grasp 0", 0.0, 7});
  bindings.Add("SuggestPickMotion", Candidate{"motion#2", 0.8, std::string("path")});
  EXPECT_EQ(bindings.size(), 2u);
  EXPECT_EQ(bindings.Get<int>("SuggestGrasps"), 7);
  EXPECT_EQ(bindings.Get<std::string>("SuggestPickMotion"), "path");
  EXPECT_EQ(bindings.Find("SuggestParkingSpace"), nullptr);
  EXPECT_THROW(bindings.Get<int>("SuggestParkingSpace"), std::out_of_range);
  EXPECT_THROW(bindings.Get<double>("SuggestGrasps"), std::bad_any_cast);
  EXPECT_DOUBLE_EQ(bindings.Cost(), 0.8);
  EXPECT_EQ(bindings.Describe(), "grasp 0, motion#2");
}

TEST(OperatorTest, StreamOfYieldsInOrderThenEnds) {
  CandidateStream stream = StreamOf({Candidate{"x", 1.0, 1}, Candidate{"y", 2.0, 2}});
  auto first = stream();
  auto second = stream();
  ASSERT_TRUE(first && second);
  EXPECT_EQ(first->label, "x");
  EXPECT_EQ(std::any_cast<int>(second->value), 2);
  EXPECT_FALSE(stream().has_value());
  EXPECT_FALSE(stream().has_value());
}

TEST(OperatorTest, KeyLabelAndPrimitive) {
  auto op = std::make_shared<Operator>();
  op->name = "Place";
  op->args = {"thing1", "loc_back"};
  op->max_level = 3;
  op->primitive = "PlacePrimitive";
  EXPECT_EQ(op->Key(), "Place(thing1, loc_back)");
  OperatorInstance instance;
  instance.op = op;
  instance.level = 3;
  instance.bindings.Add("SuggestPlaceMotion", Candidate{"motion#3", 0.5, 3});
  EXPECT_EQ(instance.Name(), "Place(thing1, loc_back)");
  EXPECT_EQ(instance.Label(), "Place(thing1, loc_back) [motion#3]");
  EXPECT_TRUE(instance.IsExecutable());
  const Primitive primitive = instance.MakePrimitive();
  EXPECT_EQ(primitive.name, "PlacePrimitive");
  EXPECT_EQ(primitive.args, (std::vector<std::string>{"thing1", "loc_back"}));
  EXPECT_EQ(primitive.bindings.Get<int>("SuggestPlaceMotion"), 3);
  EXPECT_EQ(primitive.Describe(), "PlacePrimitive(thing1, loc_back) [motion#3]");
  instance.level = 2;
  EXPECT_FALSE(instance.IsExecutable());  // preconditions of level 3 postponed

  auto abstract = std::make_shared<Operator>();
  abstract->name = "PlaceK";
  abstract->args = {"thing1", "loc_back"};
  OperatorInstance placek;
  placek.op = abstract;
  EXPECT_FALSE(placek.IsPrimitive());
  EXPECT_TRUE(placek.AtMaxLevel());
  EXPECT_THROW(placek.MakePrimitive(), std::logic_error);
}

TEST(AbstractionTest, NextRaisesOneInstance) {
  const Abstraction top;
  EXPECT_EQ(top.LevelOf("Pick(a)"), 0);
  EXPECT_EQ(top.Describe(), "{}");
  const Abstraction next = top.Next("Pick(a)", 0);
  EXPECT_EQ(next.LevelOf("Pick(a)"), 1);
  EXPECT_EQ(next.LevelOf("Pick(b)"), 0);
  const Abstraction deeper = next.Next("Place(a, 3)", 1);
  EXPECT_EQ(deeper.LevelOf("Place(a, 3)"), 2);
  EXPECT_EQ(deeper.LevelOf("Pick(a)"), 1);
  EXPECT_EQ(deeper.Describe(), "{Pick(a): 1, Place(a, 3): 2}");
  EXPECT_EQ(top.LevelOf("Pick(a)"), 0);  // values, not shared
}

}  // namespace
}  // namespace pickplace::planning::hpn
