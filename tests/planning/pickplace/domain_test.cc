// The nine operators of docs/architecture.md, "The planner and the domain", row by row: results,
// side effects, primitives, suggestors and preconditions at each level (Pick's are not cumulative),
// Clear only when not true and with the occluders of the current world, Ungrasp only while holding;
// and the goal order switch on the top-level plan.
#include "planning/pickplace/domain.h"

#include <algorithm>

#include <gtest/gtest.h>

#include "planning/hpn/search.h"
#include "planning/pickplace/goal_parser.h"
#include "planning/pickplace/parking.h"
#include "tests/planning/pickplace/swap_world.h"

namespace pickplace::planning::pickplace {
namespace {

using testing::HoldingAtLiftEnd;
using testing::MakeWorld;
using testing::SwapScene;

std::vector<hpn::Operator> Achievers(const hpn::Domain& domain, const std::string& schema,
                                     const hpn::Fluent& fluent, const hpn::Goal& goal,
                                     const hpn::World& world) {
  for (const auto& s : domain.schemas) {
    if (s.name == schema) return s.achievers(fluent, goal, world);
  }
  ADD_FAILURE() << "no schema " << schema;
  return {};
}

std::vector<std::string> Names(const std::vector<hpn::Fluent>& fluents) {
  std::vector<std::string> out;
  for (const auto& f : fluents) out.push_back(f.Name());
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::string> Pre(const hpn::Operator& op, const hpn::World& world, int level,
                             const hpn::Bindings& bindings = {}) {
  const hpn::Goal goal;
  return Names(op.preconditions ? op.preconditions(hpn::LevelQuery{world, goal, level, bindings})
                                : std::vector<hpn::Fluent>{});
}

std::vector<std::string> S(std::vector<std::string> v) {
  std::sort(v.begin(), v.end());
  return v;
}

TEST(OperatorsTest, ScanLookAtConfirmPositionPlaceK) {
  const auto w = MakeWorld(SwapScene());
  const hpn::Domain d = MakePickPlaceDomain();
  const hpn::Goal g;
  auto scan = Achievers(d, "Scan", ScannedTable(), g, *w);
  ASSERT_EQ(scan.size(), 1u);
  EXPECT_EQ(scan[0].primitive, kScanPrimitive);
  EXPECT_EQ(scan[0].max_level, 0);
  EXPECT_TRUE(Pre(scan[0], *w, 0).empty());
  for (const char* schema : {"LookAt", "ConfirmPosition"}) {
    const hpn::Fluent f =
        std::string(schema) == "LookAt" ? LookingAt("thing0") : LookedAt("thing0");
    auto op = Achievers(d, schema, f, g, *w);
    ASSERT_EQ(op.size(), 1u) << schema;
    EXPECT_EQ(op[0].Key(), std::string(schema) + "(thing0)");
    EXPECT_EQ(op[0].primitive, kLookPrimitive);
    EXPECT_EQ(Pre(op[0], *w, 0), S({"ScannedTable"}));
    EXPECT_TRUE(op[0].side_effects.empty());
  }
  auto placek = Achievers(d, "PlaceK", KIn("thing1", "loc_back"), g, *w);
  ASSERT_EQ(placek.size(), 1u);
  EXPECT_TRUE(placek[0].primitive.empty()) << "abstract";
  EXPECT_EQ(Pre(placek[0], *w, 0), S({"In(thing1, loc_back)", "LookedAt(thing1)"}));
  // Schemas answer only for their own fluents.
  EXPECT_TRUE(Achievers(d, "Scan", LookedAt("thing0"), g, *w).empty());
  EXPECT_TRUE(Achievers(d, "PlaceK", In("thing1", "loc_back"), g, *w).empty());
}

TEST(OperatorsTest, PlaceByLevel) {
  const auto scene = SwapScene();
  const auto w = MakeWorld(scene);
  const hpn::Domain d = MakePickPlaceDomain();
  // Regressed from a goal that also wants the box in park_a and the can looked at.
  const hpn::Goal goal{In("thing1", "loc_back"), In("thing1", "park_a"), LookedAt("thing0")};
  auto ops = Achievers(d, "Place", In("thing1", "loc_back"), goal, *w);
  ASSERT_EQ(ops.size(), 1u);
  const hpn::Operator& place = ops[0];
  EXPECT_EQ(place.Key(), "Place(thing1, loc_back)");
  EXPECT_EQ(place.primitive, kPlacePrimitive);
  EXPECT_EQ(Names(place.side_effects), S({"Holding(Nothing)", "not LookedAt(thing1)"}));
  EXPECT_TRUE(place.clobbers(LookingAt("thing0")));
  EXPECT_TRUE(place.clobbers(In("thing1", "park_a"))) << "the box leaves wherever it was";
  EXPECT_FALSE(place.clobbers(LookedAt("thing0")));
  ASSERT_EQ(place.suggestors.size(), 1u);
  EXPECT_EQ(place.suggestors[0].name, kPlaceMotionSuggestor);
  EXPECT_EQ(place.suggestors[0].from_level, 3);
  EXPECT_EQ(Pre(place, *w, 0), S({"ScannedTable"}));
  EXPECT_EQ(Pre(place, *w, 1), S({"ScannedTable", "ClearX(loc_back, {thing1})"}));
  // Into a goal region: held in a grasp the box can be set down there from.
  EXPECT_EQ(Pre(place, *w, 2),
            S({"ScannedTable", "ClearX(loc_back, {thing1})", "HoldingFor(thing1, loc_back)"}));

  // Levels 3 and 4 with a real place motion: hold the box (picked), place it in park_a.
  const motion::ArmMotion pick = w->planner().PlanPick(w->robot().arm, "thing1");
  ASSERT_EQ(pick.status, motion::MotionStatus::kSolved) << pick.reason;
  const auto holding = MakeWorld(scene, {}, HoldingAtLiftEnd(*w, "thing1", pick));
  const motion::ArmMotion m =
      holding->planner().PlanPlace(holding->robot().arm,
                                   holding->planner().SuggestPlacements(
                                       *HeldObjectModel(*holding), *holding->FindRegion("park_a")),
                                   "table");
  ASSERT_EQ(m.status, motion::MotionStatus::kSolved) << m.reason;
  hpn::Bindings b;
  b.Add(kPlaceMotionSuggestor, hpn::Candidate{"m", 0.0, m});
  const std::string id = PlaceMotionVolume(*holding, m)->id;
  EXPECT_EQ(Pre(place, *holding, 3, b),
            S({"ScannedTable", "ClearX(loc_back, {thing1})", "HoldingFor(thing1, loc_back)",
               "ClearX(" + id + ", {thing1})"}));
  EXPECT_EQ(Pre(place, *holding, 4, b),
            S({"ScannedTable", "ClearX(loc_back, {thing1})", "HoldingFor(thing1, loc_back)",
               "ClearX(" + id + ", {thing1})", "ArmAtStartOf(" + id + ")"}));
}

// Into a goal region Place asks for HoldingFor (a grasp the object can be set down there from),
// into another region for Holding; with regrasp_for_place off, always for Holding.
TEST(OperatorsTest, PlaceIntoAGoalRegionAsksForAGraspThatFitsIt) {
  const auto w = MakeWorld(SwapScene());
  const hpn::Goal goal{In("thing1", "loc_back")};
  const auto level2 = [&](const DomainParams& params, const char* region) {
    const hpn::Domain d = MakePickPlaceDomain(params);
    auto ops = Achievers(d, "Place", In("thing1", region), goal, *w);
    EXPECT_EQ(ops.size(), 1u);
    return ops.empty() ? std::vector<std::string>{} : Pre(ops[0], *w, 2);
  };
  EXPECT_EQ(level2({}, "loc_back"),
            S({"ScannedTable", "ClearX(loc_back, {thing1})", "HoldingFor(thing1, loc_back)"}));
  EXPECT_EQ(level2({}, "park_a"),
            S({"ScannedTable", "ClearX(park_a, {thing1})", "Holding(thing1)"}));
  DomainParams off;
  off.regrasp_for_place = false;
  EXPECT_EQ(level2(off, "loc_back"),
            S({"ScannedTable", "ClearX(loc_back, {thing1})", "Holding(thing1)"}));
}

// The zones a parking space stays clear of: those the goal names, and every goal region of the
// world besides (parking_avoids_goal_regions), each once.
TEST(OperatorsTest, ProtectedZonesAreTheGoalsAndTheWorldsGoalRegions) {
  const auto w = MakeWorld(SwapScene());
  const hpn::Goal goal{In("thing1", "park_a"), hpn::Not(Overlaps("thing0", "loc_back"))};
  const auto names = [&](const DomainParams& params) {
    std::vector<std::string> out;
    for (const Zone& z : ProtectedZones(goal, *w, params)) out.push_back(z.name());
    return out;
  };
  EXPECT_EQ(names({}), (std::vector<std::string>{"park_a", "loc_back", "loc_front"}));
  DomainParams goal_only;
  goal_only.parking_avoids_goal_regions = false;
  EXPECT_EQ(names(goal_only), (std::vector<std::string>{"park_a", "loc_back"}));
}

// An arm stopped part-way through a move leaves the held box tilted in the hand: it is still set
// down standing up. Placements (and parking spots for it) are upright, and a place motion to them
// exists; the tilted box itself fits no placement.
TEST(OperatorsTest, AHeldObjectTiltedInTheHandIsSetDownUpright) {
  auto scene = SwapScene();
  const auto w = MakeWorld(scene);
  const motion::ArmMotion pick = w->planner().PlanPick(w->robot().arm, "thing1");
  ASSERT_EQ(pick.status, motion::MotionStatus::kSolved) << pick.reason;
  RobotKnowledge r = HoldingAtLiftEnd(*w, "thing1", pick);
  r.arm.q[5] -= 0.6;  // the wrist flexed: the box tilts
  const auto holding = MakeWorld(scene, {}, r);
  const worldmodel::ObjectModel held = *HeldObjectModel(*holding);
  const double tilt = std::acos(motion::ObjectPose(held).linear()(2, 2));
  ASSERT_GT(tilt, 0.15);
  EXPECT_NEAR(motion::UprightObjectPose(held).linear()(2, 2), 1.0, 1e-12);
  const worldmodel::Region& park = *holding->FindRegion("park_a");
  const auto targets = holding->planner().SuggestPlacements(held, park);
  ASSERT_FALSE(targets.empty());
  for (const auto& X : targets) EXPECT_NEAR(X.linear()(2, 2), 1.0, 1e-9);
  // Standing on the table: its bottom at the table top.
  const double bottom = targets.front().translation().z() - held.box.half_extents().z();
  EXPECT_NEAR(bottom, holding->model().table->height_m, 0.01);
  const motion::ArmMotion m = holding->planner().PlanPlace(holding->robot().arm, targets, "table");
  EXPECT_EQ(m.status, motion::MotionStatus::kSolved) << m.reason;
  // A parking spot for it too (its held grasp reaches a spot where it stands upright).
  const auto spots =
      SuggestParkingSpaces(*holding, held, {Zone::Named("loc_back"), Zone::Named("loc_front")},
                           ParkingParams{}, std::nullopt);
  EXPECT_FALSE(spots.empty());
}

// The fingers still around the box they let go of (a place's retreat cut short): the next motion
// starts with its own "depart" segment, from where the arm is along the retreat line to where the
// arm is clear, and its move starts there (the robot's contacts then name the departure).
TEST(OperatorsTest, AMotionFromFingersAroundAnObjectStartsWithADeparture) {
  const auto scene = SwapScene();
  const auto w = MakeWorld(scene);
  const motion::ArmMotion pick = w->planner().PlanPick(w->robot().arm, "thing1");
  ASSERT_EQ(pick.status, motion::MotionStatus::kSolved) << pick.reason;
  RobotKnowledge r = w->robot();
  r.arm.q = pick.segments[1].path.back();  // the end of the approach: fingers around the box
  r.arm.gripper_opening_m = worldmodel::kGripperMaxOpening;
  const auto at = MakeWorld(scene, {}, r);
  ASSERT_FALSE(at->planner().checker().Contacts(at->robot().arm, {}).empty());
  const hpn::Domain d = MakePickPlaceDomain();
  auto ops = Achievers(d, "Pick", Holding("thing1"), hpn::Goal{}, *at);
  ASSERT_EQ(ops.size(), 1u);
  hpn::CandidateStream grasps = ops[0].suggestors[0].suggest({*at, hpn::Goal{}, ops[0], {}});
  std::optional<motion::ArmMotion> m;
  while (!m) {
    const auto g = grasps();
    ASSERT_TRUE(g.has_value()) << "no pick motion from here";
    hpn::Bindings b;
    b.Add(kGraspSuggestor, *g);
    hpn::CandidateStream motions = ops[0].suggestors[1].suggest({*at, hpn::Goal{}, ops[0], b});
    if (const auto c = motions()) m = std::any_cast<motion::ArmMotion>(c->value);
  }
  ASSERT_GE(m->segments.size(), 2u);
  const motion::MotionSegment& depart = m->segments[0];
  EXPECT_EQ(depart.name, "depart");
  EXPECT_FALSE(depart.holding);
  ASSERT_GE(depart.path.size(), 2u);
  EXPECT_EQ(depart.path.front(), r.arm.q);
  EXPECT_EQ(m->segments[1].name, "move");
  EXPECT_EQ(m->segments[1].path.front(), depart.path.back());
  motion::RobotState clear = at->robot().arm;
  clear.q = depart.path.back();
  EXPECT_FALSE(at->planner().checker().InCollision(clear, {}));
}

TEST(OperatorsTest, PickLevelsAreNotCumulative) {
  const auto w = MakeWorld(SwapScene());
  const hpn::Domain d = MakePickPlaceDomain();
  auto ops = Achievers(d, "Pick", Holding("thing0"), hpn::Goal{}, *w);
  ASSERT_EQ(ops.size(), 1u);
  const hpn::Operator& pick = ops[0];
  EXPECT_EQ(pick.max_level, 4);
  EXPECT_EQ(pick.primitive, kPickPrimitive);
  ASSERT_EQ(pick.suggestors.size(), 2u);
  EXPECT_EQ(pick.suggestors[0].name, kGraspSuggestor);
  EXPECT_EQ(pick.suggestors[1].name, kPickMotionSuggestor);
  EXPECT_EQ(Pre(pick, *w, 0), S({"ScannedTable"}));
  EXPECT_EQ(Pre(pick, *w, 1), S({"ScannedTable", "Holding(Nothing)"}));
  EXPECT_EQ(Pre(pick, *w, 2), S({"ScannedTable", "Holding(Nothing)", "LookingAt(thing0)"}));
  const motion::ArmMotion m = w->planner().PlanPick(w->robot().arm, "thing0");
  ASSERT_EQ(m.status, motion::MotionStatus::kSolved) << m.reason;
  hpn::Bindings b;
  b.Add(kGraspSuggestor, hpn::Candidate{"g", 0.0, *m.grasp});
  b.Add(kPickMotionSuggestor, hpn::Candidate{"m", 0.0, m});
  const std::string id = PickMotionVolume(*w, "thing0", m)->id;
  // C3: C0 + ClearX(PickMotion, {X}) -- no Holding(Nothing), no LookingAt.
  EXPECT_EQ(Pre(pick, *w, 3, b), S({"ScannedTable", "ClearX(" + id + ", {thing0})"}));
  EXPECT_EQ(Pre(pick, *w, 4, b), S({"ScannedTable", "ClearX(" + id + ", {thing0})",
                                    "Holding(Nothing)", "ArmAtStartOf(" + id + ")"}));
  EXPECT_TRUE(Achievers(d, "Pick", Holding(kNothing), hpn::Goal{}, *w).empty());
  EXPECT_TRUE(Achievers(d, "Pick", Holding("thing9"), hpn::Goal{}, *w).empty());
}

// A pick whose goal asks for HoldingFor(X, R) is offered only when the place into R can follow
// it: into a region beyond the arm's reach, none is (while the same pick serves Holding(X)).
TEST(OperatorsTest, PickForARegionOnlyWhenThePlaceIntoItCanFollow) {
  auto scene = SwapScene();
  worldmodel::Region far{
      "far", worldmodel::RegionKind::kGoal,
      worldmodel::OrientedBox(Eigen::Isometry3d::Identity(), Eigen::Vector3d(0.05, 0.05, 0.045))};
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(1.38, -0.60, 0.795);  // the table's far corner, 1.4 m away
  far.box = worldmodel::OrientedBox(X, far.box.half_extents());
  scene.regions.push_back(far);
  // The can is out of the way: the back of the compartment is free for the box.
  scene.objects.erase(std::remove_if(scene.objects.begin(), scene.objects.end(),
                                     [](const auto& o) { return o.id == "thing0"; }),
                      scene.objects.end());
  const auto w = MakeWorld(scene);
  const auto check = std::make_shared<const HoldingForFluent::PlaceCheck>(
      [](const PickPlaceWorld&, const std::string&, const Zone&) { return true; });
  motion::Grasp grasp;
  const auto pick_motions = [&](bool checked, const hpn::Fluent& wanted) {
    DomainParams params;
    params.pick_checks_holding_for = checked;
    params.pick_via_parking = false;  // the plain Pick only (its variant is tested below)
    const hpn::Domain d = MakePickPlaceDomain(params);
    const hpn::Goal goal({wanted});
    auto ops = Achievers(d, "Pick", wanted, goal, *w);
    EXPECT_EQ(ops.size(), 1u);
    if (ops.empty()) return -1;
    hpn::Bindings b;
    b.Add(kGraspSuggestor, hpn::Candidate{"g", 0.0, grasp});
    hpn::CandidateStream stream = ops[0].suggestors[1].suggest({*w, goal, ops[0], b});
    int n = 0;
    while (stream()) ++n;
    return n;
  };
  // The box's grasps nearest straight ahead include one whose pick and place into the free back
  // both work (a steep one's place under the shelf has no approach).
  const hpn::Fluent for_back = HoldingFor("thing1", Zone::Named("loc_back"), check);
  bool found = false;
  for (const auto& g : motion::SuggestGrasps(*w->model().FindObject("thing1"), w->model())) {
    if (g.name.rfind("forward", 0) != 0) continue;
    grasp = g;
    if (pick_motions(true, for_back) == 1) {
      found = true;
      break;
    }
  }
  ASSERT_TRUE(found) << "picked from the front, the box fits the free back";
  const hpn::Fluent for_far = HoldingFor("thing1", Zone::Named("far"), check);
  EXPECT_EQ(pick_motions(true, for_far), 0);
  EXPECT_EQ(pick_motions(false, for_far), 1);
  EXPECT_EQ(pick_motions(true, Holding("thing1")), 1);
}

// HoldingFor(X, R) is also achieved by Pick(X, regrasp): the same pick, after X is set down at a
// parking spot (KIn of it) from which a forward grasp that fits R reaches it, never the spot X
// stands in. Holding(X) has the plain Pick only.
TEST(OperatorsTest, PickForARegionMayGoByWayOfAParkingSpot) {
  auto scene = SwapScene();
  // The can is out of the way: the back of the compartment is free for the box.
  scene.objects.erase(std::remove_if(scene.objects.begin(), scene.objects.end(),
                                     [](const auto& o) { return o.id == "thing0"; }),
                      scene.objects.end());
  const auto w = MakeWorld(scene);
  const hpn::Domain d = MakePickPlaceDomain();
  EXPECT_EQ(Achievers(d, "Pick", Holding("thing1"), hpn::Goal{}, *w).size(), 1u);
  const auto check = std::make_shared<const HoldingForFluent::PlaceCheck>(
      [](const PickPlaceWorld&, const std::string&, const Zone&) { return true; });
  const hpn::Fluent wanted = HoldingFor("thing1", Zone::Named("loc_back"), check);
  // The goal a Place into loc_back regresses to: the region clear but for the box.
  const hpn::Goal goal({wanted, ClearX("loc_back", {"thing1"}), ScannedTable()});
  auto ops = Achievers(d, "Pick", wanted, goal, *w);
  ASSERT_EQ(ops.size(), 2u);
  EXPECT_EQ(ops[0].args, std::vector<std::string>{"thing1"});
  const hpn::Operator& via = ops[1];
  EXPECT_EQ(via.name, "Pick");
  EXPECT_EQ(via.args, (std::vector<std::string>{"thing1", "regrasp"}));
  EXPECT_EQ(via.primitive, kPickPrimitive);
  EXPECT_EQ(via.primitive_args, std::vector<std::string>{"thing1"});
  ASSERT_EQ(via.suggestors.size(), 3u);
  EXPECT_EQ(via.suggestors[0].name, kParkingSuggestor);
  EXPECT_EQ(via.suggestors[0].from_level, 1);
  EXPECT_EQ(Pre(via, *w, 0), S({"ScannedTable"}));
  // The spots: on the table, none the box stands in now.
  const Eigen::Vector3d here = w->model().FindObject("thing1")->box.center();
  hpn::CandidateStream spots = via.suggestors[0].suggest({*w, goal, via, hpn::Bindings{}});
  int n = 0;
  while (auto c = spots()) {
    const auto& spot = std::any_cast<const worldmodel::Region&>(c->value);
    EXPECT_FALSE(spot.box.Contains(here, 0.03)) << spot.name;
    if (++n == 1) {
      hpn::Bindings b;
      b.Add(kParkingSuggestor, *c);
      EXPECT_EQ(Pre(via, *w, 1, b),
                S({"ScannedTable", "Holding(Nothing)", "KIn(thing1, " + spot.name + ")"}));
    }
    if (n == 3) break;
  }
  EXPECT_GT(n, 0) << "a spot to regrasp from";
  // Off, the plain Pick only.
  DomainParams off;
  off.pick_via_parking = false;
  EXPECT_EQ(Achievers(MakePickPlaceDomain(off), "Pick", wanted, goal, *w).size(), 1u);
}

TEST(OperatorsTest, ClearOnlyWhenNotTrueWithTheCurrentOccluders) {
  const auto w = MakeWorld(SwapScene());
  const hpn::Domain d = MakePickPlaceDomain();
  EXPECT_TRUE(Achievers(d, "Clear", ClearX("loc_back", {"thing0"}), hpn::Goal{}, *w).empty());
  auto ops = Achievers(d, "Clear", ClearX("loc_back", {"thing1"}), hpn::Goal{}, *w);
  ASSERT_EQ(ops.size(), 1u);
  const hpn::Operator& clear = ops[0];
  EXPECT_TRUE(clear.primitive.empty());
  EXPECT_EQ(Names(clear.side_effects), S({"Holding(Nothing)"}));
  EXPECT_TRUE(clear.clobbers(In("thing0", "park_a"))) << "the occluder moves";
  EXPECT_FALSE(clear.clobbers(In("thing1", "loc_front")));
  EXPECT_TRUE(Pre(clear, *w, 0).empty());
  EXPECT_EQ(Pre(clear, *w, 1),
            S({"ClearX(loc_back, {thing0, thing1})", "not Overlaps(thing0, loc_back)"}));
}

TEST(OperatorsTest, RemoveAndUngrasp) {
  const auto scene = SwapScene();
  const auto w = MakeWorld(scene);
  const hpn::Domain d = MakePickPlaceDomain();
  auto ops = Achievers(d, "Remove", hpn::Not(Overlaps("thing0", "loc_back")), hpn::Goal{}, *w);
  ASSERT_EQ(ops.size(), 1u);
  const hpn::Operator& remove = ops[0];
  EXPECT_EQ(remove.Key(), "Remove(thing0, loc_back)");
  EXPECT_TRUE(remove.primitive.empty());
  ASSERT_EQ(remove.suggestors.size(), 1u);
  EXPECT_EQ(remove.suggestors[0].name, kParkingSuggestor);
  EXPECT_EQ(remove.suggestors[0].from_level, 1);
  EXPECT_TRUE(remove.suggestors[0].depends_on_goal);
  EXPECT_TRUE(Pre(remove, *w, 0).empty());
  const worldmodel::Region spot{
      "spot:thing0", worldmodel::RegionKind::kParking,
      worldmodel::OrientedBox(Eigen::Isometry3d::Identity(), Eigen::Vector3d::Constant(0.04))};
  hpn::Bindings b;
  b.Add(kParkingSuggestor, hpn::Candidate{spot.name, 0.0, spot});
  EXPECT_EQ(Pre(remove, *w, 1, b), S({"KIn(thing0, spot:thing0)"}));

  // Ungrasp: only while holding.
  EXPECT_TRUE(Achievers(d, "Ungrasp", Holding(kNothing), hpn::Goal{}, *w).empty());
  RobotKnowledge r = w->robot();
  r.arm.held = motion::HeldObject{"thing1", w->model().FindObject("thing1")->shape()};
  const auto holding = MakeWorld(scene, {}, r);
  auto ungrasp = Achievers(d, "Ungrasp", Holding(kNothing), hpn::Goal{}, *holding);
  ASSERT_EQ(ungrasp.size(), 1u);
  EXPECT_EQ(ungrasp[0].Key(), "Ungrasp(thing1)");
  EXPECT_EQ(ungrasp[0].primitive, kPlacePrimitive);
  EXPECT_EQ(ungrasp[0].primitive_args, (std::vector<std::string>{"thing1", kUngraspRegion}));
  EXPECT_EQ(Names(ungrasp[0].side_effects), S({"not LookedAt(thing1)"}));
  EXPECT_EQ(Pre(ungrasp[0], *holding, 0), S({"ScannedTable"}));
  ASSERT_EQ(ungrasp[0].suggestors.size(), 2u);
  EXPECT_EQ(ungrasp[0].suggestors[0].name, kParkingSuggestor);
  EXPECT_EQ(ungrasp[0].suggestors[1].name, kPlaceMotionSuggestor);
}

// The top plan (every instance at level 0, no motion planned) orders the two goal places as the
// switch says.
TEST(OperatorsTest, GoalOrderSwitchOrdersTheTopPlan) {
  const auto w = MakeWorld(SwapScene());
  const auto written = ParseGoalFluents("KIn(thing1, loc_back) ∧ KIn(thing0, loc_front)");
  for (GoalOrder order : {GoalOrder::kAsWritten, GoalOrder::kReversed}) {
    DomainParams params;
    params.placement_order = PlacementOrder(written, order);
    const hpn::Domain d = MakePickPlaceDomain(params);
    const hpn::SearchResult r =
        hpn::SearchPlan(d, *w, hpn::Goal(written), hpn::Abstraction(), hpn::SearchParams());
    ASSERT_EQ(r.status, hpn::SearchStatus::kSolved) << r.message;
    std::vector<std::string> places;
    for (const auto& step : r.plan.steps) {
      if (step.instance->op->name == "Place") places.push_back(step.instance->Name());
    }
    const std::vector<std::string> expected =
        order == GoalOrder::kAsWritten
            ? std::vector<std::string>{"Place(thing1, loc_back)", "Place(thing0, loc_front)"}
            : std::vector<std::string>{"Place(thing0, loc_front)", "Place(thing1, loc_back)"};
    EXPECT_EQ(places, expected) << GoalOrderName(order) << ": " << r.plan.Describe();
    EXPECT_EQ(r.plan.steps.front().instance->op->name, "Scan");
  }
}

}  // namespace
}  // namespace pickplace::planning::pickplace
