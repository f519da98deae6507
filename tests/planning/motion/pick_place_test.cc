// Motion planning on the swap scene's ground-truth world model: moves, straight lines, grasps,
// picks and places with their tiers, and trajectory validity.
#include "planning/motion/pick_place.h"

#include <random>

#include <gtest/gtest.h>

#include "planning/motion/trajectory_validity.h"
#include "worldmodel/overlap.h"
#include "worldmodel/pose.h"
#include "worldmodel/robot/pr2_arm.h"
#include "worldmodel/robot/pr2_model.h"
#include "worldmodel/scene_yaml.h"
#include "worldmodel/world_from_scene.h"

namespace pickplace::planning::motion {
namespace {

using worldmodel::ArmJoints;

struct SwapWorld {
  worldmodel::Scene scene = worldmodel::LoadScene(PICKPLACE_DATASETS_DIR "/scenes/swap.yaml");
  worldmodel::WorldModel world = worldmodel::WorldModelFromScene(scene);
  std::vector<worldmodel::Region> regions = worldmodel::RegionsInBase(scene);

  RobotState Start() const {
    RobotState s;
    s.torso_m = scene.robot.torso_m;
    s.q = scene.robot.right_arm;
    return s;
  }
  // The arm at the end of `pick`'s lift, holding `object` in its grasp.
  RobotState HoldingAfter(const ArmMotion& pick, const worldmodel::ObjectModel& object) const {
    RobotState holding = Start();
    holding.q = pick.segments.back().path.back();
    holding.held = PickPlacePlanner::Held(object, *pick.grasp);
    holding.gripper_opening_m = pick.grasp->width_m;
    return holding;
  }
  const worldmodel::Region& Region(const std::string& name) const {
    for (const auto& r : regions) {
      if (r.name == name) return r;
    }
    throw std::runtime_error("no region " + name);
  }
};

const SwapWorld& Swap() {
  static const SwapWorld* w = new SwapWorld();
  return *w;
}

// The densest independent check: every 2 mm of robot motion, with the exact checker.
bool DenselyFree(const CollisionChecker& checker, const RobotState& like, const ArmPath& path,
                 const CollisionQuery& query) {
  return PathIsValid(checker, like, path, query, 0.002);
}

TEST(MotionTypesTest, DisplacementBoundCoversEverySphereCentre) {
  std::mt19937 rng(5);
  const auto& joints = worldmodel::Pr2RightArmJoints();
  for (int trial = 0; trial < 2000; ++trial) {
    ArmJoints q, dq, q2;
    for (int j = 0; j < 7; ++j) {
      const double lo = joints[j].continuous ? -M_PI : joints[j].lower;
      const double hi = joints[j].continuous ? M_PI : joints[j].upper;
      q[j] = std::uniform_real_distribution<double>(lo, hi)(rng);
      dq[j] = std::uniform_real_distribution<double>(-0.05, 0.05)(rng);
      q2[j] = q[j] + dq[j];
    }
    const auto a = worldmodel::RightArmSpheres(0.1, q), b = worldmodel::RightArmSpheres(0.1, q2);
    ASSERT_EQ(a.size(), b.size());
    double moved = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i)
      moved = std::max(moved, (a[i].centre - b[i].centre).norm());
    const Eigen::Vector3d t0 = worldmodel::RightArmToolPose(0.1, q).translation();
    const Eigen::Vector3d t1 = worldmodel::RightArmToolPose(0.1, q2).translation();
    moved = std::max(moved, (t0 - t1).norm());
    EXPECT_LE(moved, MaxPointDisplacementM(dq, 0.0) + 1e-12) << "trial " << trial;
  }
  EXPECT_EQ(DenseSteps(ArmJoints{}, ArmJoints{}, 0.01), 1);
  EXPECT_GT(DenseSteps(ArmJoints{}, ArmJoints{1, 0, 0, 0, 0, 0, 0}, 0.01), 100);
}

TEST(PlanMoveTest, ReachesIntoTheCabinetWithADenselyFreePath) {
  const SwapWorld& w = Swap();
  const CollisionChecker checker(w.world.collision_map);
  const RightArmIk ik;
  const RobotState start = w.Start();
  ASSERT_FALSE(checker.InCollision(start));
  // The pre-grasp of the box in front: 20 cm back along the approach from its middle.
  const auto grasps = SuggestGrasps(*w.world.FindObject("thing1"), w.world);
  ASSERT_FALSE(grasps.empty());
  Eigen::Isometry3d X = grasps.front().X_base_tool;
  X.translation() -= 0.2 * ApproachDirection().normalized();
  const auto goal = ik.SolveNearest(start.torso_m, X, start.q);
  ASSERT_TRUE(goal);
  const MoveResult r = PlanMove(checker, start, *goal, {});
  ASSERT_EQ(r.status, MotionStatus::kSolved) << MotionStatusName(r.status);
  ASSERT_GE(r.path.size(), 2u);
  EXPECT_EQ(r.path.front(), start.q);
  EXPECT_EQ(r.path.back(), *goal);
  EXPECT_TRUE(DenselyFree(checker, start, r.path, {}));
}

TEST(PlanMoveTest, SimplificationIsASwitchAndAnUnsimplifiedMoveIsFreeToo) {
  const SwapWorld& w = Swap();
  const CollisionChecker checker(w.world.collision_map);
  const RightArmIk ik;
  const RobotState start = w.Start();
  // The tool pointing forward left of the cabinet over the books: from the arm's start beside
  // the robot this is no straight joint-space line, so the planner's raw path has detours.
  Eigen::Isometry3d X = SuggestGrasps(*w.world.FindObject("thing1"), w.world).front().X_base_tool;
  X.translation() = Eigen::Vector3d(0.55, 0.2, 0.8);
  const auto goal = ik.SolveNearest(start.torso_m, X, start.q);
  ASSERT_TRUE(goal);
  MoveParams raw;
  raw.simplify = false;
  const MoveResult simplified = PlanMove(checker, start, *goal, {});
  const MoveResult unsimplified = PlanMove(checker, start, *goal, {}, raw);
  ASSERT_EQ(simplified.status, MotionStatus::kSolved);
  ASSERT_EQ(unsimplified.status, MotionStatus::kSolved);
  EXPECT_EQ(unsimplified.path.front(), start.q);
  EXPECT_EQ(unsimplified.path.back(), *goal);
  EXPECT_TRUE(DenselyFree(checker, start, unsimplified.path, {}));
  ASSERT_GT(unsimplified.path.size(), 2u);
  // The same seeds draw the same raw path; simplifying it changes it.
  EXPECT_NE(unsimplified.path, simplified.path);
}

// A move depends only on its query and seed, not on the moves planned before it in the process:
// OMPL's generators would otherwise take their seeds from one process-wide sequence, and one
// changed move would change every later one.
TEST(PlanMoveTest, AMovePlansTheSamePathWhateverWasPlannedBeforeIt) {
  const SwapWorld& w = Swap();
  const CollisionChecker checker(w.world.collision_map);
  const RightArmIk ik;
  const RobotState start = w.Start();
  // The tool pointing forward in front of the cabinet's top compartment, and left of it over the
  // books: from the arm's start beside the robot neither is a straight joint-space line.
  const auto tool_at = [&](const Eigen::Vector3d& p) {
    Eigen::Isometry3d X = SuggestGrasps(*w.world.FindObject("thing1"), w.world).front().X_base_tool;
    X.translation() = p;
    const auto q = ik.SolveNearest(start.torso_m, X, start.q);
    if (!q) throw std::runtime_error("no IK for the tool's pose");
    return *q;
  };
  const ArmJoints top = tool_at({0.55, 0.0, 1.05}), books = tool_at({0.55, 0.2, 0.8});
  const MoveResult first = PlanMove(checker, start, top, {});
  ASSERT_EQ(first.status, MotionStatus::kSolved);
  ASSERT_GT(first.path.size(), 2u) << "the move must need OMPL, not a straight joint line";
  for (int i = 0; i < 3; ++i) {
    const MoveResult other = PlanMove(checker, start, books, {});
    ASSERT_EQ(other.status, MotionStatus::kSolved);
    ASSERT_GT(other.path.size(), 2u);
  }
  const MoveResult again = PlanMove(checker, start, top, {});
  EXPECT_EQ(again.path, first.path);
  // The seed still matters.
  MoveParams reseed;
  reseed.seed = 2;
  const MoveResult reseeded = PlanMove(checker, start, top, {}, reseed);
  ASSERT_EQ(reseeded.status, MotionStatus::kSolved);
  EXPECT_NE(reseeded.path, first.path);
}

// A path is valid only within the arm's joint limits (the robot rejects any other), however
// free its states are: a departure's joint step past the shoulder's lift limit was planned so.
TEST(TrajectoryValidityTest, AWaypointOutsideTheJointLimitsMakesThePathInvalid) {
  const SwapWorld& w = Swap();
  const CollisionChecker checker(w.world.collision_map);
  const RobotState start = w.Start();
  const auto& lift = worldmodel::Pr2RightArmJoints()[1];
  ArmJoints inside = start.q, outside = start.q, at_limit = start.q;
  inside[1] = lift.lower + 0.05;
  outside[1] = lift.lower - 0.05;
  at_limit[1] = lift.lower;
  ASSERT_TRUE(PathIsValid(checker, start, {start.q, inside, at_limit}, {}, 0.01));
  int bad = -2;
  EXPECT_FALSE(PathIsValid(checker, start, {start.q, inside, outside}, {}, 0.01, &bad));
  EXPECT_EQ(bad, 1) << "the segment into the waypoint outside";
  EXPECT_FALSE(PathIsValid(checker, start, {outside, inside}, {}, 0.01, &bad));
  EXPECT_EQ(bad, 0);
  // Continuous joints (forearm and wrist roll) have no limits.
  ArmJoints rolled = start.q;
  rolled[4] += 2 * M_PI;  // the same arm, past +-pi
  rolled[6] -= 2 * M_PI;
  EXPECT_TRUE(PathIsValid(checker, start, {rolled}, {}, 0.01));
}

TEST(PlanMoveTest, StatusesForBadStartsGoalsAndDeadlines) {
  const SwapWorld& w = Swap();
  const CollisionChecker checker(w.world.collision_map);
  const RightArmIk ik;
  const RobotState start = w.Start();
  // A configuration with the gripper inside the table top.
  Eigen::Isometry3d in_table = Eigen::Isometry3d::Identity();
  in_table.translation() = Eigen::Vector3d(0.75, -0.45, w.world.table->height_m - 0.01);
  const auto q_table = ik.SolveNearest(start.torso_m, in_table, start.q);
  ASSERT_TRUE(q_table);
  ASSERT_TRUE(checker.InCollision(RobotState{start.torso_m, *q_table, 0.09, std::nullopt}));
  EXPECT_EQ(PlanMove(checker, start, *q_table, {}).status, MotionStatus::kGoalInCollision);
  RobotState bad = start;
  bad.q = *q_table;
  EXPECT_EQ(PlanMove(checker, bad, start.q, {}).status, MotionStatus::kStartInCollision);
  MoveParams unknown;
  unknown.planner = "NoSuchPlanner";
  EXPECT_THROW(PlanMove(checker, start, start.q, {}, unknown), std::invalid_argument);
  ArmJoints nan = start.q;
  nan[2] = std::nan("");
  EXPECT_THROW(PlanMove(checker, start, nan, {}), std::invalid_argument);
  EXPECT_EQ(MovePlannerNames().size(), 14u);
  // A deadline already passed: a move that needs the planner (a free goal in the bottom
  // compartment that the straight joint-space line cannot reach) times out.
  std::optional<ArmJoints> hard_goal;
  CollisionQuery through_box;  // as tier 2 plans the reach for the can
  through_box.arm.ignore_objects = {"thing1"};
  for (const auto& g : SuggestGrasps(*w.world.FindObject("thing0"), w.world)) {
    Eigen::Isometry3d X = g.X_base_tool;
    X.translation() -= 0.05 * ApproachDirection().normalized();
    for (const auto& q : ik.Solve(start.torso_m, X)) {
      if (!checker.InCollision(RobotState{start.torso_m, q, 0.09, std::nullopt}, through_box) &&
          !PathIsValid(checker, start, {start.q, q}, through_box, 0.01)) {
        hard_goal = q;
        break;
      }
    }
    if (hard_goal) break;
  }
  ASSERT_TRUE(hard_goal) << "no goal needs the planner";
  EXPECT_EQ(PlanMove(checker, start, *hard_goal, through_box, {}, Deadline::In(0.0)).status,
            MotionStatus::kTimedOut);
}

TEST(PickPlaceTest, AnObjectOutOfReachHasNoIk) {
  SwapWorld w;
  // The box moved 1.5 m away along the table's far side.
  for (auto& o : w.world.objects) {
    if (o.id == "thing1") {
      Eigen::Isometry3d X = o.box.pose();
      X.translation() += Eigen::Vector3d(1.5, 0.0, 0.0);
      o.box = worldmodel::OrientedBox(X, o.box.half_extents());
    }
  }
  w.world.collision_map.SetKnownObjects(worldmodel::KnownObjectsOf(w.world));
  const PickPlacePlanner planner(w.world);
  const ArmMotion m = planner.PlanPick(w.Start(), "thing1");
  EXPECT_EQ(m.status, MotionStatus::kNoIk) << m.reason;
  EXPECT_FALSE(m.reason.empty());
}

TEST(StraightLineTest, TheToolFollowsTheLineAndReportsWhatItAchieved) {
  const SwapWorld& w = Swap();
  const CollisionChecker checker(w.world.collision_map);
  const RightArmIk ik;
  // In free space above the table's right side the whole 20 cm line works.
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(0.55, -0.5, 1.05);
  const auto q = ik.SolveNearest(0.02, X, w.Start().q);
  ASSERT_TRUE(q);
  RobotState from{0.02, *q, 0.09, std::nullopt};
  const StraightLineResult r = PlanStraightLine(ik, checker, from, RetreatDirection(), {});
  ASSERT_EQ(r.status, MotionStatus::kSolved);
  EXPECT_NEAR(r.achieved_length_m, 0.2, 1e-9);
  EXPECT_NEAR(r.fraction, 1.0, 1e-9);
  const Eigen::Vector3d d = RetreatDirection().normalized();
  for (std::size_t i = 0; i < r.path.size(); ++i) {
    const Eigen::Vector3d p = worldmodel::RightArmToolPose(0.02, r.path[i]).translation();
    const Eigen::Vector3d off = p - X.translation();
    EXPECT_NEAR((off - off.dot(d) * d).norm(), 0.0, 1e-5);  // on the line
    EXPECT_NEAR(off.dot(d), std::min(0.2, 0.01 * i), 1e-5);
  }
  // Down towards the table from 7 cm above it: the gripper's spheres reach the top within 5 cm.
  X.translation() = Eigen::Vector3d(0.75, -0.55, w.world.table->height_m + 0.07);
  const auto q2 = ik.SolveNearest(0.02, X, w.Start().q);
  ASSERT_TRUE(q2);
  const StraightLineResult down =
      PlanStraightLine(ik, checker, {0.02, *q2, 0.09, std::nullopt}, -Eigen::Vector3d::UnitZ(), {});
  EXPECT_EQ(down.status, MotionStatus::kTooShort);
  EXPECT_LT(down.achieved_length_m, 0.05);
  EXPECT_NEAR(down.fraction, down.achieved_length_m / 0.2, 1e-12);
  // ... and says why it stopped, at which configuration.
  EXPECT_EQ(down.stopped_by, LineStop::kCollision);
  ASSERT_TRUE(down.blocked_at);
  RobotState blocked{0.02, *down.blocked_at, 0.09, std::nullopt};
  EXPECT_TRUE(checker.InCollision(blocked, {}));
  EXPECT_EQ(r.stopped_by, LineStop::kNone);
  EXPECT_FALSE(r.blocked_at);
  // The approach is solved backwards and ends where it was asked to.
  const StraightLineResult a = PlanApproach(ik, checker, from, ApproachDirection(), {});
  ASSERT_EQ(a.status, MotionStatus::kSolved);
  EXPECT_EQ(a.path.back(), from.q);
  EXPECT_THROW(PlanStraightLine(ik, checker, from, Eigen::Vector3d::Zero(), {}),
               std::invalid_argument);
}

TEST(GraspsTest, ForwardGraspAtTheMiddleFirstAndTopGraspsOnlyWithHeadroom) {
  const SwapWorld& w = Swap();
  const worldmodel::ObjectModel& box = *w.world.FindObject("thing1");
  const auto grasps = SuggestGrasps(box, w.world);
  ASSERT_FALSE(grasps.empty());
  EXPECT_EQ(grasps.front().name, "forward");
  EXPECT_NEAR((grasps.front().X_base_tool.translation() - box.box.center()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(
      (grasps.front().X_base_tool.linear().col(0) - ApproachDirection().normalized()).norm(), 0.0,
      1e-9);
  for (const auto& g : grasps) {
    EXPECT_LE(g.width_m, GraspParams().max_width_m);
    EXPECT_NE(g.name.rfind("top", 0), 0u) << "the shelf is 20 cm above the box";
    // X_tool_object maps the tool to the object's pose.
    EXPECT_TRUE((g.X_base_tool * g.X_tool_object).isApprox(ObjectPose(box), 1e-12));
  }
  // The same box on the open table gets top grasps too; one 12 cm wide cannot be grasped.
  worldmodel::ObjectModel open = box;
  open.box =
      worldmodel::OrientedBox(worldmodel::MakePose(0.7, -0.55, 0.7875), box.box.half_extents());
  const auto open_grasps = SuggestGrasps(open, w.world);
  EXPECT_TRUE(std::any_of(open_grasps.begin(), open_grasps.end(),
                          [](const Grasp& g) { return g.name == "top"; }));
  worldmodel::ObjectModel wide = open;
  wide.box = worldmodel::OrientedBox(open.box.pose(), {0.06, 0.06, 0.04});
  EXPECT_TRUE(SuggestGrasps(wide, w.world).empty());
}

TEST(GraspsTest, TopGraspsAndTheCansShoulderTurnAreSwitches) {
  const SwapWorld& w = Swap();
  const worldmodel::ObjectModel& box = *w.world.FindObject("thing1");
  worldmodel::ObjectModel open = box;
  open.box =
      worldmodel::OrientedBox(worldmodel::MakePose(0.7, -0.55, 0.7875), box.box.half_extents());
  const auto is_top = [](const Grasp& g) { return g.name.rfind("top", 0) == 0; };
  GraspParams no_top;
  no_top.top_grasps = false;
  const auto with = SuggestGrasps(open, w.world);
  const auto without = SuggestGrasps(open, w.world, no_top);
  EXPECT_TRUE(std::any_of(with.begin(), with.end(), is_top));
  EXPECT_FALSE(std::any_of(without.begin(), without.end(), is_top));
  EXPECT_EQ(
      without.size() + static_cast<std::size_t>(std::count_if(with.begin(), with.end(), is_top)),
      with.size());

  // A can out to the right of the shoulder: its forward grasp turns to point away from the
  // shoulder, unless the switch is off (then it points straight ahead, as for a box).
  worldmodel::ObjectModel can = *w.world.FindObject("thing0");
  can.box =
      worldmodel::OrientedBox(worldmodel::MakePose(0.72, -0.66, 0.7925), can.box.half_extents());
  GraspParams ahead;
  ahead.round_objects_face_shoulder = false;
  const auto yaw_of = [](const Grasp& g) {
    const Eigen::Vector3d x = g.X_base_tool.linear().col(0);
    return std::atan2(x.y(), x.x());
  };
  const auto turned = SuggestGrasps(can, w.world);
  const auto straight = SuggestGrasps(can, w.world, ahead);
  ASSERT_FALSE(turned.empty());
  ASSERT_FALSE(straight.empty());
  EXPECT_EQ(turned.front().name, "forward");
  EXPECT_EQ(straight.front().name, "forward");
  const double away =
      std::atan2(-0.66 - worldmodel::kRightShoulderY, 0.72 + 0.05);  // out to the right
  EXPECT_NEAR(yaw_of(turned.front()), 0.05 * std::round(away / 0.05), 1e-9);
  EXPECT_NEAR(yaw_of(straight.front()), 0.0, 1e-9);
}

// A box set down out to the right turned 41 degrees (yaw 2.29): its
// faces nearest straight ahead point the gripper to the left, and no such grasp has IK there. It
// also gets grasps on the face nearest the way away from the shoulder, and one of them picks it;
// a box squared with the robot gets none.
TEST(GraspsTest, ABoxTurnedOutToTheRightGetsGraspsOnTheFaceTowardsIt) {
  const SwapWorld& w = Swap();
  const worldmodel::ObjectModel& box = *w.world.FindObject("thing1");
  const auto faced = [](const std::vector<Grasp>& grasps) {
    return std::count_if(grasps.begin(), grasps.end(),
                         [](const Grasp& g) { return g.name.find(" face") != std::string::npos; });
  };
  EXPECT_EQ(faced(SuggestGrasps(box, w.world)), 0);
  worldmodel::WorldModel world = worldmodel::WorldModelFromScene(w.scene);
  worldmodel::ObjectModel* turned = nullptr;
  for (auto& o : world.objects) {
    if (o.id == "thing1") turned = &o;
  }
  ASSERT_NE(turned, nullptr);
  Eigen::Isometry3d X = worldmodel::MakePose(0.716, -0.733, box.box.center().z());
  X.linear() = Eigen::AngleAxisd(2.29, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  turned->box = worldmodel::OrientedBox(X, box.box.half_extents());
  world.collision_map.SetKnownObjects(worldmodel::KnownObjectsOf(world));
  const auto grasps = SuggestGrasps(*turned, world);
  EXPECT_GE(faced(grasps), 6);
  GraspParams plain;
  plain.box_turned_face_min_rad = 10.0;  // never
  const PickPlacePlanner planner(world);
  EXPECT_NE(
      planner.PlanPickWithGrasps(w.Start(), "thing1", SuggestGrasps(*turned, world, plain)).status,
      MotionStatus::kSolved)
      << "the faces nearest straight ahead are out of reach";
  const ArmMotion pick = planner.PlanPick(w.Start(), "thing1");
  ASSERT_EQ(pick.status, MotionStatus::kSolved) << pick.reason;
  EXPECT_NE(pick.grasp->name.find(" face"), std::string::npos) << pick.grasp->name;
}

TEST(PickPlaceTest, PickTheBoxInFrontCollisionFree) {
  const SwapWorld& w = Swap();
  const PickPlacePlanner planner(w.world);
  const ArmMotion m = planner.PlanPick(w.Start(), "thing1");
  ASSERT_EQ(m.status, MotionStatus::kSolved) << m.reason;
  EXPECT_EQ(m.tier, SuggestionTier::kCollisionFree);
  EXPECT_TRUE(m.colliding_objects.empty());
  ASSERT_EQ(m.segments.size(), 3u);
  EXPECT_EQ(m.segments[0].name, "move");
  EXPECT_EQ(m.segments[1].name, "approach");
  EXPECT_EQ(m.segments[2].name, "lift");
  EXPECT_EQ(m.segments[0].path.front(), w.Start().q) << "a motion starts where the arm is";
  EXPECT_GE(m.segments[1].achieved_length_m, 0.05);
  // The grasp configuration puts the tool at the grasp.
  const Eigen::Isometry3d X =
      worldmodel::RightArmToolPose(w.Start().torso_m, m.segments[1].path.back());
  EXPECT_TRUE(X.isApprox(m.grasp->X_base_tool, 1e-5));
  // The move is densely free of everything.
  EXPECT_TRUE(DenselyFree(planner.checker(), w.Start(), m.segments[0].path, {}));
}

TEST(PickPlaceTest, TheCanBehindTheBoxNeedsTierTwoAndNamesTheBox) {
  const SwapWorld& w = Swap();
  const PickPlacePlanner planner(w.world);
  const ArmMotion m = planner.PlanPick(w.Start(), "thing0");
  ASSERT_EQ(m.status, MotionStatus::kSolved) << m.reason;
  EXPECT_EQ(m.tier, SuggestionTier::kUnprotectedMovables);
  EXPECT_EQ(m.colliding_objects, std::vector<std::string>{"thing1"});
  // Protecting the box leaves only tier 3, which still names it.
  const ArmMotion p = planner.PlanPick(w.Start(), "thing0", {"thing1"});
  ASSERT_EQ(p.status, MotionStatus::kSolved) << p.reason;
  EXPECT_EQ(p.tier, SuggestionTier::kAnyMovable);
  EXPECT_EQ(p.colliding_objects, std::vector<std::string>{"thing1"});
  EXPECT_THROW(planner.PlanPick(w.Start(), "nothing"), std::invalid_argument);
}

// CheckGraspLines answers for a pick's straight lines as PlanPick finds them, without the move:
// the can deep under the shelf, behind the box. Its steep forward grasp's approach runs into the
// shelf (named in the reason); a flat one works once the box may be passed through, as in tier 2
// of the pick, and not while it counts. The can moved out onto the open table works in its
// steep grasp.
TEST(PickPlaceTest, CheckGraspLinesAnswersForThePicksStraightLines) {
  const SwapWorld& w = Swap();
  const PickPlacePlanner planner(w.world);
  const worldmodel::ObjectModel& can = *w.world.FindObject("thing0");
  const auto grasps = SuggestGrasps(can, w.world);
  const auto named = [&](const std::string& name) -> const Grasp& {
    for (const auto& g : grasps) {
      if (g.name == name) return g;
    }
    throw std::runtime_error("no grasp " + name);
  };
  std::string why;
  EXPECT_EQ(planner.CheckGraspLines(w.Start(), can, named("forward"), {"thing1"}, 2, &why),
            MotionStatus::kTooShort);
  EXPECT_NE(why.find("approach"), std::string::npos) << why;
  EXPECT_NE(why.find("cabinet_shelf0"), std::string::npos) << why;
  const Grasp& flat = named("forward pitch0.15");
  EXPECT_EQ(planner.CheckGraspLines(w.Start(), can, flat, {"thing1"}, 2, &why),
            MotionStatus::kSolved)
      << why;
  const ArmMotion pick = planner.PlanPickWithGrasps(w.Start(), "thing0", {flat});
  ASSERT_EQ(pick.status, MotionStatus::kSolved) << pick.reason;
  EXPECT_EQ(pick.tier, SuggestionTier::kUnprotectedMovables);
  EXPECT_NE(planner.CheckGraspLines(w.Start(), can, flat, {}, 2, &why), MotionStatus::kSolved);
  // On the open table, at park_b.
  Eigen::Isometry3d X = can.cylinder->pose();
  X.translation().head<2>() = w.Region("park_b").box.center().head<2>();
  worldmodel::ObjectModel moved = can;
  moved.cylinder = can.cylinder->TransformedBy(X * can.cylinder->pose().inverse());
  moved.box = can.box.TransformedBy(X * can.cylinder->pose().inverse());
  const auto there = SuggestGrasps(moved, w.world);
  ASSERT_FALSE(there.empty());
  EXPECT_EQ(planner.CheckGraspLines(w.Start(), moved, there.front(), {}, 2, &why),
            MotionStatus::kSolved)
      << why;
}

TEST(PickPlaceTest, PlaceTheBoxInAParkingSpace) {
  const SwapWorld& w = Swap();
  const PickPlacePlanner planner(w.world);
  const ArmMotion pick = planner.PlanPick(w.Start(), "thing1");
  ASSERT_EQ(pick.status, MotionStatus::kSolved) << pick.reason;
  const worldmodel::ObjectModel& box = *w.world.FindObject("thing1");
  RobotState holding = w.HoldingAfter(pick, box);
  const auto targets = planner.SuggestPlacements(box, w.Region("park_a"));
  ASSERT_FALSE(targets.empty());
  // The first placement is the region's centre, the box's bottom on the table.
  const Eigen::Vector3d c = w.Region("park_a").box.center();
  EXPECT_NEAR(targets.front().translation().x(), c.x(), 1e-9);
  EXPECT_NEAR(targets.front().translation().y(), c.y(), 1e-9);
  EXPECT_NEAR(targets.front().translation().z() - box.box.half_extents().z(),
              w.world.table->height_m, 1e-6);
  const ArmMotion place = planner.PlanPlace(holding, targets, "table");
  ASSERT_EQ(place.status, MotionStatus::kSolved) << place.reason;
  ASSERT_EQ(place.segments.size(), 3u);
  EXPECT_EQ(place.segments[2].name, "retreat");
  EXPECT_TRUE(place.segments[0].holding);
  EXPECT_FALSE(place.segments[2].holding);
  // Where the tool ends the approach, the held object sits at the placement.
  const Eigen::Isometry3d X_tool =
      worldmodel::RightArmToolPose(holding.torso_m, place.segments[1].path.back());
  EXPECT_TRUE((X_tool * pick.grasp->X_tool_object).isApprox(place.X_base_object_placed, 1e-5));
  // The retreat leaves the open gripper clear of the box where it now stands.
  const worldmodel::Shape placed = worldmodel::TransformShape(holding.held->shape_tool, X_tool);
  for (const auto& sp :
       worldmodel::RightArmSpheres(holding.torso_m, place.segments[2].path.back())) {
    EXPECT_GT(worldmodel::SignedDistance(placed, sp.centre), sp.radius_m);
  }
  EXPECT_THROW(planner.PlanPlace(w.Start(), targets, "table"), std::invalid_argument);
}

// The lift after a grasp goes straight up where it can (an object slipping out on the way falls
// back where it stood; lifted back and up from near the table's front edge, one fell to the
// floor in trial run 143 of seed 1), and back and up under the shelf, where up is blocked.
TEST(PickPlaceTest, ALiftGoesStraightUpOnTheOpenTableAndBackUnderTheShelf) {
  const auto lift_of = [](const worldmodel::Scene& scene, const std::string& id) {
    const worldmodel::WorldModel world = worldmodel::WorldModelFromScene(scene);
    const PickPlacePlanner planner(world);
    RobotState start;
    start.torso_m = scene.robot.torso_m;
    start.q = scene.robot.right_arm;
    const ArmMotion pick = planner.PlanPick(start, id);
    EXPECT_EQ(pick.status, MotionStatus::kSolved) << pick.reason;
    if (pick.status != MotionStatus::kSolved) return Eigen::Vector3d(0, 0, 0);
    const MotionSegment& lift = pick.segments.back();
    EXPECT_EQ(lift.name, "lift");
    return Eigen::Vector3d(
        worldmodel::RightArmToolPose(start.torso_m, lift.path.back()).translation() -
        worldmodel::RightArmToolPose(start.torso_m, lift.path.front()).translation());
  };
  worldmodel::Scene open = Swap().scene;
  for (auto& o : open.objects) {
    if (o.id != "thing1") continue;
    Eigen::Isometry3d X = worldmodel::PoseOf(o.shape);
    X.translation().head<2>() = Eigen::Vector2d(0.70, -0.55);  // right of the cabinet
    o.shape = worldmodel::WithPose(o.shape, X);
  }
  const Eigen::Vector3d up = lift_of(open, "thing1");
  EXPECT_GE(up.z(), PickPlaceParams{}.depart.min_length_m - 1e-6);
  EXPECT_LT(up.head<2>().norm(), 0.002) << up.transpose();
  const Eigen::Vector3d back = lift_of(Swap().scene, "thing1");  // under the shelf
  EXPECT_LT(back.x(), -0.05) << back.transpose();
  EXPECT_GT(back.z(), 0.03) << back.transpose();
}

// An arm stopped part-way through a place's move leaves the wrist turned: the held box's yaw is
// 80 degrees from where it was picked, and every placement keeping that yaw (or squaring it with
// the region) points the gripper sideways, out of reach (trial run 45 of seed 1: no placement had
// IK). Given the box's pose in the hand, the placements include the box turned so that the
// gripper points from the shoulder towards the region, and one of them is reached.
TEST(PickPlaceTest, AWristTurnedOnTheWayGetsPlacementsTurnedBackTowardsTheRegion) {
  const SwapWorld& w = Swap();
  const PickPlacePlanner planner(w.world);
  const ArmMotion pick = planner.PlanPick(w.Start(), "thing1");
  ASSERT_EQ(pick.status, MotionStatus::kSolved) << pick.reason;
  const worldmodel::ObjectModel& box = *w.world.FindObject("thing1");
  RobotState holding = w.HoldingAfter(pick, box);
  worldmodel::ObjectModel turned = box;
  Eigen::Isometry3d X = box.box.pose();
  X.linear() = Eigen::AngleAxisd(1.4, Eigen::Vector3d::UnitZ()).toRotationMatrix() * X.linear();
  turned.box = worldmodel::OrientedBox(X, box.box.half_extents());
  const worldmodel::Region& park = w.Region("park_a");

  const auto kept = planner.SuggestPlacements(turned, park);
  ASSERT_FALSE(kept.empty());
  const ArmMotion sideways = planner.PlanPlace(holding, kept, "table");
  EXPECT_EQ(sideways.status, MotionStatus::kNoIk) << sideways.reason;

  const auto with_reach = planner.SuggestPlacements(turned, park, pick.grasp->X_tool_object);
  ASSERT_FALSE(with_reach.empty());
  const ArmMotion place = planner.PlanPlace(holding, with_reach, "table");
  ASSERT_EQ(place.status, MotionStatus::kSolved) << place.reason;
  // Where it is set down, the gripper points within 0.6 rad of the way from the shoulder.
  const Eigen::Vector3d pointing =
      (place.X_base_object_placed.linear() * pick.grasp->X_tool_object.linear().transpose()).col(0);
  const Eigen::Vector3d c = place.X_base_object_placed.translation();
  const double away = std::atan2(c.y() - worldmodel::kRightShoulderY, c.x() + 0.05);
  EXPECT_LT(std::abs(std::remainder(std::atan2(pointing.y(), pointing.x()) - away, 2 * M_PI)),
            0.6 + 0.25 + 1e-6);
  // ... and the box is squared with the region (up to the 0.25 rad turns), not left at an odd yaw
  // that no grasp nearest straight ahead takes again.
  EXPECT_LE(std::abs(std::remainder(
                worldmodel::YawOf(place.X_base_object_placed) - worldmodel::YawOf(park.box.pose()),
                M_PI / 2)),
            0.25 + 1e-6);
  // Held as picked, the grasp's pose adds nothing: the same placements.
  const auto as_picked = planner.SuggestPlacements(box, park, pick.grasp->X_tool_object);
  const auto plain = planner.SuggestPlacements(box, park);
  ASSERT_EQ(as_picked.size(), plain.size());
  for (std::size_t i = 0; i < plain.size(); ++i) EXPECT_TRUE(as_picked[i].isApprox(plain[i]));
}

// A parking space is made for the object at one yaw, and checked there for the grasps that fetch
// it again; a box set down in it turned by 0.25 rad had none that fit under the shelf (trial run
// 89 of seed 1). With prefer_region_yaw the first half of the placements keep the space's yaw
// (its box frame, not only up to a quarter turn), and the usual ones follow; without it the box
// as it stands comes first.
TEST(PickPlaceTest, APlacementInAParkingSpaceKeepsTheSpacesYawFirst) {
  const SwapWorld& w = Swap();
  const PickPlacePlanner planner(w.world);
  const worldmodel::ObjectModel& box = *w.world.FindObject("thing1");
  const worldmodel::Region& park_a = w.Region("park_a");
  const auto space_at = [&](double yaw) {
    Eigen::Isometry3d X = park_a.box.pose();
    X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return worldmodel::Region{
        "table(720,-530):thing1", worldmodel::RegionKind::kParking,
        worldmodel::OrientedBox(X, box.box.half_extents() + Eigen::Vector3d::Constant(0.005))};
  };
  const auto off = [](const Eigen::Isometry3d& placed, double yaw) {
    return std::abs(std::remainder(worldmodel::YawOf(placed) - yaw, 2 * M_PI));
  };
  const int half = (planner.params().max_placements + 1) / 2;
  for (const double yaw : {0.4, 1.4}) {  // 1.4: a quarter turn from -0.17, which is not it
    SCOPED_TRACE(yaw);
    const worldmodel::Region space = space_at(yaw);
    const auto preferred = planner.SuggestPlacements(box, space, std::nullopt, true);
    ASSERT_EQ(static_cast<int>(preferred.size()), planner.params().max_placements);
    for (int i = 0; i < half; ++i) EXPECT_LT(off(preferred[i], yaw), 1e-6) << i;
    // The usual ones follow: the box as it stands (yaw 0) among them.
    bool as_it_stands = false;
    for (std::size_t i = half; i < preferred.size(); ++i) {
      as_it_stands = as_it_stands || off(preferred[i], 0.0) < 1e-6;
    }
    EXPECT_TRUE(as_it_stands);
    // Without the preference the box as it stands comes first.
    const auto usual = planner.SuggestPlacements(box, space);
    ASSERT_FALSE(usual.empty());
    EXPECT_LT(off(usual.front(), 0.0), 1e-6);
  }
  // A round object is offered as usual: its yaw changes nothing but the grasp.
  const worldmodel::ObjectModel& can = *w.world.FindObject("thing0");
  const auto can_preferred = planner.SuggestPlacements(can, space_at(0.4), std::nullopt, true);
  const auto can_usual = planner.SuggestPlacements(can, space_at(0.4));
  ASSERT_EQ(can_preferred.size(), can_usual.size());
  for (std::size_t i = 0; i < can_usual.size(); ++i) {
    EXPECT_TRUE(can_preferred[i].isApprox(can_usual[i]));
  }
}

// Closed on an object narrower than perceived, pitched fingers reach below its bottom: setting it
// down on the table they would touch the table. The box here is held as if its bottom were 2.5 cm
// below the grasp (it is 3.75 cm): set down with no release height, every placement collides with
// the table; by default the box is released a few millimetres above the table and drops (trial
// run 48 of seed 1 had no plan for this reason after its second pick).
TEST(PickPlaceTest, FingersReachingBelowTheHeldObjectReleaseItJustAboveTheTable) {
  const SwapWorld& w = Swap();
  const PickPlacePlanner planner(w.world);
  const ArmMotion pick = planner.PlanPick(w.Start(), "thing1");
  ASSERT_EQ(pick.status, MotionStatus::kSolved) << pick.reason;
  worldmodel::ObjectModel low = *w.world.FindObject("thing1");
  const double top = low.box.center().z() + low.box.half_extents().z();
  const double bottom = pick.grasp->X_base_tool.translation().z() - 0.025;
  Eigen::Isometry3d X = low.box.pose();
  X.translation().z() = 0.5 * (top + bottom);
  Eigen::Vector3d half = low.box.half_extents();
  half.z() = 0.5 * (top - bottom);
  low.box = worldmodel::OrientedBox(X, half);
  RobotState holding = w.HoldingAfter(pick, low);
  const auto targets = planner.SuggestPlacements(low, w.Region("park_a"));
  ASSERT_FALSE(targets.empty());

  PickPlaceParams no_release;
  no_release.max_release_height_m = 0.0;
  const PickPlacePlanner strict(w.world, no_release);
  const ArmMotion refused = strict.PlanPlace(holding, targets, "table");
  EXPECT_EQ(refused.status, MotionStatus::kGoalInCollision) << refused.reason;
  EXPECT_NE(refused.reason.find("table"), std::string::npos) << refused.reason;

  const ArmMotion place = planner.PlanPlace(holding, targets, "table");
  ASSERT_EQ(place.status, MotionStatus::kSolved) << place.reason;
  const Eigen::Isometry3d X_tool =
      worldmodel::RightArmToolPose(holding.torso_m, place.segments[1].path.back());
  const Eigen::Isometry3d released = X_tool * worldmodel::PoseOf(holding.held->shape_tool);
  const Eigen::Isometry3d& rests = place.X_base_object_placed;
  EXPECT_NEAR(rests.translation().z() - half.z(), w.world.table->height_m, 1e-6)
      << "it comes to rest on the table";
  const double drop = released.translation().z() - rests.translation().z();
  EXPECT_GT(drop, 0.001);
  EXPECT_LE(drop, planner.params().max_release_height_m + 1e-9);
  EXPECT_NEAR((released.translation() - rests.translation()).head<2>().norm(), 0.0, 1e-6);
  // Released there, the fingers are clear of the table.
  RobotState at = holding;
  at.q = place.segments[1].path.back();
  CollisionQuery q;
  q.arm.ignore_objects = {"thing1"};
  q.held.support_surface = "table";
  q.held.ignore_stereo_points = true;
  EXPECT_FALSE(planner.checker().InCollision(at, q));
}

// The move of a place keeps the held object padded (its pose in the hand is perception's): among
// fixed blocks strewn between the lift and the placement, the move keeps the box almost a padding
// away from every block. (With held_move_padding_m = 0, run alone, this test's move passed closer
// to a block than that; OMPL's paths depend on what ran before in the process, so it is not
// asserted.)
TEST(PickPlaceTest, APlacesMoveKeepsAPaddingAroundTheHeldObject) {
  const SwapWorld& w = Swap();
  const worldmodel::ObjectModel& box = *w.world.FindObject("thing1");
  const PickPlacePlanner base(w.world);
  const ArmMotion pick = base.PlanPick(w.Start(), "thing1");
  ASSERT_EQ(pick.status, MotionStatus::kSolved) << pick.reason;
  RobotState holding = w.HoldingAfter(pick, box);
  const auto targets = base.SuggestPlacements(box, w.Region("park_a"));
  const ArmMotion first = base.PlanPlace(holding, targets, "table");
  ASSERT_EQ(first.status, MotionStatus::kSolved) << first.reason;
  const double pad = base.params().held_move_padding_m;
  ASSERT_GT(pad, 0.0);
  RobotState grown = holding;
  const auto& b = std::get<worldmodel::OrientedBox>(holding.held->shape_tool);
  grown.held->shape_tool =
      worldmodel::OrientedBox(b.pose(), b.half_extents() + Eigen::Vector3d::Constant(0.9 * pad));
  // 2 cm blocks every 7 cm over the held box's way, except where they would touch the grown box
  // at the move's ends.
  const auto box_at = [&](const worldmodel::ArmJoints& q) {
    return worldmodel::TransformShape(grown.held->shape_tool,
                                      worldmodel::RightArmToolPose(holding.torso_m, q));
  };
  const worldmodel::Shape at_start = box_at(first.segments[0].path.front());
  const worldmodel::Shape at_end = box_at(first.segments[0].path.back());
  // ... nor the arm there, nor the arm and box along the approach and the retreat.
  std::vector<worldmodel::RobotSphere> arm_at_ends;
  std::vector<worldmodel::Shape> boxes_kept_clear = {at_start, at_end};
  std::vector<worldmodel::ArmJoints> kept_clear = {first.segments[0].path.front()};
  for (std::size_t i = 1; i < first.segments.size(); ++i) {
    for (const auto& q : first.segments[i].path) {
      kept_clear.push_back(q);
      if (first.segments[i].holding) boxes_kept_clear.push_back(box_at(q));
    }
  }
  for (const auto& q : kept_clear) {
    for (const auto& sp : worldmodel::RightArmSpheres(holding.torso_m, q))
      arm_at_ends.push_back(sp);
  }
  const Eigen::Vector3d a = worldmodel::BoundingBox(at_start).center();
  const Eigen::Vector3d c = worldmodel::BoundingBox(at_end).center();
  const Eigen::Vector3d lo = a.cwiseMin(c) - Eigen::Vector3d::Constant(0.15);
  const Eigen::Vector3d hi = a.cwiseMax(c) + Eigen::Vector3d::Constant(0.15);
  worldmodel::WorldModel world = worldmodel::WorldModelFromScene(w.scene);
  auto known = world.collision_map.known_objects();
  const std::size_t fixed = known.size();
  for (double x = lo.x(); x <= hi.x(); x += 0.12) {
    for (double y = lo.y(); y <= hi.y(); y += 0.12) {
      for (double z = lo.z(); z <= hi.z(); z += 0.12) {
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        X.translation() = Eigen::Vector3d(x, y, z);
        const worldmodel::OrientedBox block(X, Eigen::Vector3d::Constant(0.01));
        if (std::any_of(boxes_kept_clear.begin(), boxes_kept_clear.end(), [&](const auto& s) {
              return worldmodel::Overlaps(worldmodel::Shape(block), s, 0.03);
            })) {
          continue;
        }
        if (std::any_of(arm_at_ends.begin(), arm_at_ends.end(), [&](const auto& sp) {
              return block.SignedDistance(sp.centre) < sp.radius_m + 0.03;
            })) {
          continue;
        }
        known.push_back(
            {"block" + std::to_string(known.size()), worldmodel::KnownKind::kObject, block, false});
      }
    }
  }
  ASSERT_GT(known.size(), fixed + 20);
  world.collision_map.SetKnownObjects(known);
  CollisionQuery move_q;
  move_q.arm.ignore_objects = {"thing1"};
  const PickPlacePlanner planner(world);
  const ArmMotion m = planner.PlanPlace(holding, targets, "table");
  ASSERT_EQ(m.status, MotionStatus::kSolved) << m.reason;
  EXPECT_TRUE(PathIsValid(planner.checker(), grown, m.segments[0].path, move_q, 0.005));
}

TEST(TrajectoryValidityTest, SweptVolumeNamesTheBlockerAndCaches) {
  const SwapWorld& w = Swap();
  const PickPlacePlanner planner(w.world);
  const ArmMotion m = planner.PlanPick(w.Start(), "thing0");
  ASSERT_EQ(m.status, MotionStatus::kSolved) << m.reason;
  TrajectoryValidity validity(w.world.collision_map, 1);
  const ArmPath approach = m.segments[1].path;
  RobotState like = w.Start();
  const SweptOverlaps& o = validity.Overlaps(like, approach, w.regions);
  // Reaching for the can passes through the box and both goal locations.
  EXPECT_NE(std::find(o.objects.begin(), o.objects.end(), "thing1"), o.objects.end());
  EXPECT_NE(std::find(o.regions.begin(), o.regions.end(), "loc_front"), o.regions.end());
  EXPECT_NE(std::find(o.regions.begin(), o.regions.end(), "loc_back"), o.regions.end());
  EXPECT_EQ(std::find(o.regions.begin(), o.regions.end(), "park_b"), o.regions.end());
  EXPECT_EQ(validity.cache_misses(), 1u);
  validity.Overlaps(like, approach, w.regions);
  EXPECT_EQ(validity.cache_hits(), 1u);
  validity.Reset(2);
  validity.Overlaps(like, approach, w.regions);
  EXPECT_EQ(validity.cache_misses(), 2u);
}

}  // namespace
}  // namespace pickplace::planning::motion
