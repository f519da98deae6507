#include "executive/task_session.h"

#include <stdexcept>

#include <gtest/gtest.h>

#include "drivers/sim/simulated_robot.h"
#include "worldmodel/scene_yaml.h"
#include "worldmodel/world_from_scene.h"

namespace pickplace::executive {
namespace {

namespace pp = planning::pickplace;

worldmodel::Scene Swap() {
  return worldmodel::LoadScene(std::string(PICKPLACE_DATASETS_DIR) + "/scenes/swap.yaml");
}

drivers::sim::SimulatedRobotParams Fast() {
  drivers::sim::SimulatedRobotParams p;
  p.sensors.laser.scans = 60;
  return p;
}

TaskSessionConfig Config(const worldmodel::Scene& scene, const std::string& goal) {
  TaskSessionConfig c;
  c.goal_text = goal;
  c.regions_base = worldmodel::RegionsInBase(scene);
  return c;
}

TEST(TaskSessionTest, AGoalThatDoesNotParseIsRefusedBeforeTheRobotIsUsed) {
  const worldmodel::Scene scene = Swap();
  drivers::sim::SimulatedRobot sim(scene, Fast(), 1);
  EXPECT_THROW(TaskSession(sim, Config(scene, "KIn(thing0")), std::invalid_argument);
  EXPECT_THROW(TaskSession(sim, Config(scene, "Frobnicate(thing0, loc_back)")),
               std::invalid_argument);
  EXPECT_EQ(sim.fired_faults().size(), 0u);
}

TEST(TaskSessionTest, TheOrderSetsWhichObjectIsPlacedFirst) {
  const worldmodel::Scene scene = Swap();
  drivers::sim::SimulatedRobot sim(scene, Fast(), 1);
  TaskSessionConfig c = Config(scene, "KIn(thing1, loc_back) ∧ KIn(thing0, loc_front)");
  const TaskSession as_written(sim, c);
  EXPECT_EQ(as_written.domain_params().placement_order,
            (std::vector<std::string>{"thing1", "thing0"}));
  c.order = pp::GoalOrder::kReversed;
  const TaskSession reversed(sim, c);
  EXPECT_EQ(reversed.domain_params().placement_order,
            (std::vector<std::string>{"thing0", "thing1"}));
  EXPECT_EQ(reversed.fluents().size(), 2u);
}

TEST(TaskSessionTest, StartPerceivesTheWorldAndRefusesAGoalNamingAnObjectItDoesNotHave) {
  const worldmodel::Scene scene = Swap();
  drivers::sim::SimulatedRobot sim(scene, Fast(), 1);
  TaskSession unknown(sim, Config(scene, "KIn(thing7, loc_back)"));
  EXPECT_THROW(unknown.Start(), std::invalid_argument);

  TaskSession known(sim, Config(scene, "KIn(thing0, loc_back)"));
  known.Start();
  EXPECT_EQ(known.executor().world().revision(), 0u);
  EXPECT_GE(known.executor().world().model().objects.size(), 2u);
  // The can already stands in loc_back: the goal holds in the perceived world, and HPN ends
  // without running a primitive that moves the robot.
  const planning::hpn::HpnResult result = known.Run();
  EXPECT_TRUE(result.success) << result.reason;
  for (const auto& e : result.executed) {
    EXPECT_NE(e.primitive.name, pp::kPickPrimitive);
    EXPECT_NE(e.primitive.name, pp::kPlacePrimitive);
  }
}

}  // namespace
}  // namespace pickplace::executive
