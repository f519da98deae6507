#include "segmentation/object_shape.h"

#include <cmath>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

namespace pickplace::segmentation {
namespace {

// A table at z = 0.7 of a frame whose z is up.
Table FlatTable() {
  Table t;
  t.plane.normal = Eigen::Vector3d::UnitZ();
  t.plane.offset = -0.7;
  t.up = Eigen::Vector3d::UnitZ();
  t.height_m = 0.7;
  t.X_F_table.translation() = Eigen::Vector3d(1.0, 0.0, 0.7);
  return t;
}

struct Surface {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> normals;
};

// The faces of a box seen from -x (front), from the top and from -y, with a little noise.
Surface BoxSurface(const Eigen::Vector3d& centre_on_table, const Eigen::Vector3d& size, double yaw,
                   std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::normal_distribution<double> noise(0.0, 0.0005);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Surface s;
  const Eigen::Vector3d centre = centre_on_table + Eigen::Vector3d(0, 0, 0.5 * size.z());
  for (int i = 0; i < 3000; ++i) {
    const int face = i % 3;
    Eigen::Vector3d local(u(rng) * size.x(), u(rng) * size.y(), u(rng) * size.z());
    Eigen::Vector3d n;
    if (face == 0) {
      local.x() = -0.5 * size.x();
      n = -Eigen::Vector3d::UnitX();
    } else if (face == 1) {
      local.z() = 0.5 * size.z();
      n = Eigen::Vector3d::UnitZ();
    } else {
      local.y() = -0.5 * size.y();
      n = -Eigen::Vector3d::UnitY();
    }
    s.points.push_back(centre + R * local + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    s.normals.push_back(R * n);
  }
  return s;
}

// The half of an upright cylinder's side facing -x, and its top.
Surface CanSurface(const Eigen::Vector2d& centre, double radius, double height, double base_z,
                   std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.0005);
  Surface s;
  for (int i = 0; i < 3000; ++i) {
    if (i % 3 == 0) {
      const double r = radius * std::sqrt(u(rng)), a = 2 * M_PI * u(rng);
      s.points.emplace_back(centre.x() + r * std::cos(a), centre.y() + r * std::sin(a),
                            base_z + height);
      s.normals.push_back(Eigen::Vector3d::UnitZ());
    } else {
      const double a = M_PI / 2 + M_PI * u(rng);
      const Eigen::Vector3d n(std::cos(a), std::sin(a), 0.0);
      s.points.push_back(Eigen::Vector3d(centre.x(), centre.y(), base_z + height * u(rng)) +
                         radius * n + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
      s.normals.push_back(n);
    }
  }
  return s;
}

TEST(ObjectShapeTest, BoxFromItsVisibleFaces) {
  const Table table = FlatTable();
  const Surface s = BoxSurface({1.1, 0.2, 0.7}, {0.08, 0.15, 0.2}, 0.3, 1);
  const ObjectShape shape = FitObjectShape(s.points, s.normals, table);
  EXPECT_FALSE(shape.cylinder.has_value());
  const worldmodel::OrientedBox& b = shape.box;
  EXPECT_NEAR(b.center().x(), 1.1, 0.003);
  EXPECT_NEAR(b.center().y(), 0.2, 0.003);
  EXPECT_NEAR(b.center().z(), 0.8, 0.003);  // from the table (0.7) up to the top (0.9)
  const Eigen::Vector3d size = b.size();
  EXPECT_NEAR(std::min(size.x(), size.y()), 0.08, 0.003);
  EXPECT_NEAR(std::max(size.x(), size.y()), 0.15, 0.003);
  EXPECT_NEAR(size.z(), 0.2, 0.003);
  // Gravity aligned, and turned with the box (modulo 90 degrees).
  EXPECT_NEAR(b.pose().linear().col(2).dot(Eigen::Vector3d::UnitZ()), 1.0, 1e-9);
  const Eigen::Vector3d x = b.pose().linear().col(0);
  const double yaw = std::atan2(x.y(), x.x());
  EXPECT_NEAR(std::remainder(yaw - 0.3, M_PI / 2), 0.0, 0.02);
  EXPECT_GT(shape.circle_rms_m, 2.0 * shape.rectangle_rms_m);
}

TEST(ObjectShapeTest, CanIsACylinder) {
  const Table table = FlatTable();
  const Surface s = CanSurface({1.2, -0.1}, 0.035, 0.11, 0.7, 2);
  const ObjectShape shape = FitObjectShape(s.points, s.normals, table);
  ASSERT_TRUE(shape.cylinder.has_value());
  const worldmodel::Cylinder& c = *shape.cylinder;
  EXPECT_NEAR(c.radius(), 0.035, 0.002);
  EXPECT_NEAR(c.height(), 0.11, 0.003);
  EXPECT_NEAR(c.center().x(), 1.2, 0.002);
  EXPECT_NEAR(c.center().y(), -0.1, 0.002);
  EXPECT_NEAR(c.center().z(), 0.7 + 0.055, 0.003);
  EXPECT_NEAR(c.axis().dot(Eigen::Vector3d::UnitZ()), 1.0, 1e-9);
  EXPECT_EQ(worldmodel::ShapeKindName(shape.shape()), "cylinder");
}

TEST(ObjectShapeTest, WithoutNormalsOnlyTheBox) {
  const Table table = FlatTable();
  const Surface s = CanSurface({1.2, -0.1}, 0.035, 0.11, 0.7, 3);
  const ObjectShape shape = FitObjectShape(s.points, {}, table);
  EXPECT_FALSE(shape.cylinder.has_value());
  EXPECT_EQ(worldmodel::ShapeKindName(shape.shape()), "box");
  EXPECT_NEAR(shape.box.size().z(), 0.11, 0.003);
}

TEST(ObjectShapeTest, StrayPointsDoNotRaiseTheTop) {
  const Table table = FlatTable();
  Surface s = BoxSurface({1.1, 0.2, 0.7}, {0.1, 0.1, 0.1}, 0.0, 4);
  s.points.emplace_back(1.1, 0.2, 1.5);  // one flying point far above
  s.normals.emplace_back(NAN, NAN, NAN);
  const ObjectShape shape = FitObjectShape(s.points, s.normals, table);
  EXPECT_NEAR(shape.box.size().z(), 0.1, 0.003);
}

TEST(ObjectShapeTest, RejectsBadInput) {
  const Table table = FlatTable();
  EXPECT_THROW(FitObjectShape({}, {}, table), std::invalid_argument);
  EXPECT_THROW(FitObjectShape({Eigen::Vector3d::Zero()},
                              {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}, table),
               std::invalid_argument);
  EXPECT_THROW(FitObjectShape({Eigen::Vector3d::Constant(NAN)}, {}, table), std::invalid_argument);
  ShapeParams bad;
  bad.top_quantile = 0.0;
  EXPECT_THROW(FitObjectShape({Eigen::Vector3d::Zero()}, {}, table, bad), std::invalid_argument);
}

}  // namespace
}  // namespace pickplace::segmentation
