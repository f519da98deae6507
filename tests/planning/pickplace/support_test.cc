// The parts of the world by their kind, not their names: every solid of the scene and every part
// of the world model's cabinet says what it is, and the support under a region is found by kind:
// the table (for a region on it, and in the cabinet's bottom compartment, which stands on it) or
// the shelf whose top the region's floor lies on.
#include <map>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "planning/pickplace/domain.h"
#include "tests/planning/pickplace/swap_world.h"
#include "worldmodel/scene.h"
#include "worldmodel/world_from_scene.h"
#include "worldmodel/world_model.h"

namespace pickplace::planning::pickplace {
namespace {

using testing::MakeWorld;
using testing::SwapScene;
using worldmodel::PartKind;

// The swap scene's parts (no cabinet back) and the kind each must carry.
const std::map<std::string, PartKind>& SwapPartKinds() {
  static const std::map<std::string, PartKind> kinds = {{"table_top", PartKind::kTableTop},
                                                        {"table_leg0", PartKind::kTableLeg},
                                                        {"table_leg1", PartKind::kTableLeg},
                                                        {"table_leg2", PartKind::kTableLeg},
                                                        {"table_leg3", PartKind::kTableLeg},
                                                        {"cabinet_left", PartKind::kCabinetLeft},
                                                        {"cabinet_right", PartKind::kCabinetRight},
                                                        {"cabinet_top", PartKind::kCabinetTop},
                                                        {"cabinet_shelf0", PartKind::kCabinetShelf},
                                                        {"thing0", PartKind::kObject},
                                                        {"thing1", PartKind::kObject},
                                                        {"book0", PartKind::kObject},
                                                        {"book1", PartKind::kObject},
                                                        {"book2", PartKind::kObject}};
  return kinds;
}

TEST(PartKindTest, EverySolidOfTheSceneSaysWhatItIs) {
  const auto solids = worldmodel::SceneSolids(SwapScene());
  ASSERT_EQ(solids.size(), SwapPartKinds().size());
  for (const auto& s : solids) {
    ASSERT_EQ(SwapPartKinds().count(s.id), 1u) << s.id;
    EXPECT_EQ(s.part, SwapPartKinds().at(s.id)) << s.id;
  }
}

TEST(PartKindTest, TheWorldModelsCabinetPartsKeepTheirKinds) {
  const worldmodel::WorldModel world = worldmodel::WorldModelFromScene(SwapScene());
  ASSERT_TRUE(world.cabinet.has_value());
  ASSERT_EQ(world.cabinet->parts.size(), 4u);
  for (const auto& part : world.cabinet->parts) {
    ASSERT_EQ(SwapPartKinds().count(part.id), 1u) << part.id;
    EXPECT_EQ(part.kind, SwapPartKinds().at(part.id)) << part.id;
  }
  // An object standing on the shelf is supported by it (WorldModelFromScene finds shelves by
  // kind too).
  auto scene = SwapScene();
  for (auto& o : scene.objects) {
    if (o.id != "thing1") continue;
    Eigen::Isometry3d X = worldmodel::PoseOf(o.shape);
    X.translation().z() = 0.75 + 0.27 + 0.0375;  // on the shelf's top (0.27 above the table)
    o.shape = worldmodel::WithPose(o.shape, X);
  }
  const worldmodel::WorldModel on_shelf = worldmodel::WorldModelFromScene(scene);
  EXPECT_EQ(on_shelf.FindObject("thing1")->support, "cabinet_shelf0");
  EXPECT_EQ(on_shelf.FindObject("thing0")->support, "table");
}

const worldmodel::CabinetPart& Shelf(const worldmodel::WorldModel& world) {
  for (const auto& part : world.cabinet->parts) {
    if (part.id == "cabinet_shelf0") return part;
  }
  throw std::logic_error("the swap scene has a shelf");
}

// An 8 x 9 x 9 cm region over the shelf's centre, its floor `lift_m` above the shelf's top.
worldmodel::Region OnTheShelf(const worldmodel::WorldModel& world, double lift_m) {
  const worldmodel::CabinetPart& shelf = Shelf(world);
  Eigen::Isometry3d X = shelf.box.pose();
  X.translation().z() = shelf.box.center().z() + shelf.box.half_extents().z() + lift_m + 0.045;
  return {"on_shelf", worldmodel::RegionKind::kOther,
          worldmodel::OrientedBox(X, Eigen::Vector3d(0.04, 0.045, 0.045))};
}

TEST(SupportUnderTest, TheTableTheCabinetsBottomAndTheShelf) {
  const auto w = MakeWorld(SwapScene());
  EXPECT_EQ(SupportUnder(*w, *w->FindRegion("park_a")), "table") << "on the table";
  EXPECT_EQ(SupportUnder(*w, *w->FindRegion("loc_back")), "table") << "in the cabinet's bottom";
  EXPECT_EQ(SupportUnder(*w, *w->FindRegion("loc_front")), "table") << "in the cabinet's bottom";
  EXPECT_EQ(SupportUnder(*w, OnTheShelf(w->model(), 0.0)), "cabinet_shelf0");
  EXPECT_EQ(SupportUnder(*w, OnTheShelf(w->model(), 0.008)), "cabinet_shelf0") << "within 1 cm";
  EXPECT_EQ(SupportUnder(*w, OnTheShelf(w->model(), 0.02)), "table") << "floating above it";
  // At the shelf's height but beside the cabinet: nothing under it but the table.
  worldmodel::Region beside = OnTheShelf(w->model(), 0.0);
  Eigen::Isometry3d X = beside.box.pose();
  X.translation().y() = w->FindRegion("park_b")->box.center().y();
  beside.box = worldmodel::OrientedBox(X, beside.box.half_extents());
  EXPECT_EQ(SupportUnder(*w, beside), "table");
}

// The shelf is found by its kind: renamed (as a perceived cabinet might name it) it is still the
// support; a part of another kind at the same place is not.
TEST(SupportUnderTest, AShelfIsFoundByItsKindNotItsName) {
  worldmodel::WorldModel world = worldmodel::WorldModelFromScene(SwapScene());
  const worldmodel::Region region = OnTheShelf(world, 0.0);
  for (auto& part : world.cabinet->parts) {
    if (part.kind == PartKind::kCabinetShelf) part.id = "middle_board";
  }
  EXPECT_EQ(worldmodel::SupportUnder(world, region), "middle_board");
  for (auto& part : world.cabinet->parts) {
    if (part.id == "middle_board") {
      part.id = "cabinet_shelf0";
      part.kind = PartKind::kOther;
    }
  }
  EXPECT_EQ(worldmodel::SupportUnder(world, region), "table");
}

}  // namespace
}  // namespace pickplace::planning::pickplace
