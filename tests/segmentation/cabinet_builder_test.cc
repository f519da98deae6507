#include "segmentation/cabinet_builder.h"

#include <gtest/gtest.h>

namespace pickplace::segmentation {
namespace {

using worldmodel::OrientedBox;

// A table top at z = 0.7 whose front edge runs along x = 0.6 from y = -0.9 to y = 0.3.
worldmodel::TableModel Table() {
  worldmodel::TableModel t;
  t.height_m = 0.7;
  t.front_edge = {Eigen::Vector3d(0.6, -0.9, 0.7), Eigen::Vector3d(0.6, 0.3, 0.7)};
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(1.0, -0.3, 0.685);
  t.top = OrientedBox(X, Eigen::Vector3d(0.4, 0.6, 0.015));
  return t;
}

// Points on a rectangle x in [x0, x1], z in [z0, z1] at fixed y (a wall's face), 1 cm apart.
void WallFace(double y, double x0, double x1, double z0, double z1,
              std::vector<Eigen::Vector3d>* p) {
  for (double x = x0; x <= x1; x += 0.01) {
    for (double z = z0; z <= z1; z += 0.01) p->emplace_back(x, y, z);
  }
}
void Horizontal(double z, double y0, double y1, std::vector<Eigen::Vector3d>* p) {
  for (double x = 0.61; x <= 0.92; x += 0.01) {
    for (double y = y0; y <= y1; y += 0.01) p->emplace_back(x, y, z);
  }
}

const worldmodel::CabinetPart& PartById(const worldmodel::CabinetModel& c, const std::string& id) {
  for (const auto& p : c.parts) {
    if (p.id == id) return p;
  }
  throw std::runtime_error("no part " + id);
}

TEST(CabinetBuilderTest, WallsShelfAndTopFollowThePointsThatSeeThem) {
  // True cabinet: right wall inner face y = -0.39, left wall inner face y = 0.13 (not where the
  // specification's 10 cm inset would put it: 0.3 - 0.1 - 0.03 = 0.17), shelf top at 0.97,
  // top at 1.2 (0.27 and 0.5 above the table).
  std::vector<Eigen::Vector3d> pts;
  WallFace(-0.39, 0.62, 0.92, 0.72, 0.93, &pts);
  WallFace(0.13, 0.62, 0.92, 0.72, 0.93, &pts);
  Horizontal(0.97, -0.38, 0.12, &pts);
  Horizontal(1.2, -0.38, 0.12, &pts);
  const auto cab = BuildCabinet(Table(), pts);
  ASSERT_TRUE(cab.has_value());
  ASSERT_EQ(cab->parts.size(), 4u);
  for (const auto& p : cab->parts) EXPECT_TRUE(p.measured) << p.id;
  // Each part says what it is (the planner finds the shelf by its kind, not its name).
  EXPECT_EQ(PartById(*cab, "cabinet_left").kind, worldmodel::PartKind::kCabinetLeft);
  EXPECT_EQ(PartById(*cab, "cabinet_right").kind, worldmodel::PartKind::kCabinetRight);
  EXPECT_EQ(PartById(*cab, "cabinet_top").kind, worldmodel::PartKind::kCabinetTop);
  EXPECT_EQ(PartById(*cab, "cabinet_shelf0").kind, worldmodel::PartKind::kCabinetShelf);
  EXPECT_NEAR(PartById(*cab, "cabinet_right").box.Support(Eigen::Vector3d::UnitY()).y(), -0.39,
              0.003);
  EXPECT_NEAR(PartById(*cab, "cabinet_left").box.Support(-Eigen::Vector3d::UnitY()).y(), 0.13,
              0.003);
  EXPECT_NEAR(PartById(*cab, "cabinet_shelf0").box.Support(Eigen::Vector3d::UnitZ()).z(), 0.97,
              0.003);
  EXPECT_NEAR(PartById(*cab, "cabinet_top").box.Support(Eigen::Vector3d::UnitZ()).z(), 1.2, 0.003);
  // Front flush with the table's front edge, 33 cm deep, walls 3 cm thick.
  EXPECT_NEAR(PartById(*cab, "cabinet_left").box.Support(-Eigen::Vector3d::UnitX()).x(), 0.6, 1e-9);
  EXPECT_NEAR(PartById(*cab, "cabinet_left").box.size().x(), 0.33, 1e-9);
  EXPECT_NEAR(PartById(*cab, "cabinet_left").box.size().y(), 0.03, 1e-9);
  EXPECT_NEAR(cab->outer_size.y(), 0.13 + 0.03 - (-0.39 - 0.03), 0.006);
}

TEST(CabinetBuilderTest, AnObjectParkedBesideTheRightWallDoesNotPullTheWallToIt) {
  // The right wall's inner face at y = -0.39 is seen only sparsely (the camera looks past it),
  // while a can parked 11 cm to its right shows a dense face at y = -0.497, within the wall's
  // search window (the wall's front edge puts the prediction at -0.42) and 8.5 cm high: the wall is
  // measured by its points above the can.
  std::vector<Eigen::Vector3d> pts;
  for (double x = 0.62; x <= 0.92; x += 0.03) {
    for (double z = 0.72; z <= 0.93; z += 0.01) pts.emplace_back(x, -0.39, z);
  }
  for (double y = -0.42; y <= -0.39; y += 0.005) {  // the wall's front edge, 3 cm thick
    for (double z = 0.72; z <= 0.93; z += 0.01) pts.emplace_back(0.62, y, z);
  }
  WallFace(0.13, 0.62, 0.92, 0.72, 0.93, &pts);
  for (int copy = 0; copy < 4; ++copy) {
    for (double x = 0.69; x <= 0.75; x += 0.0025) {
      for (double z = 0.705; z <= 0.785; z += 0.0025) pts.emplace_back(x, -0.497, z);
    }
  }
  const auto cab = BuildCabinet(Table(), pts);
  ASSERT_TRUE(cab.has_value());
  const auto& right = PartById(*cab, "cabinet_right");
  EXPECT_TRUE(right.measured);
  EXPECT_NEAR(right.box.Support(Eigen::Vector3d::UnitY()).y(), -0.39, 0.003);
}

TEST(CabinetBuilderTest, UnseenPartsFollowTheWorldSpecificationAndSaySo) {
  // Only an object is seen: the right wall hugs its right side, the left wall stands 10 cm right
  // of the table's left edge, the shelf and top at 27 and 50 cm.
  std::vector<Eigen::Vector3d> pts;
  for (double x = 0.7; x <= 0.75; x += 0.005) {
    for (double z = 0.71; z <= 0.77; z += 0.005) pts.emplace_back(x, -0.2, z);
  }
  const auto cab = BuildCabinet(Table(), pts);
  ASSERT_TRUE(cab.has_value());
  EXPECT_NEAR(PartById(*cab, "cabinet_right").box.Support(Eigen::Vector3d::UnitY()).y(), -0.2,
              0.003);
  const auto& left = PartById(*cab, "cabinet_left");
  EXPECT_FALSE(left.measured);
  EXPECT_NEAR(left.box.Support(Eigen::Vector3d::UnitY()).y(), 0.3 - 0.1, 1e-9);
  EXPECT_FALSE(PartById(*cab, "cabinet_top").measured);
  EXPECT_NEAR(PartById(*cab, "cabinet_top").box.Support(Eigen::Vector3d::UnitZ()).z(), 1.2, 1e-9);
  EXPECT_NEAR(PartById(*cab, "cabinet_shelf0").box.Support(Eigen::Vector3d::UnitZ()).z(), 0.97,
              1e-9);
}

TEST(CabinetBuilderTest, ACabinetWithABackHasABackPartAndShallowerShelves) {
  std::vector<Eigen::Vector3d> pts;
  WallFace(-0.39, 0.62, 0.92, 0.72, 0.93, &pts);
  WallFace(0.13, 0.62, 0.92, 0.72, 0.93, &pts);
  Horizontal(0.97, -0.38, 0.12, &pts);
  Horizontal(1.2, -0.38, 0.12, &pts);
  for (const bool back : {false, true}) {
    CabinetSpecParams spec;
    spec.has_back = back;
    const auto cab = BuildCabinet(Table(), pts, spec);
    ASSERT_TRUE(cab.has_value());
    ASSERT_EQ(cab->parts.size(), back ? 5u : 4u);
    // The top and the shelf reach from the open front (x = 0.6) to the back wall's inner face
    // (3 cm in front of the cabinet's back at 0.93) or, without one, to the back itself.
    const double inner_back = back ? 0.93 - 0.03 : 0.93;
    for (const char* id : {"cabinet_top", "cabinet_shelf0"}) {
      const OrientedBox& box = PartById(*cab, id).box;
      EXPECT_NEAR(box.Support(-Eigen::Vector3d::UnitX()).x(), 0.6, 1e-9) << id;
      EXPECT_NEAR(box.Support(Eigen::Vector3d::UnitX()).x(), inner_back, 1e-9) << id;
    }
    if (!back) {
      EXPECT_THROW(PartById(*cab, "cabinet_back"), std::runtime_error);
      continue;
    }
    const auto& wall = PartById(*cab, "cabinet_back");
    EXPECT_FALSE(wall.measured);
    EXPECT_NEAR(wall.box.Support(Eigen::Vector3d::UnitX()).x(), 0.93, 1e-9);
    EXPECT_NEAR(wall.box.Support(-Eigen::Vector3d::UnitX()).x(), 0.90, 1e-9);
    EXPECT_NEAR(wall.box.Support(Eigen::Vector3d::UnitZ()).z(), 0.7 + 0.5 - 0.03, 1e-9);
  }
}

TEST(CabinetBuilderTest, NothingAboveTheTableGivesNoCabinet) {
  std::vector<Eigen::Vector3d> pts;
  Horizontal(0.7, -0.5, 0.2, &pts);  // the table itself
  EXPECT_FALSE(BuildCabinet(Table(), pts).has_value());
}

TEST(CabinetBuilderTest, InvalidSpecificationsThrow) {
  CabinetSpecParams p;
  p.shelf_heights_m = {0.6};  // above the 50 cm cabinet
  EXPECT_THROW(BuildCabinet(Table(), {}, p), std::invalid_argument);
  CabinetSpecParams q;
  q.depth_m = -0.1;
  EXPECT_THROW(q.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace pickplace::segmentation
