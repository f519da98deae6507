// Parking spaces on the swap scene: inside the table, sized by the object's own box, clear of
// the protected regions and of everything in the map, farthest from the other objects first,
// reachable (checked independently: a collision-free IK solution of a grasp there, by brute force
// over all grasps and solutions).
#include "planning/pickplace/parking.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "planning/motion/grasps.h"
#include "tests/planning/pickplace/swap_world.h"
#include "worldmodel/overlap.h"
#include "worldmodel/pose.h"
#include "worldmodel/robot/pr2_model.h"

namespace pickplace::planning::pickplace {
namespace {

using testing::HoldingAtLiftEnd;
using testing::MakeWorld;
using testing::SwapScene;

bool ReachableByBruteForce(const PickPlaceWorld& w, const worldmodel::ObjectModel& at) {
  motion::CollisionQuery q;
  q.arm.ignore_objects = {at.id};
  motion::RobotState s = w.robot().arm;
  s.gripper_opening_m = worldmodel::kGripperMaxOpening;
  for (const auto& g : motion::SuggestGrasps(at, w.model())) {
    for (const auto& sol : w.planner().ik().Solve(s.torso_m, g.X_base_tool)) {
      s.q = sol;
      if (!w.planner().checker().InCollision(s, q)) return true;
    }
  }
  return false;
}

TEST(ParkingTest, SpacesAreOnTheTableSizedClearAndReachable) {
  const auto w = MakeWorld(SwapScene());
  for (const char* id : {"thing0", "thing1"}) {
    const worldmodel::ObjectModel& object = *w->model().FindObject(id);
    const std::vector<Zone> avoid = {Zone::Named("loc_back"), Zone::Named("loc_front")};
    ParkingParams params;
    const auto spaces = SuggestParkingSpaces(*w, object, avoid, params);
    ASSERT_GE(spaces.size(), 2u) << id;
    EXPECT_EQ(spaces.size(), static_cast<std::size_t>(params.spots.max_candidates));
    // Farthest from the other movable object first, in steps of spread_step_m.
    const worldmodel::ObjectModel& other =
        *w->model().FindObject(id == std::string("thing0") ? "thing1" : "thing0");
    const auto spread = [&](const worldmodel::Region& s) {
      const double d = (s.box.center().head<2>() - other.box.center().head<2>()).norm();
      return static_cast<int>(
          std::floor(std::min(d, params.spots.spread_cap_m) / params.spots.spread_step_m + 1e-9));
    };
    for (std::size_t i = 1; i < spaces.size(); ++i) {
      EXPECT_GE(spread(spaces[i - 1]), spread(spaces[i]))
          << spaces[i - 1].name << " " << spaces[i].name;
    }
    const worldmodel::TableModel& table = *w->model().table;
    for (const auto& s : spaces) {
      EXPECT_EQ(s.kind, worldmodel::RegionKind::kParking);
      // Sized by the object's own box (plus the margin), not a fixed 3 x 3 x 30 cm box.
      EXPECT_NEAR(s.box.half_extents().x(), object.box.half_extents().x() + params.space.margin_m,
                  1e-9);
      EXPECT_NEAR(s.box.half_extents().y(), object.box.half_extents().y() + params.space.margin_m,
                  1e-9);
      // Its floor on the table top, its footprint inside the table top.
      EXPECT_NEAR(s.box.center().z() - s.box.half_extents().z(), table.height_m, 1e-6) << s.name;
      for (const auto& c : s.box.Corners()) {
        const Eigen::Vector3d p = table.top.pose().inverse() * c;
        EXPECT_LE(std::abs(p.x()), table.top.half_extents().x()) << s.name;
        EXPECT_LE(std::abs(p.y()), table.top.half_extents().y()) << s.name;
      }
      // Clear of the protected regions, of the other object and of the cabinet and books.
      for (const auto& z : avoid) {
        EXPECT_FALSE(worldmodel::Overlaps(s.box, z.RegionIn(*w).box)) << s.name << " " << z.name();
      }
      for (const auto& o : w->model().objects) {
        EXPECT_FALSE(worldmodel::Overlaps(o.shape(), worldmodel::Shape(s.box))) << s.name << o.id;
      }
      for (const auto& part : w->model().cabinet->parts) {
        EXPECT_FALSE(worldmodel::Overlaps(part.box, s.box)) << s.name << " " << part.id;
      }
      // Reachable, by an independent brute-force check over every grasp and IK solution, with
      // the object as the space has it (turned about the vertical where it must be).
      Eigen::Isometry3d X = motion::ObjectPose(object);
      const double turn = worldmodel::YawOf(s.box.pose()) - worldmodel::YawOf(object.box.pose());
      EXPECT_LE(std::abs(std::remainder(turn, 2 * M_PI)), 1.2) << s.name;
      X.linear() =
          Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()).toRotationMatrix() * X.linear();
      X.translation().head<2>() = s.box.center().head<2>();
      X.translation().z() +=
          table.height_m - (object.box.center().z() - object.box.half_extents().z());
      EXPECT_TRUE(ReachableByBruteForce(*w, MovedObject(object, X))) << s.name;
    }
  }
}

// Under the shelf, beside the goal regions, 12 cm is free above an object: the can may be parked
// there (round_headroom_m), the box may not (headroom_m).
TEST(ParkingTest, ARoundObjectMayBeParkedInTheCompartmentBesideTheGoalRegions) {
  const auto w = MakeWorld(SwapScene());
  const std::vector<Zone> avoid = {Zone::Named("loc_back"), Zone::Named("loc_front")};
  const worldmodel::CabinetModel& cabinet = *w->model().cabinet;
  const auto in_cabinet = [&](const worldmodel::Region& s) {
    for (const auto& part : cabinet.parts) {
      if (part.kind != worldmodel::PartKind::kCabinetShelf) continue;
      const Eigen::Vector3d p = part.box.pose().inverse() * s.box.center();
      if (std::abs(p.x()) < part.box.half_extents().x() &&
          std::abs(p.y()) < part.box.half_extents().y() && p.z() < 0) {
        return true;
      }
    }
    return false;
  };
  const auto count_inside = [&](const char* id, const ParkingParams& params) {
    int inside = 0;
    for (const auto& s : SuggestParkingSpaces(*w, *w->model().FindObject(id), avoid, params)) {
      if (!in_cabinet(s)) continue;
      ++inside;
      for (const auto& part : cabinet.parts) {
        EXPECT_FALSE(worldmodel::Overlaps(part.box, s.box)) << s.name << " " << part.id;
      }
      for (const auto& z : avoid) {
        EXPECT_FALSE(worldmodel::Overlaps(s.box, z.RegionIn(*w).box)) << s.name << " " << z.name();
      }
    }
    return inside;
  };
  ParkingParams all;
  all.spots.max_candidates = 1000;
  EXPECT_GT(count_inside("thing0", all), 0);
  EXPECT_EQ(count_inside("thing1", all), 0);
  ParkingParams same = all;
  same.room.round_headroom_m = same.room.headroom_m;
  EXPECT_EQ(count_inside("thing0", same), 0);
}

TEST(ParkingTest, ProtectedRegionsAndPutBackFirst) {
  const auto w = MakeWorld(SwapScene());
  const worldmodel::ObjectModel& box = *w->model().FindObject("thing1");
  // Protecting park_a (a parking space the goal holds for another object) keeps every space
  // clear of it, and the first one well away from it.
  const worldmodel::Region& park_a = *w->FindRegion("park_a");
  const auto spaces = SuggestParkingSpaces(*w, box, {Zone::Named("park_a")});
  ASSERT_FALSE(spaces.empty());
  EXPECT_GE((spaces[0].box.center() - park_a.box.center()).head<2>().norm(), 0.15)
      << spaces[0].name;
  for (const auto& s : spaces) {
    EXPECT_FALSE(worldmodel::Overlaps(s.box, park_a.box, 0.02)) << s.name;
  }
  // A recorded pose comes first ("back where it was"), at that pose.
  Eigen::Isometry3d from = motion::ObjectPose(box);
  from.translation() = Eigen::Vector3d(0.72, -0.60, from.translation().z() - 0.0375 + 0.0375);
  from.translation().z() = w->model().table->height_m + box.box.half_extents().z();
  const auto back = SuggestParkingSpaces(*w, box, {}, {}, from);
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(back[0].name, "from(720,-600):thing1");
  EXPECT_NEAR((back[0].box.center().head<2>() - from.translation().head<2>()).norm(), 0.0, 1e-9);
  // No table, no parking.
  auto scene = SwapScene();
  auto world = worldmodel::WorldModelFromScene(scene);
  world.table.reset();
  PickPlaceWorld tableless(std::move(world), worldmodel::RegionsInBase(scene), w->robot(), {}, 2);
  EXPECT_THROW(ParkingSpaceGenerator(tableless, box, {}), std::invalid_argument);
}

// The box's yaw in each space, less its yaw where it stands (radians, in (-pi, pi]).
std::vector<double> TurnsOf(const std::vector<worldmodel::Region>& spaces,
                            const worldmodel::ObjectModel& object) {
  std::vector<double> turns;
  for (const auto& s : spaces) {
    turns.push_back(std::remainder(
        worldmodel::YawOf(s.box.pose()) - worldmodel::YawOf(object.box.pose()), 2 * M_PI));
  }
  return turns;
}

// Where the box cannot be set down as it stands, it is turned to face away from the right
// shoulder (turns.face_shoulder); without that, or when only round objects may turn
// (turns.turn_round_objects_only), every space keeps the box's own yaw.
TEST(ParkingTest, ObjectsAreTurnedToFaceAwayFromTheShoulder) {
  const auto w = MakeWorld(SwapScene());
  const worldmodel::ObjectModel& box = *w->model().FindObject("thing1");
  const std::vector<Zone> avoid = {Zone::Named("loc_back"), Zone::Named("loc_front")};
  ParkingParams params;
  params.spots.max_candidates = 40;
  int turned = 0;
  for (const double turn : TurnsOf(SuggestParkingSpaces(*w, box, avoid, params), box)) {
    if (std::abs(turn) > 1e-6) {
      ++turned;
      EXPECT_GE(std::abs(turn), params.turns.min_turn_rad - 1e-9);
    }
  }
  EXPECT_GT(turned, 0);
  ParkingParams straight = params;
  straight.turns.face_shoulder = false;
  const auto unturned = SuggestParkingSpaces(*w, box, avoid, straight);
  EXPECT_FALSE(unturned.empty());
  for (const double turn : TurnsOf(unturned, box)) EXPECT_NEAR(turn, 0.0, 1e-6);
  ParkingParams round_only = params;
  round_only.turns.turn_round_objects_only = true;
  const auto boxes_unturned = SuggestParkingSpaces(*w, box, avoid, round_only);
  EXPECT_FALSE(boxes_unturned.empty());
  for (const double turn : TurnsOf(boxes_unturned, box)) EXPECT_NEAR(turn, 0.0, 1e-6);
}

// A held object is set down in its held grasp and picked up again in a fresh one: a spot needs
// both. With no fresh grasp to try (reach_grasps 0), the held box gets no spot; with them, every
// spot it gets has a fresh grasp the arm reaches.
TEST(ParkingTest, AHeldObjectIsParkedOnlyWhereAFreshGraspReachesItToo) {
  const auto w = MakeWorld(SwapScene());
  const motion::ArmMotion pick = w->planner().PlanPick(w->robot().arm, "thing1");
  ASSERT_EQ(pick.status, motion::MotionStatus::kSolved) << pick.reason;
  const auto holding = MakeWorld(SwapScene(), {}, HoldingAtLiftEnd(*w, "thing1", pick));
  const worldmodel::ObjectModel& box = *holding->model().FindObject("thing1");
  const std::vector<Zone> avoid = {Zone::Named("loc_back"), Zone::Named("loc_front")};
  const auto spaces = SuggestParkingSpaces(*holding, box, avoid);
  ASSERT_FALSE(spaces.empty());
  for (const auto& s : spaces) {
    worldmodel::ObjectModel there = box;
    Eigen::Isometry3d X = motion::ObjectPose(box);
    X.translation() = s.box.center();
    X.translation().z() = holding->model().table->height_m + box.box.half_extents().z();
    there.box = worldmodel::OrientedBox(X, box.box.half_extents());
    EXPECT_TRUE(ReachableByBruteForce(*w, there)) << s.name;
  }
  ParkingParams no_fresh_grasp;
  no_fresh_grasp.fetch.reach_grasps = 0;
  EXPECT_TRUE(SuggestParkingSpaces(*holding, box, avoid, no_fresh_grasp).empty());
}

// True when the segment from a to b passes through the box (slab test in the box's frame).
bool SegmentHitsBox(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                    const worldmodel::OrientedBox& box) {
  const Eigen::Vector3d p = box.pose().inverse() * a;
  const Eigen::Vector3d d = box.pose().linear().transpose() * (b - a);
  const Eigen::Vector3d he = box.half_extents();
  double t0 = 0.0, t1 = 1.0;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-12) {
      if (std::abs(p[i]) > he[i]) return false;
      continue;
    }
    double lo = (-he[i] - p[i]) / d[i], hi = (he[i] - p[i]) / d[i];
    if (lo > hi) std::swap(lo, hi);
    t0 = std::max(t0, lo);
    t1 = std::min(t1, hi);
    if (t0 > t1) return false;
  }
  return true;
}

// Seen from the camera pointed at it, the object's top centre is behind no cabinet part.
bool TopSeenPastTheCabinet(const PickPlaceWorld& w, const worldmodel::Region& space) {
  const double torso = w.robot().arm.torso_m;
  const Eigen::Vector3d top =
      space.box.center() + Eigen::Vector3d(0, 0, space.box.half_extents().z() - 0.003);
  const auto [pan, tilt] = worldmodel::HeadAnglesToLookAt(torso, space.box.center());
  const Eigen::Vector3d eye = worldmodel::NarrowStereoOpticalPose(torso, pan, tilt).translation();
  for (const auto& part : w.model().cabinet->parts) {
    if (SegmentHitsBox(eye, top, part.box)) return false;
  }
  return true;
}

// A parked object must be seen again: spots behind the cabinet's right wall (reachable, free,
// on the table) are offered without the line-of-sight test and turned down with it.
TEST(ParkingTest, SpotsHiddenFromTheCameraAreTurnedDown) {
  const auto w = MakeWorld(SwapScene());
  const worldmodel::ObjectModel& can = *w->model().FindObject("thing0");
  const std::vector<Zone> avoid = {Zone::Named("loc_back"), Zone::Named("loc_front")};
  ParkingParams params;
  params.spots.max_candidates = 400;
  params.spots.named_parking_first = false;
  params.sight.require_line_of_sight = false;
  int hidden = 0;
  for (const auto& s : SuggestParkingSpaces(*w, can, avoid, params)) {
    hidden += TopSeenPastTheCabinet(*w, s) ? 0 : 1;
  }
  EXPECT_GT(hidden, 0) << "the scene has reachable spots behind the cabinet";

  params.sight.require_line_of_sight = true;
  ParkingSpaceGenerator seeing(*w, can, avoid, params);
  int offered = 0;
  while (auto s = seeing.Next()) {
    ++offered;
    EXPECT_TRUE(TopSeenPastTheCabinet(*w, *s)) << s->name;
  }
  EXPECT_GT(offered, 0);
  EXPECT_GT(seeing.rejected().out_of_sight, 0);
}

// With a fit required, a spot passes only when a forward grasp the fit accepts reaches the object
// there; no accepted grasp at all rejects every spot, and says so.
TEST(ParkingTest, RequireFittingGraspKeepsOnlySpotsReachedByAFittingGrasp) {
  const auto w = MakeWorld(SwapScene());
  const worldmodel::ObjectModel& box = *w->model().FindObject("thing1");
  const std::vector<Zone> avoid = {Zone::Named("loc_back"), Zone::Named("loc_front")};
  ParkingParams params;

  ParkingSpaceGenerator none(*w, box, avoid, params);
  int asked = 0;
  none.RequireFittingGrasp([&](const worldmodel::ObjectModel&, const motion::Grasp&) {
    ++asked;
    return false;
  });
  EXPECT_FALSE(none.Next().has_value());
  EXPECT_GT(asked, 0);
  EXPECT_GT(none.rejected().no_fitting_grasp, 0);
  EXPECT_EQ(none.rejected().unreachable, 0) << "no grasp was tried, so none failed to reach";

  // Only the flattest forward grasps fit: every spot offered is reached by one of them.
  const auto flat = [](const motion::Grasp& g) {
    return g.name.rfind("forward pitch0.15", 0) == 0;
  };
  ParkingSpaceGenerator some(*w, box, avoid, params);
  some.RequireFittingGrasp(
      [&](const worldmodel::ObjectModel&, const motion::Grasp& g) { return flat(g); });
  int offered = 0;
  while (auto spot = some.Next()) {
    ++offered;
    const worldmodel::TableModel& table = *w->model().table;
    Eigen::Isometry3d X = motion::ObjectPose(box);
    const double turn = worldmodel::YawOf(spot->box.pose()) - worldmodel::YawOf(box.box.pose());
    X.linear() = Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()).toRotationMatrix() * X.linear();
    X.translation().head<2>() = spot->box.center().head<2>();
    X.translation().z() += table.height_m - (box.box.center().z() - box.box.half_extents().z());
    const worldmodel::ObjectModel at = MovedObject(box, X);
    motion::CollisionQuery q;
    q.arm.ignore_objects = {box.id};
    q.arm.ignore_stereo_points = true;
    motion::RobotState s = w->robot().arm;
    s.gripper_opening_m = worldmodel::kGripperMaxOpening;
    bool reached = false;
    for (const auto& g : motion::SuggestGrasps(at, w->model())) {
      if (!flat(g)) continue;
      for (const auto& sol : w->planner().ik().Solve(s.torso_m, g.X_base_tool)) {
        s.q = sol;
        reached = reached || !w->planner().checker().InCollision(s, q);
      }
    }
    EXPECT_TRUE(reached) << spot->name;
  }
  EXPECT_GT(offered, 0);
}

// At the edge of what the IK test accepts a pick can still fail on its straight lines: the box
// put back at (0.72, -0.60) has IK for its two forward grasps nearest straight ahead, but each
// one's approach switches IK branch after 2 cm. With the pick's lines checked
// (check_grasp_lines) that spot is turned down for those two grasps; every space offered has a
// fresh grasp whose lines work.
TEST(ParkingTest, ASpotIsFetchableOnlyWhereThePicksStraightLinesWork) {
  const auto w = MakeWorld(SwapScene());
  const worldmodel::ObjectModel& box = *w->model().FindObject("thing1");
  Eigen::Isometry3d from = motion::ObjectPose(box);
  from.translation() = Eigen::Vector3d(0.72, -0.60, 0.0);
  from.translation().z() = w->model().table->height_m + box.box.half_extents().z();
  ParkingParams params;
  params.fetch.reach_grasps = 2;
  params.fetch.check_grasp_lines = false;
  const auto ik_only = SuggestParkingSpaces(*w, box, {}, params, from);
  ASSERT_FALSE(ik_only.empty());
  EXPECT_EQ(ik_only.front().name, "from(720,-600):thing1");
  params.fetch.check_grasp_lines = true;
  const auto lines = SuggestParkingSpaces(*w, box, {}, params, from);
  ASSERT_FALSE(lines.empty());
  EXPECT_NE(lines.front().name, "from(720,-600):thing1");
  for (const auto& space : lines) {
    Eigen::Isometry3d X = motion::ObjectPose(box);
    X.linear() = space.box.pose().linear();
    X.translation() = space.box.center();
    X.translation().z() = w->model().table->height_m + box.box.half_extents().z();
    const worldmodel::ObjectModel there = MovedObject(box, X);
    bool fetchable = false;
    for (const auto& g : motion::SuggestGrasps(there, w->model())) {
      if (g.name.rfind("forward", 0) != 0) continue;
      fetchable = fetchable || w->planner().CheckGraspLines(w->robot().arm, there, g, {"thing1"}) ==
                                   motion::MotionStatus::kSolved;
    }
    EXPECT_TRUE(fetchable) << space.name;
  }
}

// At the same spot the box's grasp 'forward+1.5cm' has IK, but the approach from each of its three
// IK solutions nearest the arm switches IK branch; a pick tries each grasp again with farther
// solutions (extra_ik_solutions), and one of those works.
TEST(ParkingTest, APickTriesFartherIkSolutionsWhenTheNearestFail) {
  auto scene = SwapScene();
  for (auto& o : scene.objects) {
    if (o.id != "thing1") continue;
    Eigen::Isometry3d X = worldmodel::PoseOf(o.shape);
    X.translation().head<2>() = Eigen::Vector2d(0.72, -0.60);
    o.shape = worldmodel::WithPose(o.shape, X);
  }
  const auto w = MakeWorld(scene);
  const worldmodel::ObjectModel& box = *w->model().FindObject("thing1");
  std::vector<motion::Grasp> grasp;
  for (const auto& g : motion::SuggestGrasps(box, w->model())) {
    if (g.name == "forward+1.5cm") grasp.push_back(g);
  }
  ASSERT_EQ(grasp.size(), 1u);
  motion::PickPlaceParams nearest = w->motion_params();
  nearest.extra_ik_solutions = 0;
  const motion::ArmMotion near = motion::PickPlacePlanner(w->model(), nearest)
                                     .PlanPickWithGrasps(w->robot().arm, "thing1", grasp);
  EXPECT_EQ(near.status, motion::MotionStatus::kTooShort);
  EXPECT_NE(near.reason.find("IK branch switch"), std::string::npos) << near.reason;
  motion::PickPlaceParams farther = w->motion_params();
  ASSERT_GT(farther.extra_ik_solutions, 0);
  const motion::ArmMotion far = motion::PickPlacePlanner(w->model(), farther)
                                    .PlanPickWithGrasps(w->robot().arm, "thing1", grasp);
  ASSERT_EQ(far.status, motion::MotionStatus::kSolved) << far.reason;
  EXPECT_EQ(far.grasp->name, "forward+1.5cm");
}

// park_a, 7.5 cm right of the cabinet's right wall: the box is fetchable there, but not 5 mm off
// it (a box parked there and seen 5 mm nearer the wall is reached by no grasp, all touch the
// wall). With fetch_margin_m the spot is turned down; farther out it is kept.
TEST(ParkingTest, ASpotStaysFetchableWithTheObjectAFewMillimetresOff) {
  const auto w = MakeWorld(SwapScene());
  const worldmodel::ObjectModel& box = *w->model().FindObject("thing1");
  const auto box_at = [&](double x, double y) {
    Eigen::Isometry3d X = motion::ObjectPose(box);
    X.translation() =
        Eigen::Vector3d(x, y, w->model().table->height_m + box.box.half_extents().z());
    return X;
  };
  const auto first_spot = [&](double x, double y, double margin) {
    ParkingParams params;
    params.spots.max_candidates = 1;
    params.fetch.fetch_margin_m = margin;
    const auto spaces = SuggestParkingSpaces(*w, box, {}, params, box_at(x, y));
    return spaces.empty() ? std::string("none") : spaces.front().name;
  };
  const double margin = ParkingParams().fetch.fetch_margin_m;
  ASSERT_GE(margin, 0.005);
  const auto offs = {Eigen::Vector2d(margin, 0), Eigen::Vector2d(-margin, 0),
                     Eigen::Vector2d(0, margin), Eigen::Vector2d(0, -margin)};
  const auto fetchable_off = [&](double x, double y) {
    int n = 0;
    for (const Eigen::Vector2d& d : offs) {
      const std::string name = "from(" + std::to_string(std::lround((x + d.x()) * 1000)) + "," +
                               std::to_string(std::lround((y + d.y()) * 1000)) + "):thing1";
      n += first_spot(x + d.x(), y + d.y(), 0.0) == name;
    }
    return n;
  };
  // At park_a: fetchable at the spot, not at every spot the margin off.
  EXPECT_EQ(first_spot(0.72, -0.53, 0.0), "from(720,-530):thing1");
  EXPECT_LT(fetchable_off(0.72, -0.53), 4);
  const std::string with_margin = first_spot(0.72, -0.53, margin);
  EXPECT_NE(with_margin, "from(720,-530):thing1");
  EXPECT_NE(with_margin, "park_a:thing1");
  // 3 cm farther from the wall: fetchable the margin off each way, and kept.
  EXPECT_EQ(fetchable_off(0.72, -0.56), 4);
  EXPECT_EQ(first_spot(0.72, -0.56, margin), "from(720,-560):thing1");
}

}  // namespace
}  // namespace pickplace::planning::pickplace
