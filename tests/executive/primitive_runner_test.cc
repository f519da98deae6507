#include "executive/primitive_runner.h"

#include <algorithm>

#include <gtest/gtest.h>

#include "drivers/sim/simulated_robot.h"
#include "planning/motion/ik.h"
#include "planning/pickplace/domain_world.h"
#include "worldmodel/scene_yaml.h"
#include "worldmodel/world_from_scene.h"

namespace pickplace::executive {
namespace {

namespace pm = planning::motion;
namespace pp = planning::pickplace;
using planning::hpn::Candidate;
using planning::hpn::Primitive;

worldmodel::Scene Swap() {
  return worldmodel::LoadScene(std::string(PICKPLACE_DATASETS_DIR) + "/scenes/swap.yaml");
}

drivers::sim::SimulatedRobotParams Fast() {
  drivers::sim::SimulatedRobotParams p;
  p.sensors.laser.scans = 60;
  return p;
}

Primitive Make(const char* name, std::vector<std::string> args) {
  Primitive p;
  p.name = name;
  p.args = std::move(args);
  return p;
}

Primitive WithMotion(Primitive p, const char* suggestor, pm::ArmMotion motion) {
  p.bindings.Add(suggestor, Candidate{"motion", 0.0, std::move(motion)});
  return p;
}

const worldmodel::Region& RegionNamed(const std::vector<worldmodel::Region>& regions,
                                      const std::string& name) {
  for (const auto& r : regions) {
    if (r.name == name) return r;
  }
  throw std::runtime_error("no region " + name);
}

Eigen::Vector3d TrueCentreInBase(const drivers::sim::SimulatedRobot& sim, const std::string& id) {
  return worldmodel::BaseLinkPose(sim.truth().robot).inverse() *
         worldmodel::PoseOf(sim.truth().FindObject(id)->shape).translation();
}

TEST(ArmStepsOfTest, GripperClosesWhereHoldingStartsAndOpensWhereItStops) {
  pm::ArmMotion pick, place;
  const worldmodel::ArmJoints q{};
  pick.segments = {{"move", {q}, false}, {"approach", {q}, false}, {"lift", {q}, true}};
  place.segments = {{"move", {q}, true}, {"approach", {q}, true}, {"retreat", {q}, false}};
  auto kinds = [](const std::vector<drivers::ArmStep>& steps) {
    std::string s;
    for (const auto& st : steps) s += (s.empty() ? "" : " ") + st.name;
    return s;
  };
  // The gripper opens where the approach starts: the move runs with it as it is (as planned).
  EXPECT_EQ(kinds(ArmStepsOf(pick, true)), "move open approach grasp lift");
  EXPECT_EQ(kinds(ArmStepsOf(pick, false)), "move approach grasp lift");
  EXPECT_EQ(kinds(ArmStepsOf(place, true)), "move approach release retreat");
  const auto steps = ArmStepsOf(pick, true);
  EXPECT_EQ(steps[1].kind, drivers::ArmStep::Kind::kOpenGripper);
  EXPECT_EQ(steps[3].kind, drivers::ArmStep::Kind::kCloseGripper);
  EXPECT_EQ(steps[4].kind, drivers::ArmStep::Kind::kPath);
  // With a departure first, still after the move.
  pm::ArmMotion departing = pick;
  departing.segments.insert(departing.segments.begin(), {"depart", {q}, false});
  EXPECT_EQ(kinds(ArmStepsOf(departing, true)), "depart move open approach grasp lift");
}

// The closed loop on the swap scene with primitives of its own (motions planned here with the
// motion planner on the perceived world, as the domain's suggestors would): scan, look, pick the
// box, park it, look again. Checked against the simulator's truth.
TEST(PrimitiveRunnerTest, PicksAndParksTheBoxKeepingItsIdAndTheTruthAgrees) {
  const worldmodel::Scene scene = Swap();
  drivers::sim::SimulatedRobot sim(scene, Fast(), 1);
  PrimitiveRunner runner(sim);
  const auto regions = worldmodel::RegionsInBase(scene);
  worldmodel::WorldModel world = runner.Start();
  ASSERT_NE(world.FindObject("thing0"), nullptr);
  ASSERT_NE(world.FindObject("thing1"), nullptr);
  EXPECT_TRUE(world.FindObject("thing0")->cylinder.has_value());  // the soup can

  auto r = runner.Execute(Make(pp::kScanPrimitive, {}), &world);
  EXPECT_TRUE(r.success) << r.message;
  EXPECT_GT(world.collision_map.laser_cell_count(), 0u);
  const double pan0 = runner.head_pan();
  r = runner.Execute(Make(pp::kLookPrimitive, {"thing1"}), &world);
  EXPECT_TRUE(r.success) << r.message;
  EXPECT_NE(runner.head_pan(), pan0);
  ASSERT_NE(world.FindObject("thing1"), nullptr);
  const worldmodel::ObjectModel box = *world.FindObject("thing1");

  // Pick.
  pm::ArmMotion pick;
  {
    const pm::PickPlacePlanner planner(world);
    pick = planner.PlanPick(runner.arm(), "thing1");
  }
  ASSERT_EQ(pick.status, pm::MotionStatus::kSolved) << pick.reason;
  r = runner.Execute(
      WithMotion(Make(pp::kPickPrimitive, {"thing1"}), pp::kPickMotionSuggestor, pick), &world);
  EXPECT_TRUE(r.success) << r.message;
  ASSERT_TRUE(runner.arm().held.has_value());
  EXPECT_EQ(runner.arm().held->id, "thing1");
  ASSERT_TRUE(sim.held().has_value());
  EXPECT_EQ(*sim.held(), "thing1");  // the true box (the scene calls it thing1 too)
  EXPECT_EQ(world.FindObject("thing1"), nullptr) << "the held box is cut from the clouds";
  ASSERT_NE(world.FindObject("thing0"), nullptr);
  for (const auto& c : runner.records().back().contacts) EXPECT_EQ(c.hit, "thing1") << c.part;
  EXPECT_EQ(runner.arm().q, sim.truth().robot.right_arm);

  // Place in park_a.
  pm::ArmMotion place;
  {
    const pm::PickPlacePlanner planner(world);
    const auto targets = planner.SuggestPlacements(box, RegionNamed(regions, "park_a"));
    ASSERT_FALSE(targets.empty());
    place = planner.PlanPlace(runner.arm(), targets, "table");
  }
  ASSERT_EQ(place.status, pm::MotionStatus::kSolved) << place.reason;
  r = runner.Execute(
      WithMotion(Make(pp::kPlacePrimitive, {"thing1", "park_a"}), pp::kPlaceMotionSuggestor, place),
      &world);
  EXPECT_TRUE(r.success) << r.message;
  EXPECT_FALSE(runner.arm().held.has_value());
  EXPECT_FALSE(sim.held().has_value());
  for (const auto& c : runner.records().back().contacts) EXPECT_EQ(c.hit, "thing1") << c.part;
  // The truth: the box stands within the settle error (and the grasp's perception error) of the
  // planned placement, inside park_a.
  const Eigen::Vector3d planned = place.X_base_object_placed.translation();
  const Eigen::Vector3d truth = TrueCentreInBase(sim, "thing1");
  EXPECT_LT((truth.head<2>() - planned.head<2>()).norm(), 0.02);
  EXPECT_TRUE(RegionNamed(regions, "park_a").box.Contains(truth));
  // The box parked right of the cabinet does not pull the cabinet's right wall to it.
  ASSERT_TRUE(world.cabinet.has_value());
  for (const auto& part : world.cabinet->parts) {
    if (part.id != "cabinet_right") continue;
    for (const auto& solid : worldmodel::CabinetSolids(*scene.cabinet)) {
      if (solid.id != "cabinet_right") continue;
      const Eigen::Vector3d true_centre = worldmodel::BaseLinkPose(scene.robot).inverse() *
                                          worldmodel::PoseOf(solid.shape).translation();
      EXPECT_NEAR(part.box.center().y(), true_centre.y(), 0.015);
    }
  }
  // Out of the camera's view now, it is believed where it was set down.
  ASSERT_NE(world.FindObject("thing1"), nullptr);
  EXPECT_LT((world.FindObject("thing1")->box.center() - planned).norm(), 1e-9);
  EXPECT_EQ(world.objects.size(), 2u);
  // Not seen since it was set down, it is grown by the settle margin in the collision map (not
  // in the world model): a point 5 mm outside the believed box is in it.
  const auto just_outside = [&](const worldmodel::ObjectModel& o) {
    return o.box.pose() * Eigen::Vector3d(o.box.half_extents().x() + 0.005, 0, 0);
  };
  const Eigen::Vector3d outside = just_outside(*world.FindObject("thing1"));
  const auto grown = world.collision_map.CheckPoint(outside);
  ASSERT_TRUE(grown.has_value());
  EXPECT_EQ(grown->object_id, "thing1");
  // A look finds it: perceived anew, it keeps its id, where it truly is.
  r = runner.Execute(Make(pp::kLookPrimitive, {"thing1"}), &world);
  EXPECT_TRUE(r.success) << r.message;
  const worldmodel::ObjectModel* seen = world.FindObject("thing1");
  ASSERT_NE(seen, nullptr);
  EXPECT_LT((seen->box.center().head<2>() - truth.head<2>()).norm(), 0.015);
  EXPECT_GT((seen->box.center() - planned).norm(), 1e-6);  // measured, not the belief
  // Seen again, its own size.
  const auto seen_hit = world.collision_map.CheckPoint(just_outside(*seen));
  EXPECT_TRUE(!seen_hit || seen_hit->object_id != "thing1");
  for (const auto& note : world.notes) {
    EXPECT_EQ(note.find("thing1 is out of view"), std::string::npos) << note;
  }
  // The can, out of view of this look, is remembered.
  EXPECT_NE(world.FindObject("thing0"), nullptr);
  EXPECT_EQ(world.FindObject("thing2"), nullptr);
  EXPECT_EQ(runner.records().size(), 5u);
  EXPECT_GT(runner.perception_time_s(), 0.0);
}

TEST(PrimitiveRunnerTest, ExpectedFailuresAreResultsAndMisuseThrows) {
  drivers::sim::SimulatedRobot sim(Swap(), Fast(), 1);
  PrimitiveRunner runner(sim);
  worldmodel::WorldModel world = runner.Start();
  auto r = runner.Execute(Make(pp::kLookPrimitive, {"thing9"}), &world);
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.message.find("thing9"), std::string::npos);
  EXPECT_NE(world.FindObject("thing0"), nullptr);  // the world is perceived anyway
  // Placing with an empty hand.
  pm::ArmMotion solved;
  solved.status = pm::MotionStatus::kSolved;
  r = runner.Execute(WithMotion(Make(pp::kPlacePrimitive, {"thing0", "loc_front"}),
                                pp::kPlaceMotionSuggestor, solved),
                     &world);
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.message.find("does not hold"), std::string::npos) << r.message;
  EXPECT_THROW(runner.Execute(Make("DancePrimitive", {}), &world), std::invalid_argument);
  EXPECT_THROW(runner.Execute(Make(pp::kPickPrimitive, {"thing0"}), &world),
               std::invalid_argument);  // no motion bound
}

// The safety gate (issue 7): the planner's own pick passes it; the same pick with its free-space
// move bent through the table (as the original robot's planner once answered) is refused, naming
// the table, and the robot does not move; the planner's pick then runs.
TEST(PrimitiveRunnerTest, TheGateRefusesAMoveThroughTheTableAndPassesThePlannersMove) {
  const worldmodel::Scene scene = Swap();
  drivers::sim::SimulatedRobot sim(scene, Fast(), 1);
  PrimitiveRunner runner(sim);
  worldmodel::WorldModel world = runner.Start();
  auto r = runner.Execute(Make(pp::kLookPrimitive, {"thing1"}), &world);
  ASSERT_TRUE(r.success) << r.message;
  const pm::PickPlaceParams params;
  pm::ArmMotion pick;
  {
    const pm::PickPlacePlanner planner(world, params);
    pick = planner.PlanPick(runner.arm(), "thing1");
  }
  ASSERT_EQ(pick.status, pm::MotionStatus::kSolved) << pick.reason;
  const std::set<std::string> movable = {"thing0", "thing1"};
  const double resolution = params.move.check_resolution_m;
  auto gate = std::make_unique<pm::CollisionChecker>(world.collision_map, params.checker);
  EXPECT_EQ(GateMotion(*gate, runner.arm(), pick, movable, resolution), std::nullopt);

  // A waypoint with the tool 2 cm inside the table top, right of the cabinet, put into the move.
  pm::ArmMotion bad = pick;
  ASSERT_FALSE(bad.segments.empty());
  ASSERT_EQ(bad.segments[0].name, "move");
  auto& move = bad.segments[0].path;
  ASSERT_GE(move.size(), 2u);
  Eigen::Isometry3d X_world_tool = Eigen::Isometry3d::Identity();
  X_world_tool.translation() = Eigen::Vector3d(0.70, -0.55, 0.73);
  const pm::RightArmIk ik;
  const auto q_in_table = ik.SolveNearest(
      runner.arm().torso_m, worldmodel::BaseLinkPose(scene.robot).inverse() * X_world_tool,
      move[move.size() / 2]);
  ASSERT_TRUE(q_in_table.has_value());
  {
    pm::RobotState at = runner.arm();
    at.q = *q_in_table;
    bool in_table = false;
    for (const auto& c : gate->Contacts(at)) in_table = in_table || c.hit.object_id == "table";
    ASSERT_TRUE(in_table) << "the bent waypoint should put the gripper in the table";
  }
  move.insert(move.begin() + static_cast<long>(move.size() / 2) + 1, *q_in_table);
  // The fixed solids the bent move passes through first: the cabinet's right wall on its way
  // to the table, or the table.
  auto names_fixed = [](const std::string& s) {
    return s.find("table") != std::string::npos || s.find("cabinet") != std::string::npos;
  };
  const auto verdict = GateMotion(*gate, runner.arm(), bad, movable, resolution);
  ASSERT_TRUE(verdict.has_value());
  EXPECT_NE(verdict->find("planned path collides with"), std::string::npos) << *verdict;
  EXPECT_TRUE(names_fixed(*verdict)) << *verdict;
  EXPECT_NE(verdict->find("move"), std::string::npos) << *verdict;

  // In the runner: the planner's answer corrupted on its way to the robot, caught by the gate.
  const worldmodel::ArmJoints arm_before = sim.truth().robot.right_arm;
  runner.SetMotionFault([&](const Primitive&, pm::ArmMotion* m) {
    *m = bad;
    return true;
  });
  r = runner.Execute(
      WithMotion(Make(pp::kPickPrimitive, {"thing1"}), pp::kPickMotionSuggestor, pick), &world,
      gate.get());
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.message.find("safety gate refused"), std::string::npos) << r.message;
  EXPECT_TRUE(names_fixed(r.message)) << r.message;
  EXPECT_TRUE(runner.records().back().gate_rejected);
  EXPECT_TRUE(runner.records().back().motion_corrupted);
  EXPECT_TRUE(runner.records().back().contacts.empty());
  EXPECT_EQ(sim.truth().robot.right_arm, arm_before);  // nothing moved
  EXPECT_FALSE(runner.arm().held.has_value());

  // The planner's own pick, through a gate on the new world model, runs and grasps the box.
  runner.SetMotionFault(nullptr);
  gate = std::make_unique<pm::CollisionChecker>(world.collision_map, params.checker);
  r = runner.Execute(
      WithMotion(Make(pp::kPickPrimitive, {"thing1"}), pp::kPickMotionSuggestor, pick), &world,
      gate.get());
  EXPECT_TRUE(r.success) << r.message;
  EXPECT_FALSE(runner.records().back().gate_rejected);
  ASSERT_TRUE(sim.held().has_value());
  EXPECT_EQ(*sim.held(), "thing1");
}

// Faults the robot reports: a grasp that slips fails the pick with the reason, the runner holds
// nothing and perception finds the dropped box; an arm that stops fails the primitive, the arm
// read from the joints; a missing laser sweep is noted and the previous one kept.
TEST(PrimitiveRunnerTest, SlipsStopsAndMissingSweepsAreFailuresWithReasonsOrNotes) {
  const worldmodel::Scene scene = Swap();
  drivers::sim::SimulatedRobotParams p = Fast();
  p.faults.slip_on_grasp = 1;
  p.faults.slip_fraction = 0.5;
  p.faults.missing_sweep = 2;  // the Scan primitive's (the start scan is the first)
  drivers::sim::SimulatedRobot sim(scene, p, 1);
  PrimitiveRunner runner(sim);
  worldmodel::WorldModel world = runner.Start();
  auto r = runner.Execute(Make(pp::kScanPrimitive, {}), &world);
  EXPECT_TRUE(r.success) << r.message;
  EXPECT_NE(r.message.find("did not arrive"), std::string::npos) << r.message;
  ASSERT_EQ(runner.records().back().notes.size(), 1u);
  EXPECT_GT(world.collision_map.laser_cell_count(), 0u);  // the previous sweep kept
  r = runner.Execute(Make(pp::kLookPrimitive, {"thing1"}), &world);
  ASSERT_TRUE(r.success) << r.message;
  const Eigen::Vector3d box_before = world.FindObject("thing1")->box.center();
  pm::ArmMotion pick;
  {
    const pm::PickPlacePlanner planner(world);
    pick = planner.PlanPick(runner.arm(), "thing1");
  }
  ASSERT_EQ(pick.status, pm::MotionStatus::kSolved) << pick.reason;
  r = runner.Execute(
      WithMotion(Make(pp::kPickPrimitive, {"thing1"}), pp::kPickMotionSuggestor, pick), &world);
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.message.find("slipped"), std::string::npos) << r.message;
  EXPECT_FALSE(runner.arm().held.has_value());
  EXPECT_FALSE(sim.held().has_value());
  EXPECT_LT(runner.arm().gripper_opening_m, 1e-3);  // read from the joints: closed on nothing
  // The box is perceived again where it fell (the lift carried it some centimetres back first),
  // under its own id.
  const worldmodel::ObjectModel* box = world.FindObject("thing1");
  ASSERT_NE(box, nullptr);
  EXPECT_LT((box->box.center().head<2>() - box_before.head<2>()).norm(),
            PrimitiveRunnerParams{}.tracker.slipped_match_distance_m);
  EXPECT_LT((box->box.center().head<2>() - TrueCentreInBase(sim, "thing1").head<2>()).norm(),
            0.015);
  ASSERT_EQ(sim.fired_faults().size(), 2u);
}

// The sweep after a pick does not arrive, so the last one is kept, and it still shows the box
// where it stood. Those returns are dropped from it: as laser cells they would be a phantom box
// in the arm's way until the next sweep. The rest of the sweep stays.
TEST(PrimitiveRunnerTest, AKeptSweepLosesTheReturnsOfAnObjectThatHasMovedSince) {
  const auto laser_cells_at = [](const worldmodel::WorldModel& w,
                                 const worldmodel::OrientedBox& b) {
    int n = 0;
    for (const auto& c : w.collision_map.LaserCellCentres()) n += b.Contains(c, 0.02) ? 1 : 0;
    return n;
  };
  for (const bool drop : {true, false}) {
    drivers::sim::SimulatedRobotParams p = Fast();
    p.faults.missing_sweep = 3;  // Start's and the Scan's arrive; the pick's does not
    drivers::sim::SimulatedRobot sim(Swap(), p, 1);
    PrimitiveRunnerParams params;
    params.drop_moved_from_kept_sweep = drop;
    PrimitiveRunner runner(sim, params);
    worldmodel::WorldModel world = runner.Start();
    ASSERT_TRUE(runner.Execute(Make(pp::kScanPrimitive, {}), &world).success);
    ASSERT_TRUE(runner.Execute(Make(pp::kLookPrimitive, {"thing1"}), &world).success);
    const worldmodel::OrientedBox box = world.FindObject("thing1")->box;
    EXPECT_EQ(laser_cells_at(world, box), 0);  // a known object's own returns are not cells
    pm::ArmMotion pick;
    {
      const pm::PickPlacePlanner planner(world);
      pick = planner.PlanPick(runner.arm(), "thing1");
    }
    ASSERT_EQ(pick.status, pm::MotionStatus::kSolved) << pick.reason;
    const auto r = runner.Execute(
        WithMotion(Make(pp::kPickPrimitive, {"thing1"}), pp::kPickMotionSuggestor, pick), &world);
    ASSERT_TRUE(r.success) << r.message;
    ASSERT_EQ(sim.fired_faults().size(), 1u);
    EXPECT_GT(world.collision_map.laser_cell_count(), 1000u);  // the kept sweep
    const bool noted = std::any_of(world.notes.begin(), world.notes.end(), [](const auto& n) {
      return n.find("the kept laser sweep still showed thing1") != std::string::npos;
    });
    if (drop) {
      EXPECT_EQ(laser_cells_at(world, box), 0);
      EXPECT_TRUE(noted);
      // A look (no sweep) keeps them out: perception's own copy of the sweep still has them.
      ASSERT_TRUE(runner.Execute(Make(pp::kLookPrimitive, {"thing0"}), &world).success);
      EXPECT_EQ(laser_cells_at(world, box), 0);
    } else {
      EXPECT_GT(laser_cells_at(world, box), 5) << "the phantom the rule removes";
      EXPECT_FALSE(noted);
    }
  }
}

// The simulated robot, but the stereo points inside `hide` (base_link) are flattened onto the
// table in the next `frames` stereo frames: an object in view that perception misses for a while.
class HidingRobot : public drivers::Robot {
 public:
  explicit HidingRobot(drivers::sim::SimulatedRobot& sim) : sim_(sim) {}
  pipeline::SensorFrame Scan() override { return Hide(sim_.Scan()); }
  pipeline::SensorFrame LookAt(const Eigen::Vector3d& p) override { return Hide(sim_.LookAt(p)); }
  drivers::ArmResult RunArm(const std::vector<drivers::ArmStep>& steps) override {
    drivers::ArmResult r = sim_.RunArm(steps);
    r.frame = Hide(std::move(r.frame));
    return r;
  }
  pipeline::SensorFrame Sense() override { return Hide(sim_.Sense()); }
  pipeline::JointState Joints() const override { return sim_.Joints(); }

  std::optional<worldmodel::OrientedBox> hide;
  int frames = 0;

 private:
  pipeline::SensorFrame Hide(pipeline::SensorFrame f) {
    if (hide && frames > 0) {
      --frames;
      // Flattened onto the table top under it: the camera sees table there, not a hole.
      const double bottom = hide->center().z() - hide->half_extents().z();
      const Eigen::Isometry3d X_sensor_base = f.stereo.X_base_sensor.inverse();
      for (std::size_t i = 0; i < f.stereo.size(); ++i) {
        Eigen::Vector3d p = f.stereo.PointInBase(i);
        if (!p.allFinite() || !hide->Contains(p, 0.01)) continue;
        p.z() = bottom;
        f.stereo.points[i] = (X_sensor_base * p).cast<float>();
      }
    }
    return f;
  }
  drivers::sim::SimulatedRobot& sim_;
};

// The can is in view but not seen for one frame: it is dropped ("not seen where it was believed
// to be"); seen again, it takes its own id back instead of a new one (the goal names it).
TEST(PrimitiveRunnerTest, AnObjectMissedForAFrameTakesItsIdBackWhenSeenAgain) {
  drivers::sim::SimulatedRobot sim(Swap(), Fast(), 1);
  HidingRobot robot(sim);
  PrimitiveRunner runner(robot);
  worldmodel::WorldModel world = runner.Start();
  const worldmodel::ObjectModel* can = world.FindObject("thing0");
  ASSERT_NE(can, nullptr);
  const worldmodel::OrientedBox where = can->box;
  robot.hide = where;
  robot.frames = 1;
  auto r = runner.Execute(Make(pp::kLookPrimitive, {"thing1"}), &world);
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_EQ(world.FindObject("thing0"), nullptr);
  const auto& notes = world.notes;
  EXPECT_TRUE(std::any_of(notes.begin(), notes.end(), [](const std::string& n) {
    return n.find("thing0 was not seen where it was believed to be") != std::string::npos;
  }));
  r = runner.Execute(Make(pp::kLookPrimitive, {"thing1"}), &world);
  ASSERT_TRUE(r.success) << r.message;
  const worldmodel::ObjectModel* again = world.FindObject("thing0");
  ASSERT_NE(again, nullptr) << "seen again under its own id";
  EXPECT_LT((again->box.center() - where.center()).norm(), 0.01);
  EXPECT_EQ(world.objects.size(), 2u);
  for (const auto& o : world.objects) EXPECT_TRUE(o.id == "thing0" || o.id == "thing1") << o.id;
}

// A box set down in the cabinet beside loc_front that the frames after the place do not see (as
// one at the edge of a view with too little table around it) is
// remembered where it was set down, with a note, through a look at the can that has the spot in
// view; a look at the box itself that does not see it either loses it.
TEST(PrimitiveRunnerTest, ASetDownObjectUnseenIsRememberedUntilALookAtIt) {
  const worldmodel::Scene scene = Swap();
  drivers::sim::SimulatedRobot sim(scene, Fast(), 1);
  HidingRobot robot(sim);
  PrimitiveRunner runner(robot);
  const auto regions = worldmodel::RegionsInBase(scene);
  worldmodel::WorldModel world = runner.Start();
  ASSERT_TRUE(runner.Execute(Make(pp::kLookPrimitive, {"thing1"}), &world).success);
  const worldmodel::ObjectModel box = *world.FindObject("thing1");
  pm::ArmMotion pick;
  {
    const pm::PickPlacePlanner planner(world);
    pick = planner.PlanPick(runner.arm(), "thing1");
  }
  ASSERT_EQ(pick.status, pm::MotionStatus::kSolved) << pick.reason;
  ASSERT_TRUE(
      runner
          .Execute(WithMotion(Make(pp::kPickPrimitive, {"thing1"}), pp::kPickMotionSuggestor, pick),
                   &world)
          .success);
  pm::ArmMotion place;
  {
    const pm::PickPlacePlanner planner(world);
    worldmodel::Region beside = RegionNamed(regions, "loc_front");
    Eigen::Isometry3d X = beside.box.pose();
    X.translation().y() -= 0.13;
    beside.box = worldmodel::OrientedBox(X, beside.box.half_extents());
    place = planner.PlanPlace(runner.arm(), planner.SuggestPlacements(box, beside), "table");
  }
  ASSERT_EQ(place.status, pm::MotionStatus::kSolved) << place.reason;
  robot.hide = worldmodel::OrientedBox(place.X_base_object_placed,
                                       box.box.half_extents() + Eigen::Vector3d::Constant(0.03));
  robot.frames = 3;  // the place's frame, the look at the can, the look at the box
  auto r = runner.Execute(
      WithMotion(Make(pp::kPlacePrimitive, {"thing1", "beside"}), pp::kPlaceMotionSuggestor, place),
      &world);
  ASSERT_TRUE(r.success) << r.message;
  const auto noted = [&](const std::string& what) {
    return std::any_of(world.notes.begin(), world.notes.end(),
                       [&](const std::string& n) { return n.find(what) != std::string::npos; });
  };
  const auto remembered = [&] {
    const worldmodel::ObjectModel* b = world.FindObject("thing1");
    return b != nullptr &&
           (b->box.center() - place.X_base_object_placed.translation()).norm() < 0.01;
  };
  const std::string note =
      "thing1 is not seen where it was set down, in a frame that did not look at it";
  EXPECT_TRUE(remembered());
  ASSERT_TRUE(runner.Execute(Make(pp::kLookPrimitive, {"thing0"}), &world).success);
  EXPECT_TRUE(remembered());
  EXPECT_TRUE(noted(note));
  r = runner.Execute(Make(pp::kLookPrimitive, {"thing1"}), &world);
  EXPECT_EQ(world.FindObject("thing1"), nullptr) << "a look at it decides";
  EXPECT_EQ(runner.lost().count("thing1"), 1u);
  EXPECT_TRUE(noted("thing1 was not seen where it was believed to be"));
}

// A box that slips is believed where it was picked for the frame taken with the arm over it; a
// look that then sees the place and not the box (here the camera is kept from seeing it where it
// fell) loses it, with a note that says so, and the runner reports it lost.
TEST(PrimitiveRunnerTest, ASlippedObjectNotSeenAfterwardsIsLostWithTheReason) {
  drivers::sim::SimulatedRobotParams p = Fast();
  p.faults.slip_on_grasp = 1;
  p.faults.slip_fraction = 0.5;
  drivers::sim::SimulatedRobot sim(Swap(), p, 1);
  HidingRobot robot(sim);
  PrimitiveRunner runner(robot);
  worldmodel::WorldModel world = runner.Start();
  ASSERT_TRUE(runner.Execute(Make(pp::kLookPrimitive, {"thing1"}), &world).success);
  const worldmodel::OrientedBox box = world.FindObject("thing1")->box;
  pm::ArmMotion pick;
  {
    const pm::PickPlacePlanner planner(world);
    pick = planner.PlanPick(runner.arm(), "thing1");
  }
  ASSERT_EQ(pick.status, pm::MotionStatus::kSolved) << pick.reason;
  // The lift carries the box back towards the robot before it drops: hide the strip in front of
  // where it stood (not the can behind it).
  Eigen::Isometry3d X = box.pose();
  X.translation().x() -= 0.06;
  robot.hide = worldmodel::OrientedBox(X, Eigen::Vector3d(0.09, 0.09, box.half_extents().z()));
  robot.frames = 100;
  auto r = runner.Execute(
      WithMotion(Make(pp::kPickPrimitive, {"thing1"}), pp::kPickMotionSuggestor, pick), &world);
  ASSERT_FALSE(r.success);
  ASSERT_NE(r.message.find("slipped"), std::string::npos) << r.message;
  ASSERT_NE(world.FindObject("thing1"), nullptr) << "believed where it was picked";
  EXPECT_TRUE(runner.lost().empty());
  r = runner.Execute(Make(pp::kLookPrimitive, {"thing1"}), &world);
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_EQ(world.FindObject("thing1"), nullptr);
  ASSERT_EQ(runner.lost().count("thing1"), 1u);
  EXPECT_NE(runner.lost().at("thing1").find("slipped from the gripper"), std::string::npos);
  EXPECT_NE(runner.lost().at("thing1").find("lost"), std::string::npos);
  EXPECT_NE(world.FindObject("thing0"), nullptr);  // the can is still known
}

TEST(PrimitiveRunnerTest, AnArmThatStopsFailsThePrimitiveAndTheArmIsReadFromTheJoints) {
  const worldmodel::Scene scene = Swap();
  drivers::sim::SimulatedRobotParams p = Fast();
  p.faults.stop_on_path_step = 1;  // the pick's move
  p.faults.stop_fraction = 0.5;
  drivers::sim::SimulatedRobot sim(scene, p, 1);
  PrimitiveRunner runner(sim);
  worldmodel::WorldModel world = runner.Start();
  auto r = runner.Execute(Make(pp::kLookPrimitive, {"thing1"}), &world);
  ASSERT_TRUE(r.success) << r.message;
  pm::ArmMotion pick;
  {
    const pm::PickPlacePlanner planner(world);
    pick = planner.PlanPick(runner.arm(), "thing1");
  }
  ASSERT_EQ(pick.status, pm::MotionStatus::kSolved) << pick.reason;
  r = runner.Execute(
      WithMotion(Make(pp::kPickPrimitive, {"thing1"}), pp::kPickMotionSuggestor, pick), &world);
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.message.find("stopped"), std::string::npos) << r.message;
  EXPECT_EQ(runner.records().back().arm_status, drivers::ArmStatus::kStopped);
  EXPECT_EQ(runner.arm().q, sim.truth().robot.right_arm);
  EXPECT_NE(runner.arm().q, pick.segments[0].path.back());
  EXPECT_FALSE(runner.arm().held.has_value());
  EXPECT_NE(world.FindObject("thing1"), nullptr);
}

}  // namespace
}  // namespace pickplace::executive
