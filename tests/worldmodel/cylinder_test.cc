#include "worldmodel/cylinder.h"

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
using reference::PoseFrom;
using reference::RandomUnitVector;
using reference::Uniform;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(CylinderTest, RejectsBadSizesAndPoses) {
  const Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  EXPECT_THROW(Cylinder(X, -0.1, 0.2), std::invalid_argument);
  EXPECT_THROW(Cylinder(X, 0.1, -0.2), std::invalid_argument);
  EXPECT_THROW(Cylinder(X, kNaN, 0.2), std::invalid_argument);
  EXPECT_THROW(Cylinder(X, 0.1, kInf), std::invalid_argument);
  EXPECT_NO_THROW(Cylinder(X, 0.0, 0.0));
  Eigen::Isometry3d scaled = Eigen::Isometry3d::Identity();
  scaled.linear() *= 0.5;
  EXPECT_THROW(Cylinder(scaled, 0.1, 0.2), std::invalid_argument);
  Eigen::Isometry3d mirrored = Eigen::Isometry3d::Identity();
  mirrored.linear()(0, 0) = -1.0;
  EXPECT_THROW(Cylinder(mirrored, 0.1, 0.2), std::invalid_argument);
  EXPECT_THROW(Cylinder(MakePose(0, kNaN, 0), 0.1, 0.2), std::invalid_argument);
}

TEST(CylinderTest, AccessorsAndVolume) {
  const Cylinder c(MakePose(1, 2, 3, kPi / 2, 0, 0), 0.05, 0.2);
  EXPECT_TRUE(c.center().isApprox(Eigen::Vector3d(1, 2, 3)));
  // Rolled a quarter turn about x: the axis (z) now points along -y.
  EXPECT_TRUE(c.axis().isApprox(Eigen::Vector3d(0, -1, 0), 1e-12));
  EXPECT_NEAR(c.Volume(), kPi * 0.05 * 0.05 * 0.2, 1e-15);
  EXPECT_EQ(Cylinder(Eigen::Isometry3d::Identity(), 0.0, 1.0).Volume(), 0.0);
}

TEST(CylinderTest, SignedDistanceAnalyticCases) {
  const Cylinder c(MakePose(0, 0, 1), 0.1, 0.4);               // z from 0.8 to 1.2
  EXPECT_NEAR(c.SignedDistance({0, 0, 1}), -0.1, 1e-15);       // centre: the side is nearer
  EXPECT_NEAR(c.SignedDistance({0, 0, 1.15}), -0.05, 1e-15);   // near the top cap
  EXPECT_NEAR(c.SignedDistance({0.06, 0.08, 1}), 0.0, 1e-15);  // on the side
  EXPECT_NEAR(c.SignedDistance({0.3, 0.4, 1.1}), 0.4, 1e-15);  // off the side
  EXPECT_NEAR(c.SignedDistance({0.05, 0, 0.5}), 0.3, 1e-15);   // below the bottom cap
  EXPECT_NEAR(c.SignedDistance({0.4, 0, 1.6}), 0.5, 1e-15);    // off the top rim (0.3, 0.4)
  EXPECT_NEAR(c.SignedDistance({0.0, -0.07, 0.81}), -0.01, 1e-15);

  // Lying along world x (pitch a quarter turn): radial directions are y and z.
  const Cylinder lying(MakePose(0, 0, 0, 0, kPi / 2, 0), 0.1, 0.4);
  EXPECT_NEAR(lying.SignedDistance({0.5, 0, 0}), 0.3, 1e-12);
  EXPECT_NEAR(lying.SignedDistance({0, 0, 0.5}), 0.4, 1e-12);

  // Zero radius: a segment; zero height: a disc; both: a point.
  EXPECT_NEAR(Cylinder(Eigen::Isometry3d::Identity(), 0, 0.2).SignedDistance({0.3, 0, 0.1}), 0.3,
              1e-15);
  EXPECT_NEAR(Cylinder(Eigen::Isometry3d::Identity(), 0.1, 0).SignedDistance({0.05, 0, 0.2}), 0.2,
              1e-15);
  EXPECT_NEAR(Cylinder(Eigen::Isometry3d::Identity(), 0, 0).SignedDistance({0, 0.3, 0.4}), 0.5,
              1e-15);
}

// Brute-force reference: the sign from the definition in the cylinder's frame (radial distance
// and height computed with the pose's inverse), the magnitude from dense surface samples.
TEST(CylinderTest, SignedDistanceMatchesBruteForce) {
  std::mt19937_64 rng(99);
  int checked = 0;
  for (int trial = 0; trial < 60; ++trial) {
    auto [radius, height] = reference::RandomRadiusHeight(rng);
    const Cylinder c(PoseFrom(reference::RandomRotation(rng), RandomUnitVector(rng)), radius,
                     height);
    const double size = std::max(2 * radius, height);
    const reference::Samples samples = reference::Solid(c).Sample(size / 20, true);
    const Eigen::Isometry3d X_cyl_F = c.pose().inverse();
    for (int n = 0; n < 20; ++n) {
      const Eigen::Vector3d p = c.center() + Uniform(rng, 0, 0.8 * size) * RandomUnitVector(rng);
      const Eigen::Vector3d local = X_cyl_F * p;
      const bool inside = local.head<2>().norm() <= radius && std::abs(local.z()) <= height / 2;
      double nearest = std::numeric_limits<double>::infinity();
      for (const auto& q : samples.points) {
        nearest = std::min(nearest, reference::Distance(reference::ToP3(p), q));
      }
      const double sd = c.SignedDistance(p);
      EXPECT_EQ(sd <= 0.0, inside) << "p = " << p.transpose() << " sd = " << sd;
      // The overlap tests' brute force uses the reference implementation: it must agree.
      EXPECT_NEAR(reference::Solid(c).SignedDistance(reference::ToP3(p)), sd, 1e-12);
      EXPECT_LE(std::abs(sd), nearest + 1e-12);
      EXPECT_GE(std::abs(sd), nearest - samples.surface_covering_m - 1e-12);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 1200);
}

TEST(CylinderTest, ContainsWithTolerance) {
  const Cylinder c(MakePose(0, 0, 0, 0.3, 0.2, 0.1), 0.1, 0.4);
  const Eigen::Isometry3d& X = c.pose();
  EXPECT_TRUE(c.Contains(X * Eigen::Vector3d(0.0999, 0, 0.1999)));
  EXPECT_FALSE(c.Contains(X * Eigen::Vector3d(0.0707, 0.0708, 0)));
  EXPECT_FALSE(c.Contains(X * Eigen::Vector3d(0, 0, 0.2001)));
  EXPECT_TRUE(c.Contains(X * Eigen::Vector3d(0, 0, 0.2001), 0.001));
  // Inflated radially and at the caps separately: just beyond the rim on both is inside.
  EXPECT_TRUE(c.Contains(X * Eigen::Vector3d(0.1009, 0, 0.2009), 0.001));

  std::mt19937_64 rng(5);
  for (int n = 0; n < 2000; ++n) {
    const double tol = Uniform(rng, 0, 0.05);
    const Cylinder inflated(X, c.radius() + tol, c.height() + 2 * tol);
    const Eigen::Vector3d p = Uniform(rng, 0, 0.4) * RandomUnitVector(rng);
    const double sd = inflated.SignedDistance(p);
    if (std::abs(sd) < 1e-12) continue;
    EXPECT_EQ(c.Contains(p, tol), sd < 0.0);
  }
  EXPECT_THROW(c.Contains({0, 0, 0}, -1e-9), std::invalid_argument);
  EXPECT_THROW(c.Contains({0, 0, 0}, kNaN), std::invalid_argument);
}

// The support value must bound every surface sample and be attained within the covering radius;
// the support point must lie on the surface.
TEST(CylinderTest, SupportIsFarthestPoint) {
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 100; ++trial) {
    auto [radius, height] = reference::RandomRadiusHeight(rng);
    const Cylinder c(PoseFrom(reference::RandomRotation(rng), RandomUnitVector(rng)), radius,
                     height);
    const reference::Samples samples =
        reference::Solid(c).Sample(std::max(2 * radius, height) / 16);
    for (int n = 0; n < 10; ++n) {
      const Eigen::Vector3d d = RandomUnitVector(rng);
      const Eigen::Vector3d s = c.Support(d);
      double best = -std::numeric_limits<double>::infinity();
      for (const auto& q : samples.points) best = std::max(best, reference::Dot(q, d));
      EXPECT_GE(s.dot(d), best - 1e-12);
      EXPECT_LE(s.dot(d), best + samples.surface_covering_m + 1e-12);
      EXPECT_NEAR(c.SignedDistance(s), 0.0, 1e-12);
    }
  }
  // Exactly along the axis: any cap point is a support point; the value is what matters.
  const Cylinder c(MakePose(0, 0, 1), 0.1, 0.4);
  EXPECT_NEAR(c.Support({0, 0, 2}).z(), 1.2, 1e-15);
  EXPECT_NEAR(c.Support({0, 0, -1}).z(), 0.8, 1e-15);
  EXPECT_TRUE(c.Support({0, 3, 0}).isApprox(Eigen::Vector3d(0, 0.1, 1.2), 1e-15));
  EXPECT_TRUE(c.Support({1, 0, -1}).isApprox(Eigen::Vector3d(0.1, 0, 0.8), 1e-15));
  // Zero radius: the support is an end point.
  const Cylinder needle(Eigen::Isometry3d::Identity(), 0.0, 0.2);
  EXPECT_TRUE(needle.Support({1, 1, 1}).isApprox(Eigen::Vector3d(0, 0, 0.1), 1e-15));
}

TEST(CylinderTest, TransformedByMovesTheCylinderRigidly) {
  std::mt19937_64 rng(23);
  const Cylinder c(MakePose(0.1, 0.2, 0.3, 0.4, 0.5, 0.6), 0.05, 0.3);
  const Eigen::Isometry3d X_G_F = MakePose(-1, 2, 0.5, 0.3, -0.2, 1.0);
  const Cylinder moved = c.TransformedBy(X_G_F);
  EXPECT_EQ(moved.radius(), c.radius());
  EXPECT_EQ(moved.height(), c.height());
  EXPECT_TRUE(moved.axis().isApprox(X_G_F.linear() * c.axis(), 1e-12));
  for (int n = 0; n < 200; ++n) {
    const Eigen::Vector3d p_F = c.center() + Uniform(rng, 0, 0.4) * RandomUnitVector(rng);
    EXPECT_NEAR(moved.SignedDistance(X_G_F * p_F), c.SignedDistance(p_F), 1e-12);
  }
}

}  // namespace
}  // namespace pickplace::worldmodel
