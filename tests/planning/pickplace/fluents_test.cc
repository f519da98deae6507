// The pickplace fluents on the swap scene's ground truth: Holds against hand-derived facts of
// the scene (the can stands in loc_back, the box in loc_front, both well inside), Entails and
// Contradicts as docs/architecture.md, "The planner and the domain", says, and the swept volume of
// a planned motion.
#include "planning/pickplace/fluents.h"

#include <gtest/gtest.h>

#include "planning/hpn/goal.h"
#include "tests/planning/pickplace/swap_world.h"
#include "worldmodel/overlap.h"
#include "worldmodel/robot/pr2_arm.h"
#include "worldmodel/shape.h"

namespace pickplace::planning::pickplace {
namespace {

using testing::MakeWorld;
using testing::SwapScene;

TEST(FluentsTest, KnowledgeFluentsReadTheKnowledge) {
  const auto scene = SwapScene();
  Knowledge k;
  EXPECT_FALSE(ScannedTable().Holds(*MakeWorld(scene, k)));
  k.scanned = true;
  k.looked_at = {"thing0"};
  k.looking_at = "thing1";
  const auto w = MakeWorld(scene, k);
  EXPECT_TRUE(ScannedTable().Holds(*w));
  EXPECT_TRUE(LookedAt("thing0").Holds(*w));
  EXPECT_FALSE(LookedAt("thing1").Holds(*w));
  EXPECT_TRUE(LookingAt("thing1").Holds(*w));
  EXPECT_FALSE(LookingAt("thing0").Holds(*w));
  EXPECT_TRUE(LookingAt("thing0").Contradicts(LookingAt("thing1")));
  EXPECT_FALSE(LookingAt("thing0").Contradicts(LookingAt("thing0")));
  EXPECT_FALSE(LookedAt("thing0").Contradicts(LookedAt("thing1")));
}

TEST(FluentsTest, InAndOverlapsFollowTheSceneGeometry) {
  const auto scene = SwapScene();
  Knowledge k;
  k.looked_at = {"thing0"};
  const auto w = MakeWorld(scene, k);
  // Hand-derived from swap.yaml: the can (r 3.3 cm at x 0.86) in loc_back (x 0.82..0.90), the box
  // (x 0.715..0.765) in loc_front (x 0.70..0.78); neither reaches the other region.
  EXPECT_TRUE(In("thing0", "loc_back").Holds(*w));
  EXPECT_TRUE(In("thing1", "loc_front").Holds(*w));
  EXPECT_FALSE(In("thing0", "loc_front").Holds(*w));
  EXPECT_FALSE(In("thing1", "loc_back").Holds(*w));
  EXPECT_TRUE(In("thing0", "loc_back", true).Holds(*w)) << "the can lies wholly inside";
  EXPECT_TRUE(Overlaps("thing0", "loc_back").Holds(*w));
  EXPECT_FALSE(Overlaps("thing0", "park_a").Holds(*w));
  EXPECT_TRUE(KIn("thing0", "loc_back").Holds(*w));
  EXPECT_FALSE(KIn("thing1", "loc_front").Holds(*w)) << "thing1 was not looked at";
  EXPECT_FALSE(In("nothing_such", "loc_back").Holds(*w));
  EXPECT_THROW(In("thing0", "no_region").Holds(*w), std::invalid_argument);

  // A carried region (base_link: the scene's z less 0.051) that just touches the can's side
  // overlaps it but does not contain it.
  const worldmodel::Region touching{
      "touching", worldmodel::RegionKind::kOther,
      worldmodel::OrientedBox(
          Eigen::Isometry3d(Eigen::Translation3d(0.86 + 0.033 + 0.01, -0.17, 0.7925 - 0.051)),
          Eigen::Vector3d(0.01, 0.01, 0.01))};
  EXPECT_TRUE(In("thing0", Zone::Carried(touching)).Holds(*w));
  EXPECT_FALSE(In("thing0", Zone::Carried(touching), true).Holds(*w));
}

TEST(FluentsTest, ClearXCountsMovableObjectsButTheExceptions) {
  const auto scene = SwapScene();
  const auto w = MakeWorld(scene);
  EXPECT_FALSE(ClearX("loc_back", {}).Holds(*w));
  EXPECT_TRUE(ClearX("loc_back", {"thing0"}).Holds(*w));
  EXPECT_FALSE(ClearX("loc_back", {"thing1"}).Holds(*w));
  EXPECT_TRUE(ClearX("park_a", {}).Holds(*w));
  // The table and cabinet touch every region; they are not movable and do not count.
  EXPECT_TRUE(ClearX("loc_front", {"thing1"}).Holds(*w));
  // Against an independent count: movable objects overlapping each region.
  for (const auto& region : w->regions()) {
    int count = 0;
    for (const auto& o : w->model().objects) {
      count += o.movable && worldmodel::Overlaps(o.shape(), worldmodel::Shape(region.box)) ? 1 : 0;
    }
    EXPECT_EQ(ClearX(region.name, {}).Holds(*w), count == 0) << region.name;
    EXPECT_EQ(ObjectsInZone(*w, Zone::Named(region.name)).size(), static_cast<std::size_t>(count));
  }
}

TEST(FluentsTest, HoldingReadsTheHand) {
  const auto scene = SwapScene();
  auto w = MakeWorld(scene);
  EXPECT_TRUE(Holding(kNothing).Holds(*w));
  EXPECT_FALSE(Holding("thing1").Holds(*w));
  RobotKnowledge r = w->robot();
  r.arm.held = motion::HeldObject{"thing1", w->model().FindObject("thing1")->shape()};
  const auto holding = MakeWorld(scene, {}, r);
  EXPECT_TRUE(Holding("thing1").Holds(*holding));
  EXPECT_FALSE(Holding(kNothing).Holds(*holding));
  // The held object is in no region and clears every region.
  EXPECT_FALSE(In("thing1", "loc_front").Holds(*holding));
  EXPECT_TRUE(ClearX("loc_front", {}).Holds(*holding));
}

// HoldingFor(X, R): held, and the domain's check says X can be set down in R from the grasp.
TEST(FluentsTest, HoldingForIsHoldingAndTheCheck) {
  const auto scene = SwapScene();
  auto empty = MakeWorld(scene);
  RobotKnowledge r = empty->robot();
  r.arm.held = motion::HeldObject{"thing1", empty->model().FindObject("thing1")->shape()};
  const auto holding = MakeWorld(scene, {}, r);
  auto placeable = std::make_shared<bool>(true);
  std::vector<std::string> asked;
  const auto check = std::make_shared<const HoldingForFluent::PlaceCheck>(
      [&, placeable](const PickPlaceWorld&, const std::string& object, const Zone& region) {
        asked.push_back(object + " " + region.name());
        return *placeable;
      });
  const hpn::Fluent f = HoldingFor("thing1", Zone::Named("loc_back"), check);
  EXPECT_EQ(f.Name(), "HoldingFor(thing1, loc_back)");
  EXPECT_FALSE(f.Holds(*empty)) << "nothing held";
  EXPECT_TRUE(asked.empty()) << "the check is not asked when X is not held";
  EXPECT_TRUE(f.Holds(*holding));
  EXPECT_EQ(asked, std::vector<std::string>{"thing1 loc_back"});
  *placeable = false;
  EXPECT_FALSE(f.Holds(*holding)) << "held in a grasp it cannot be set down from";
  EXPECT_FALSE(HoldingFor("thing0", Zone::Named("loc_back"), check).Holds(*holding));
  EXPECT_TRUE(HoldingFor("thing1", Zone::Named("loc_back"), nullptr).Holds(*holding));
  // It entails Holding(X), and contradicts what Holding(X) contradicts.
  EXPECT_TRUE(f.Entails(Holding("thing1")));
  EXPECT_FALSE(Holding("thing1").Entails(f));
  EXPECT_TRUE(f.Contradicts(Holding(kNothing)));
  EXPECT_TRUE(f.Contradicts(Holding("thing0")));
  EXPECT_TRUE(f.Contradicts(HoldingFor("thing0", Zone::Named("loc_front"), check)));
  EXPECT_TRUE(f.Contradicts(In("thing1", "loc_front")));
  EXPECT_TRUE(f.Contradicts(KIn("thing1", "loc_back")));
  EXPECT_TRUE(f.Contradicts(Overlaps("thing1", "loc_back")));
  EXPECT_FALSE(f.Contradicts(Holding("thing1")));
  EXPECT_FALSE(f.Contradicts(In("thing0", "loc_front")));
}

TEST(FluentsTest, EntailsAndContradicts) {
  // ClearX(R, {a, b}) entails ClearX(R, {a, b, c}), not the other way round.
  EXPECT_TRUE(ClearX("r", {"a", "b"}).Entails(ClearX("r", {"a", "b", "c"})));
  EXPECT_FALSE(ClearX("r", {"a", "b", "c"}).Entails(ClearX("r", {"a", "b"})));
  EXPECT_FALSE(ClearX("r", {"a"}).Entails(ClearX("s", {"a", "b"})));
  // ClearX(R, E) entails ¬Overlaps(o, R) for o not in E, and contradicts In/KIn/Overlaps of it.
  EXPECT_TRUE(ClearX("r", {"a"}).Entails(hpn::Not(Overlaps("b", "r"))));
  EXPECT_FALSE(ClearX("r", {"a"}).Entails(hpn::Not(Overlaps("a", "r"))));
  EXPECT_TRUE(ClearX("r", {"a"}).Contradicts(In("b", "r")));
  EXPECT_TRUE(ClearX("r", {"a"}).Contradicts(KIn("b", "r")));
  EXPECT_TRUE(ClearX("r", {"a"}).Contradicts(Overlaps("b", "r")));
  EXPECT_FALSE(ClearX("r", {"a"}).Contradicts(In("a", "r")));
  EXPECT_FALSE(ClearX("r", {"a"}).Contradicts(In("b", "s")));
  // KIn entails In, Overlaps and LookedAt; strict In entails overlapping In.
  EXPECT_TRUE(KIn("a", "r").Entails(In("a", "r")));
  EXPECT_TRUE(KIn("a", "r").Entails(LookedAt("a")));
  EXPECT_TRUE(KIn("a", "r").Entails(Overlaps("a", "r")));
  EXPECT_FALSE(In("a", "r").Entails(KIn("a", "r")));
  EXPECT_TRUE(In("a", "r", true).Entails(In("a", "r")));
  EXPECT_FALSE(In("a", "r").Entails(In("a", "r", true)));
  // Holding(a) contradicts Holding(Nothing), Holding(b) and a's being anywhere.
  EXPECT_TRUE(Holding("a").Contradicts(Holding(kNothing)));
  EXPECT_TRUE(Holding("a").Contradicts(Holding("b")));
  EXPECT_TRUE(Holding("a").Contradicts(In("a", "r")));
  EXPECT_TRUE(Holding("a").Contradicts(KIn("a", "r")));
  EXPECT_TRUE(Holding("a").Contradicts(Overlaps("a", "r")));
  EXPECT_FALSE(Holding("a").Contradicts(In("b", "r")));
  EXPECT_FALSE(Holding(kNothing).Contradicts(In("a", "r")));
  // ¬Overlaps(a, r) contradicts what entails Overlaps(a, r); ¬LookedAt(a) contradicts KIn(a, r).
  EXPECT_TRUE(hpn::Not(Overlaps("a", "r")).Contradicts(In("a", "r")));
  EXPECT_TRUE(hpn::Not(LookedAt("a")).Contradicts(KIn("a", "r")));
  // A goal normalises away what another member entails.
  const hpn::Goal goal{ClearX("r", {"a"}), ClearX("r", {"a", "b"}), KIn("a", "s"), In("a", "s")};
  EXPECT_EQ(goal.size(), 2u);
}

TEST(FluentsTest, ClearXOverAMotionUsesItsSweptVolume) {
  const auto scene = SwapScene();
  const auto w = MakeWorld(scene);
  // Reaching for the can passes through the box (planning/motion's tier 2).
  const motion::ArmMotion pick = w->planner().PlanPick(w->robot().arm, "thing0");
  ASSERT_EQ(pick.status, motion::MotionStatus::kSolved) << pick.reason;
  const auto volume = PickMotionVolume(*w, "thing0", pick);
  EXPECT_EQ(volume->id.rfind("PickMotion(thing0)#", 0), 0u);
  const Zone zone = Zone::Swept(volume);
  EXPECT_FALSE(ClearX(zone, {"thing0"}).Holds(*w));
  EXPECT_TRUE(ClearX(zone, {"thing0", "thing1"}).Holds(*w));
  EXPECT_TRUE(Overlaps("thing1", zone).Holds(*w));
  EXPECT_TRUE(ArmAtStartOf(volume).Holds(*w));
  // The same motion with the arm elsewhere does not start where the arm is.
  RobotKnowledge moved = w->robot();
  moved.arm.q[0] += 0.1;
  EXPECT_FALSE(ArmAtStartOf(volume).Holds(*MakeWorld(scene, {}, moved)));
  // Without the box in the way (moved far off), the same swept volume is clear.
  auto cleared = scene;
  for (auto& o : cleared.objects) {
    if (o.id == "thing1") {
      o.shape =
          worldmodel::WithPose(o.shape, Eigen::Isometry3d(Eigen::Translation3d(0.7, -0.8, 0.79)));
    }
  }
  EXPECT_TRUE(ClearX(zone, {"thing0"}).Holds(*MakeWorld(cleared)));
  EXPECT_THROW(In("thing0", zone), std::invalid_argument);
}

TEST(FluentsTest, AStaleMoveCountsOnlyWhatItWasPlannedThroughWhereItStands) {
  const auto scene = SwapScene();
  const auto w = MakeWorld(scene);
  const motion::ArmMotion pick = w->planner().PlanPick(w->robot().arm, "thing1");
  ASSERT_EQ(pick.status, motion::MotionStatus::kSolved) << pick.reason;
  ASSERT_EQ(pick.segments.front().name, "move");
  const auto& move = pick.segments.front().path;
  ASSERT_EQ(move.size(), 2u);  // a straight joint-space move (nothing in its way)
  // Obstacles go where an arm sphere passes during the move, at least 8 cm clear of every arm
  // sphere along the pick's straight lines (a box there, 7.5 cm across at most, is in the move's
  // way only): the clearest such point, and another at least 3 cm from it.
  const double torso = w->robot().arm.torso_m;
  std::vector<worldmodel::RobotSphere> on_lines;
  for (const auto& segment : pick.segments) {
    if (segment.name == "move") continue;
    for (const auto& q : segment.path) {
      for (const auto& sphere : worldmodel::RightArmSpheres(torso, q)) on_lines.push_back(sphere);
    }
  }
  std::vector<std::pair<double, Eigen::Vector3d>> on_move;  // (clearance, point)
  for (int k = 0; k <= 20; ++k) {
    const auto q = motion::Interpolate(move.front(), move.back(), 0.05 * k);
    for (const auto& sphere : worldmodel::RightArmSpheres(torso, q)) {
      double clear = 1e9;
      for (const auto& l : on_lines) {
        clear = std::min(clear, (l.centre - sphere.centre).norm() - l.radius_m);
      }
      if (clear >= 0.08) on_move.emplace_back(clear, sphere.centre);
    }
  }
  std::sort(on_move.begin(), on_move.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  ASSERT_FALSE(on_move.empty());
  const Eigen::Vector3d mid = on_move.front().second;
  std::optional<Eigen::Vector3d> elsewhere;
  for (const auto& [clear, p] : on_move) {
    if ((p - mid).norm() >= 0.03) {
      elsewhere = p;
      break;
    }
  }
  ASSERT_TRUE(elsewhere);
  const auto with_obstacle_at = [&](const Eigen::Vector3d& p) {
    auto s = scene;
    worldmodel::SceneObject o = s.objects.back();
    for (const auto& candidate : s.objects) {
      if (candidate.id == "thing1") o = candidate;
    }
    o.id = "thing2";
    o.shape = worldmodel::WithPose(o.shape, Eigen::Isometry3d(Eigen::Translation3d(p)));
    s.objects.push_back(o);
    return s;
  };
  const auto in_the_way = with_obstacle_at(mid);
  RobotKnowledge moved = w->robot();
  moved.arm.q[0] += 0.1;
  {
    // Planned with nothing in its way, then something stands there: while the arm is at the
    // start the move runs as it is, so it counts; once the arm has left, the move is planned again
    // and it does not.
    const auto volume = PickMotionVolume(*w, "thing1", pick);
    EXPECT_TRUE(volume->move_through.empty());
    const Zone zone = Zone::Swept(volume);
    EXPECT_TRUE(Overlaps("thing2", zone).Holds(*MakeWorld(in_the_way)));
    EXPECT_FALSE(Overlaps("thing2", zone).Holds(*MakeWorld(in_the_way, {}, moved)));
    // The approach and lift at the box are not planned again: the box itself still counts.
    EXPECT_TRUE(ClearX(zone, {"thing1"}).Holds(*MakeWorld(in_the_way, {}, moved)));
  }
  {
    // Planned through it (a tier that may): it counts as long as it stands there, wherever the
    // arm is; moved to where the gripper is at another waypoint of the move, it no longer does.
    motion::ArmMotion through = pick;
    through.colliding_objects = {"thing2"};
    const auto world_then = MakeWorld(in_the_way);
    const auto volume = PickMotionVolume(*world_then, "thing1", through);
    ASSERT_EQ(volume->move_through.count("thing2"), 1u);
    const Zone zone = Zone::Swept(volume);
    EXPECT_TRUE(Overlaps("thing2", zone).Holds(*MakeWorld(in_the_way, {}, moved)));
    const auto shifted = with_obstacle_at(*elsewhere);
    EXPECT_TRUE(Overlaps("thing2", zone).Holds(*MakeWorld(shifted)));
    EXPECT_FALSE(Overlaps("thing2", zone).Holds(*MakeWorld(shifted, {}, moved)));
  }
}

}  // namespace
}  // namespace pickplace::planning::pickplace
