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
    EXPECT_EQ(spaces.size(), static_cast<std::size_t>(params.max_candidates));
    // Farthest from the other movable object first, in steps of spread_step_m.
    const worldmodel::ObjectModel& other =
        *w->model().FindObject(id == std::string("thing0") ? "thing1" : "thing0");
    const auto spread = [&](const worldmodel::Region& s) {
      const double d = (s.box.center().head<2>() - other.box.center().head<2>()).norm();
      return static_cast<int>(
          std::floor(std::min(d, params.spread_cap_m) / params.spread_step_m + 1e-9));
    };
    for (std::size_t i = 1; i < spaces.size(); ++i) {
      EXPECT_GE(spread(spaces[i - 1]), spread(spaces[i]))
          << spaces[i - 1].name << " " << spaces[i].name;
    }
    const worldmodel::TableModel& table = *w->model().table;
    for (const auto& s : spaces) {
      EXPECT_EQ(s.kind, worldmodel::RegionKind::kParking);
      // Sized by the object's own box (plus the margin), not a fixed 3 x 3 x 30 cm box.
      EXPECT_NEAR(s.box.half_extents().x(), object.box.half_extents().x() + params.margin_m, 1e-9);
      EXPECT_NEAR(s.box.half_extents().y(), object.box.half_extents().y() + params.margin_m, 1e-9);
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

}  // namespace
}  // namespace pickplace::planning::pickplace
