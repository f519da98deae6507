#include "worldmodel/scene.h"

#include <gtest/gtest.h>

#include "worldmodel/overlap.h"
#include "worldmodel/pose.h"

namespace pickplace::worldmodel {
namespace {

TableSpec Table() {
  TableSpec t;
  t.X_world_table = MakePose(1.0, 0.0, 0.735, 0, 0, 0.3);
  t.size = {0.8, 1.2, 0.03};
  t.leg_width_m = 0.05;
  return t;
}

CabinetSpec Cabinet() {
  CabinetSpec c;
  c.X_world_cabinet = MakePose(0.8, -0.1, 0.75);
  c.outer_size = {0.33, 0.6, 0.5};
  c.wall_thickness_m = 0.03;
  c.shelf_heights_m = {0.27};
  return c;
}

double MinZ(const Solid& s) { return Support(s.shape, -Eigen::Vector3d::UnitZ()).z(); }
double MaxZ(const Solid& s) { return Support(s.shape, Eigen::Vector3d::UnitZ()).z(); }

TEST(SceneTest, TableIsATopOnFourLegsThatReachTheFloor) {
  const auto solids = TableSolids(Table());
  ASSERT_EQ(solids.size(), 5u);
  EXPECT_EQ(solids[0].id, "table_top");
  EXPECT_NEAR(MaxZ(solids[0]), 0.75, 1e-12);
  EXPECT_NEAR(Table().TopHeight(), 0.75, 1e-12);
  for (int i = 1; i < 5; ++i) {
    EXPECT_EQ(solids[i].kind, SolidKind::kTable);
    EXPECT_NEAR(MinZ(solids[i]), 0.0, 1e-12) << solids[i].id;
    EXPECT_NEAR(MaxZ(solids[i]), 0.72, 1e-12) << solids[i].id;
    // Every leg stands under the top, inside its footprint.
    const OrientedBox& top = std::get<OrientedBox>(solids[0].shape);
    const Eigen::Vector3d leg_top = Support(solids[i].shape, Eigen::Vector3d::UnitZ());
    EXPECT_TRUE(top.Contains(Eigen::Vector3d(leg_top.x(), leg_top.y(), 0.735), 1e-9));
  }
}

TEST(SceneTest, CabinetFollowsTheWorldSpecification) {
  const auto solids = CabinetSolids(Cabinet());
  ASSERT_EQ(solids.size(), 4u);
  EXPECT_EQ(solids[0].id, "cabinet_left");
  EXPECT_EQ(solids[1].id, "cabinet_right");
  EXPECT_EQ(solids[2].id, "cabinet_top");
  EXPECT_EQ(solids[3].id, "cabinet_shelf0");
  // 50 cm high, shelf top surface at 27 cm above the bottom.
  EXPECT_NEAR(MaxZ(solids[0]), 1.25, 1e-12);
  EXPECT_NEAR(MaxZ(solids[2]), 1.25, 1e-12);
  EXPECT_NEAR(MaxZ(solids[3]), 0.75 + 0.27, 1e-12);
  EXPECT_NEAR(MinZ(solids[3]), 0.75 + 0.24, 1e-12);
  // Walls 3 cm thick; outer faces 60 cm apart.
  EXPECT_NEAR(Support(solids[0].shape, Eigen::Vector3d::UnitY()).y(), 0.2, 1e-12);
  EXPECT_NEAR(Support(solids[1].shape, -Eigen::Vector3d::UnitY()).y(), -0.4, 1e-12);
  EXPECT_NEAR(std::get<OrientedBox>(solids[0].shape).size().y(), 0.03, 1e-12);
  // Parts meet without interpenetrating.
  for (std::size_t i = 0; i < solids.size(); ++i) {
    for (std::size_t j = i + 1; j < solids.size(); ++j) {
      EXPECT_FALSE(Overlaps(Shrunk(solids[i].shape, 1e-6), Shrunk(solids[j].shape, 1e-6)))
          << solids[i].id << " " << solids[j].id;
    }
  }
}

TEST(SceneTest, CabinetWithBackAddsAPanelBehindTheShelves) {
  CabinetSpec c = Cabinet();
  c.has_back = true;
  const auto solids = CabinetSolids(c);
  ASSERT_EQ(solids.size(), 5u);
  EXPECT_EQ(solids[4].id, "cabinet_back");
  EXPECT_NEAR(Support(solids[4].shape, Eigen::Vector3d::UnitX()).x(), 0.8 + 0.165, 1e-12);
  EXPECT_FALSE(Overlaps(Shrunk(solids[4].shape, 1e-6), Shrunk(solids[3].shape, 1e-6)));
}

TEST(SceneTest, ImpossibleCabinetsAndTablesThrow) {
  CabinetSpec narrow = Cabinet();
  narrow.outer_size.y() = 0.05;
  EXPECT_THROW(CabinetSolids(narrow), std::invalid_argument);
  CabinetSpec high_shelf = Cabinet();
  high_shelf.shelf_heights_m = {0.49};
  EXPECT_THROW(CabinetSolids(high_shelf), std::invalid_argument);
  TableSpec tilted = Table();
  tilted.X_world_table = MakePose(1, 0, 0.7, 0.2, 0, 0);
  EXPECT_THROW(TableSolids(tilted), std::invalid_argument);
  TableSpec sunk = Table();
  sunk.X_world_table = MakePose(1, 0, 0.0);
  EXPECT_THROW(TableSolids(sunk), std::invalid_argument);
}

TEST(SceneTest, SceneSolidsListsTableCabinetThenObjectsAndFindsByName) {
  Scene s;
  s.name = "t";
  s.table = Table();
  s.cabinet = Cabinet();
  s.objects.push_back(
      {"thing0", "can", Cylinder(MakePose(0.85, -0.1, 0.79), 0.03, 0.08), Rgb{1, 2, 3}, true});
  s.regions.push_back(
      {"loc", RegionKind::kGoal, OrientedBox(MakePose(0.85, -0.1, 0.79), {0.05, 0.05, 0.05})});
  const auto solids = SceneSolids(s);
  ASSERT_EQ(solids.size(), 10u);
  EXPECT_EQ(solids.back().id, "thing0");
  EXPECT_TRUE(solids.back().movable);
  EXPECT_EQ(solids.back().kind, SolidKind::kObject);
  ASSERT_NE(s.FindObject("thing0"), nullptr);
  EXPECT_EQ(s.FindObject("nothing"), nullptr);
  ASSERT_NE(s.FindRegion("loc"), nullptr);
  EXPECT_EQ(s.FindRegion("elsewhere"), nullptr);
}

TEST(SceneTest, BaseLinkIsFiveCentimetresAboveTheFootprint) {
  RobotSpec r;
  r.X_world_footprint = MakePose(1, 2, 0, 0, 0, 0.5);
  const Eigen::Isometry3d X = BaseLinkPose(r);
  EXPECT_TRUE(X.translation().isApprox(Eigen::Vector3d(1, 2, 0.051), 1e-12));
  EXPECT_NEAR(YawOf(X), 0.5, 1e-12);
}

}  // namespace
}  // namespace pickplace::worldmodel
