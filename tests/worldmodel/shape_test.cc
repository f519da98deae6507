#include "worldmodel/shape.h"

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "tests/worldmodel/geometry_reference.h"
#include "worldmodel/pose.h"

namespace pickplace::worldmodel {
namespace {

using reference::kPi;
using reference::RandomUnitVector;
using reference::Uniform;

const Shape kBox = OrientedBox(MakePose(1, 2, 3, 0.1, 0.2, 0.3), {0.1, 0.2, 0.3});
const Shape kCylinder = Cylinder(MakePose(-1, 0, 0.5, 0.4, 0, 0), 0.05, 0.2);

TEST(ShapeTest, KindNameAndPose) {
  EXPECT_EQ(ShapeKindName(kBox), "box");
  EXPECT_EQ(ShapeKindName(kCylinder), "cylinder");
  EXPECT_TRUE(PoseOf(kBox).isApprox(MakePose(1, 2, 3, 0.1, 0.2, 0.3)));
  EXPECT_TRUE(PoseOf(kCylinder).isApprox(MakePose(-1, 0, 0.5, 0.4, 0, 0)));
}

TEST(ShapeTest, WithPoseKeepsDimensions) {
  const Eigen::Isometry3d X = MakePose(0, 0, 1, 0, 0, 1);
  const Shape box = WithPose(kBox, X);
  ASSERT_TRUE(std::holds_alternative<OrientedBox>(box));
  EXPECT_TRUE(std::get<OrientedBox>(box).half_extents().isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
  EXPECT_TRUE(PoseOf(box).isApprox(X));
  const Shape cylinder = WithPose(kCylinder, X);
  ASSERT_TRUE(std::holds_alternative<Cylinder>(cylinder));
  EXPECT_EQ(std::get<Cylinder>(cylinder).radius(), 0.05);
  EXPECT_EQ(std::get<Cylinder>(cylinder).height(), 0.2);
  EXPECT_TRUE(PoseOf(cylinder).isApprox(X));
  Eigen::Isometry3d bad = X;
  bad.linear() *= 1.1;
  EXPECT_THROW(WithPose(kBox, bad), std::invalid_argument);
}

TEST(ShapeTest, TransformShapeMovesPointsRigidly) {
  std::mt19937_64 rng(31);
  const Eigen::Isometry3d X_G_F = MakePose(0.3, -0.4, 1.0, 0.5, -0.6, 2.5);
  for (const Shape& shape : {kBox, kCylinder}) {
    const Shape moved = TransformShape(shape, X_G_F);
    EXPECT_EQ(ShapeKindName(moved), ShapeKindName(shape));
    EXPECT_TRUE(PoseOf(moved).isApprox(X_G_F * PoseOf(shape), 1e-12));
    for (int n = 0; n < 100; ++n) {
      const Eigen::Vector3d p = PoseOf(shape).translation() + 0.4 * RandomUnitVector(rng);
      EXPECT_NEAR(SignedDistance(moved, X_G_F * p), SignedDistance(shape, p), 1e-12);
      EXPECT_EQ(Contains(moved, X_G_F * p, 1e-3), Contains(shape, p, 1e-3));
    }
  }
}

TEST(ShapeTest, PointQueriesDispatchToTheShape) {
  const auto& box = std::get<OrientedBox>(kBox);
  const auto& cylinder = std::get<Cylinder>(kCylinder);
  const Eigen::Vector3d p(0.9, 2.1, 3.2);
  const Eigen::Vector3d d(0.3, -1, 0.2);
  EXPECT_EQ(SignedDistance(kBox, p), box.SignedDistance(p));
  EXPECT_EQ(SignedDistance(kCylinder, p), cylinder.SignedDistance(p));
  EXPECT_EQ(Contains(kBox, p), box.Contains(p));
  EXPECT_EQ(Contains(kCylinder, cylinder.center()), true);
  EXPECT_TRUE(Support(kBox, d).isApprox(box.Support(d)));
  EXPECT_TRUE(Support(kCylinder, d).isApprox(cylinder.Support(d)));
  EXPECT_THROW(Contains(kBox, p, -1.0), std::invalid_argument);
}

TEST(ShapeTest, Volume) {
  EXPECT_NEAR(Volume(kBox), 0.2 * 0.4 * 0.6, 1e-15);
  EXPECT_NEAR(Volume(kCylinder), kPi * 0.05 * 0.05 * 0.2, 1e-15);
}

// The bounding box must hold every sample of the cylinder and touch it on all six faces.
TEST(ShapeTest, BoundingBoxIsTight) {
  std::mt19937_64 rng(41);
  for (int trial = 0; trial < 50; ++trial) {
    auto [radius, height] = reference::RandomRadiusHeight(rng);
    const Shape cylinder = Cylinder(
        reference::PoseFrom(reference::RandomRotation(rng), RandomUnitVector(rng)), radius, height);
    const OrientedBox bounds = BoundingBox(cylinder);
    EXPECT_TRUE(bounds.pose().isApprox(PoseOf(cylinder)));
    for (const auto& p : reference::Solid(cylinder).Sample(0.02).points) {
      EXPECT_TRUE(bounds.Contains(reference::ToEigen(p), 1e-12));
    }
    for (int k = 0; k < 3; ++k) {
      for (const double sign : {-1.0, 1.0}) {
        const Eigen::Vector3d u = sign * bounds.pose().linear().col(k);
        const double reach = reference::SupportPoint(cylinder, u).dot(u) - bounds.center().dot(u);
        EXPECT_NEAR(reach, bounds.half_extents()[k], 1e-12);
      }
    }
  }
  EXPECT_TRUE(BoundingBox(kBox).half_extents().isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
}

// Every point of the shrunk shape lies at least `margin` deep inside the original.
TEST(ShapeTest, ShrunkShapesLieAMarginInside) {
  for (const Shape& shape : {kBox, kCylinder}) {
    for (const double margin : {0.0, 0.01, 0.04}) {
      const Shape shrunk = Shrunk(shape, margin);
      EXPECT_EQ(ShapeKindName(shrunk), ShapeKindName(shape));
      for (const auto& p : reference::Solid(shrunk).Sample(0.01).points) {
        EXPECT_LE(SignedDistance(shape, reference::ToEigen(p)), -margin + 1e-12);
      }
    }
  }
  const auto box = std::get<OrientedBox>(Shrunk(kBox, 0.15));
  EXPECT_TRUE(box.half_extents().isApprox(Eigen::Vector3d(0.0, 0.05, 0.15)));
  const auto cylinder = std::get<Cylinder>(Shrunk(kCylinder, 0.06));
  EXPECT_EQ(cylinder.radius(), 0.0);
  EXPECT_NEAR(cylinder.height(), 0.08, 1e-15);
  EXPECT_EQ(std::get<Cylinder>(Shrunk(kCylinder, 1.0)).height(), 0.0);
  EXPECT_THROW(Shrunk(kBox, -0.01), std::invalid_argument);
  EXPECT_THROW(Shrunk(kBox, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
}

}  // namespace
}  // namespace pickplace::worldmodel
