#include "executive/truth_check.h"

#include <gtest/gtest.h>

#include "planning/pickplace/domain_world.h"
#include "planning/pickplace/goal_parser.h"
#include "worldmodel/scene_yaml.h"
#include "worldmodel/world_from_scene.h"

namespace pickplace::executive {
namespace {

namespace pp = planning::pickplace;

// thing0 (the can) stands in loc_back, thing1 (the box) in loc_front.
worldmodel::Scene Swap() {
  return worldmodel::LoadScene(std::string(PICKPLACE_DATASETS_DIR) + "/scenes/swap.yaml");
}

TEST(TruthCheckTest, APerceivedPositionIsTheNearestTrueMovableObjectWithinReach) {
  const worldmodel::Scene truth = Swap();
  const Eigen::Vector3d can = TrueCentreInBase(truth, "thing0");
  EXPECT_EQ(NearestTrueObject(truth, can + Eigen::Vector3d(0.01, 0.0, 0.0)), "thing0");
  EXPECT_EQ(NearestTrueObject(truth, TrueCentreInBase(truth, "thing1")), "thing1");
  // 7 cm beside the can and farther from the box: nobody's.
  EXPECT_EQ(NearestTrueObject(truth, can + Eigen::Vector3d(0.0, -0.07, 0.0)), "");
  // Books are not movable: never a perceived object's true object.
  EXPECT_EQ(NearestTrueObject(truth, TrueCentreInBase(truth, "book0")), "");
}

TEST(TruthCheckTest, AnObjectRestsOnTheSolidUnderItsBottom) {
  const worldmodel::Scene truth = Swap();
  // Both objects stand in the cabinet's bottom compartment, on the table's top.
  EXPECT_EQ(TrueSupportOf(truth, "thing0"), "table_top");
  EXPECT_EQ(TrueSupportOf(truth, "thing1"), "table_top");
  EXPECT_EQ(TrueSupportOf(truth, "no_such_object"), "");
}

TEST(TruthCheckTest, TheGoalHoldsOnlyWhereTheTrueObjectsStandAndNotWhileHeld) {
  const worldmodel::Scene truth = Swap();
  const auto regions = worldmodel::RegionsInBase(truth);
  const std::map<std::string, std::string> true_of = {{"thing0", "thing0"}, {"thing1", "thing1"}};
  bool holds = false;
  const auto start = pp::ParseGoalFluents("KIn(thing0, loc_back) ∧ KIn(thing1, loc_front)");
  const auto as_is = CheckGoalInTruth(start, regions, truth, true_of, std::nullopt, &holds);
  ASSERT_EQ(as_is.size(), 2u);
  EXPECT_TRUE(holds);
  EXPECT_TRUE(as_is[0].checked && as_is[0].holds);
  EXPECT_EQ(as_is[0].true_object, "thing0");

  const auto swap = pp::ParseGoalFluents("KIn(thing1, loc_back) ∧ KIn(thing0, loc_front)");
  const auto swapped = CheckGoalInTruth(swap, regions, truth, true_of, std::nullopt, &holds);
  EXPECT_FALSE(holds);
  EXPECT_FALSE(swapped[0].holds);
  EXPECT_FALSE(swapped[1].holds);

  // Where it stands, but still in the true gripper.
  const auto held = CheckGoalInTruth(start, regions, truth, true_of, std::string("thing0"), &holds);
  EXPECT_FALSE(holds);
  EXPECT_FALSE(held[0].holds);
  EXPECT_EQ(held[0].note, "still held");
  EXPECT_TRUE(held[1].holds);

  // A planner id that stands for no true object never holds.
  const auto unknown =
      CheckGoalInTruth(start, regions, truth, {{"thing1", "thing1"}}, std::nullopt, &holds);
  EXPECT_FALSE(holds);
  EXPECT_EQ(unknown[0].note, "no true object for thing0");
}

PrimitiveRecord Record(const char* name, std::vector<drivers::RobotContact> contacts) {
  PrimitiveRecord r;
  r.name = name;
  r.contacts = std::move(contacts);
  return r;
}

drivers::RobotContact Contact(const char* step, const char* part, const char* hit, double depth) {
  drivers::RobotContact c;
  c.step = step;
  c.part = part;
  c.hit = hit;
  c.depth_m = depth;
  return c;
}

TEST(TruthCheckTest, ContactsWithTheHandledObjectAndItsSupportAreAllowedOthersAreNot) {
  const worldmodel::Scene truth = Swap();
  const std::vector<PrimitiveRecord> records = {
      Record(pp::kPickPrimitive, {Contact("approach", "gripper", "thing1", 0.01),
                                  Contact("move", "arm", "cabinet_top", 0.02)}),
      Record(pp::kPlacePrimitive, {Contact("approach", "held", "table_top", 0.015),
                                   Contact("approach", "held", "table_top", 0.03),
                                   Contact("move", "arm", "thing0", 0.01)}),
      Record(pp::kPickPrimitive, {Contact("depart", "gripper", "thing1", 0.005)}),
  };
  const std::vector<std::string> handled_true = {"thing1", "thing1", ""};
  TaskOutcome out;
  ClassifyCollisions(records, handled_true, truth, &out);
  ASSERT_EQ(out.collisions.size(), 6u);
  EXPECT_TRUE(out.collisions[0].allowed);   // the handled object
  EXPECT_FALSE(out.collisions[1].allowed);  // the cabinet: fixed
  EXPECT_TRUE(out.collisions[1].with_fixed);
  EXPECT_TRUE(out.collisions[2].allowed);   // the held box set on the table, 1.5 cm deep
  EXPECT_FALSE(out.collisions[3].allowed);  // 3 cm into it
  EXPECT_FALSE(out.collisions[4].allowed);  // the can: movable, not handled
  EXPECT_FALSE(out.collisions[4].with_fixed);
  EXPECT_TRUE(out.collisions[5].allowed);  // the fingers leaving the box just set down
  EXPECT_EQ(out.collisions[5].primitive, 3);
  EXPECT_EQ(out.forbidden_collisions, 3);
  EXPECT_EQ(out.collisions_with_fixed, 2);
}

}  // namespace
}  // namespace pickplace::executive
