#include "worldmodel/oriented_box.h"

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "tests/worldmodel/geometry_reference.h"
#include "worldmodel/pose.h"

namespace pickplace::worldmodel {
namespace {

using reference::PoseFrom;
using reference::RandomRotation;
using reference::RandomUnitVector;
using reference::Uniform;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(OrientedBoxTest, RejectsBadSizes) {
  const Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  EXPECT_THROW(OrientedBox(X, {-0.1, 0.1, 0.1}), std::invalid_argument);
  EXPECT_THROW(OrientedBox(X, {0.1, kNaN, 0.1}), std::invalid_argument);
  EXPECT_THROW(OrientedBox(X, {0.1, 0.1, kInf}), std::invalid_argument);
  EXPECT_NO_THROW(OrientedBox(X, {0.0, 0.0, 0.0}));
}

TEST(OrientedBoxTest, RejectsNonRigidPoses) {
  const Eigen::Vector3d h(0.1, 0.2, 0.3);
  Eigen::Isometry3d scaled = Eigen::Isometry3d::Identity();
  scaled.linear() *= 2.0;
  EXPECT_THROW(OrientedBox(scaled, h), std::invalid_argument);
  Eigen::Isometry3d sheared = Eigen::Isometry3d::Identity();
  sheared.linear()(0, 1) = 0.1;
  EXPECT_THROW(OrientedBox(sheared, h), std::invalid_argument);
  Eigen::Isometry3d mirrored = Eigen::Isometry3d::Identity();
  mirrored.linear()(2, 2) = -1.0;
  EXPECT_THROW(OrientedBox(mirrored, h), std::invalid_argument);
  EXPECT_THROW(OrientedBox(MakePose(kNaN, 0, 0), h), std::invalid_argument);
  EXPECT_THROW(OrientedBox(MakePose(0, kInf, 0), h), std::invalid_argument);
  EXPECT_THROW(OrientedBox(MakePose(0, 0, 0, kNaN, 0, 0), h), std::invalid_argument);
}

TEST(OrientedBoxTest, AccessorsAndVolume) {
  const OrientedBox box(MakePose(1, 2, 3, 0, 0, 0.5), {0.1, 0.2, 0.3});
  EXPECT_TRUE(box.center().isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE(box.size().isApprox(Eigen::Vector3d(0.2, 0.4, 0.6)));
  EXPECT_NEAR(box.Volume(), 0.2 * 0.4 * 0.6, 1e-15);
  EXPECT_EQ(OrientedBox(Eigen::Isometry3d::Identity(), {0.1, 0, 0.1}).Volume(), 0.0);
}

TEST(OrientedBoxTest, CornersFollowTheBitConvention) {
  const Eigen::Isometry3d X = MakePose(0.5, -0.2, 1.0, 0.3, -0.4, 1.2);
  const Eigen::Vector3d h(0.1, 0.2, 0.3);
  const OrientedBox box(X, h);
  const auto corners = box.Corners();
  for (int i = 0; i < 8; ++i) {
    // Express the corner in the box frame with the pose's inverse: each coordinate is +-h.
    const Eigen::Vector3d local = X.inverse() * corners[i];
    for (int k = 0; k < 3; ++k) {
      const double expected = ((i >> k) & 1) ? h[k] : -h[k];
      EXPECT_NEAR(local[k], expected, 1e-12) << "corner " << i << " axis " << k;
    }
  }
}

TEST(OrientedBoxTest, SignedDistanceAnalyticCases) {
  const OrientedBox box(MakePose(1, 0, 0), {0.1, 0.2, 0.3});
  EXPECT_NEAR(box.SignedDistance({1, 0, 0}), -0.1, 1e-15);           // centre: nearest face x
  EXPECT_NEAR(box.SignedDistance({1.1, 0, 0}), 0.0, 1e-15);          // on a face
  EXPECT_NEAR(box.SignedDistance({1.5, 0, 0}), 0.4, 1e-15);          // off the x face
  EXPECT_NEAR(box.SignedDistance({1, -0.25, 0.1}), 0.05, 1e-15);     // off the -y face
  EXPECT_NEAR(box.SignedDistance({1.05, 0.1, 0.28}), -0.02, 1e-15);  // near the +z face
  // Off a corner: Euclidean distance to the corner (1.1, 0.2, 0.3).
  EXPECT_NEAR(box.SignedDistance({1.4, 0.6, 0.3 + 1.2}), std::sqrt(0.09 + 0.16 + 1.44), 1e-14);
  // Off an edge (x and y out, z within): distance in the xy-plane.
  EXPECT_NEAR(box.SignedDistance({1.1 + 0.3, 0.2 + 0.4, 0.0}), 0.5, 1e-14);

  // Rotated 90 degrees about z: the box's x extent now lies along world y.
  const OrientedBox turned(MakePose(0, 0, 0, 0, 0, reference::kPi / 2), {0.1, 0.2, 0.3});
  EXPECT_NEAR(turned.SignedDistance({0, 0.5, 0}), 0.4, 1e-12);
  EXPECT_NEAR(turned.SignedDistance({0.5, 0, 0}), 0.3, 1e-12);

  // A degenerate box is a point: the signed distance is the distance to it.
  const OrientedBox point(MakePose(0, 0, 1), {0, 0, 0});
  EXPECT_NEAR(point.SignedDistance({0.3, 0.4, 1}), 0.5, 1e-15);
  EXPECT_EQ(point.SignedDistance({0, 0, 1}), 0.0);
}

// Brute-force reference: the sign from the six face planes built from the corners, the magnitude
// from dense surface samples (|sd| lies within the covering radius below the nearest sample).
TEST(OrientedBoxTest, SignedDistanceMatchesBruteForce) {
  std::mt19937_64 rng(20240611);
  int checked = 0;
  for (int trial = 0; trial < 60; ++trial) {
    Eigen::Vector3d h = reference::RandomHalfExtents(rng);
    h = h.cwiseMax(0.0005);  // face planes need a non-degenerate box
    const OrientedBox box(
        PoseFrom(RandomRotation(rng), {Uniform(rng, -1, 1), Uniform(rng, -1, 1), 0}), h);
    const reference::Samples samples = reference::Solid(box).Sample(2.0 * h.maxCoeff() / 16, true);
    const auto corners = box.Corners();
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& c : corners) mean += c / 8.0;
    for (int n = 0; n < 20; ++n) {
      const Eigen::Vector3d p =
          box.center() + Uniform(rng, 0, 1.5 * h.norm()) * RandomUnitVector(rng);
      bool inside = true;
      for (int k = 0; k < 3; ++k) {
        for (int bit = 0; bit < 2; ++bit) {
          // Three corners of the face where bit k equals `bit`.
          std::array<Eigen::Vector3d, 3> face;
          int found = 0;
          for (int i = 0; i < 8 && found < 3; ++i) {
            if (((i >> k) & 1) == bit) face[found++] = corners[i];
          }
          Eigen::Vector3d normal = (face[1] - face[0]).cross(face[2] - face[0]);
          if (normal.dot(face[0] - mean) < 0) normal = -normal;
          inside = inside && normal.dot(p - face[0]) <= 0.0;
        }
      }
      double nearest = std::numeric_limits<double>::infinity();
      for (const auto& q : samples.points) {
        nearest = std::min(nearest, reference::Distance(reference::ToP3(p), q));
      }
      const double sd = box.SignedDistance(p);
      EXPECT_EQ(sd <= 0.0, inside) << "p = " << p.transpose() << " sd = " << sd;
      // The overlap tests' brute force uses the reference implementation: it must agree.
      EXPECT_NEAR(reference::Solid(box).SignedDistance(reference::ToP3(p)), sd, 1e-12);
      EXPECT_LE(std::abs(sd), nearest + 1e-12);
      EXPECT_GE(std::abs(sd), nearest - samples.surface_covering_m - 1e-12);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 1200);
}

TEST(OrientedBoxTest, ContainsWithTolerance) {
  const OrientedBox box(MakePose(0, 0, 0, 0, 0, 0.7), {0.1, 0.2, 0.3});
  const Eigen::Isometry3d& X = box.pose();
  EXPECT_TRUE(box.Contains(X * Eigen::Vector3d(0.0999, 0.1999, -0.2999)));
  EXPECT_FALSE(box.Contains(X * Eigen::Vector3d(0.1001, 0, 0)));
  EXPECT_TRUE(box.Contains(X * Eigen::Vector3d(0.1001, 0, 0), 0.001));
  // Inflation is per face: a point diagonally off a corner by 1 mm on each axis is inside at
  // tolerance 1 mm although it is sqrt(3) mm from the box.
  EXPECT_TRUE(box.Contains(X * Eigen::Vector3d(0.1009, 0.2009, 0.3009), 0.001));
  EXPECT_FALSE(box.Contains(X * Eigen::Vector3d(0.1011, 0, 0), 0.001));

  // Against the inflated box's signed distance, away from the boundary.
  std::mt19937_64 rng(7);
  for (int n = 0; n < 2000; ++n) {
    const double tol = Uniform(rng, 0, 0.05);
    const OrientedBox inflated(X, box.half_extents().array() + tol);
    const Eigen::Vector3d p = Uniform(rng, 0, 0.5) * RandomUnitVector(rng);
    const double sd = inflated.SignedDistance(p);
    if (std::abs(sd) < 1e-12) continue;
    EXPECT_EQ(box.Contains(p, tol), sd < 0.0);
  }
}

TEST(OrientedBoxTest, ContainsRejectsBadTolerance) {
  const OrientedBox box(Eigen::Isometry3d::Identity(), {0.1, 0.1, 0.1});
  EXPECT_THROW(box.Contains({0, 0, 0}, -1e-3), std::invalid_argument);
  EXPECT_THROW(box.Contains({0, 0, 0}, kNaN), std::invalid_argument);
  EXPECT_THROW(box.Contains({0, 0, 0}, kInf), std::invalid_argument);
}

TEST(OrientedBoxTest, SupportIsTheFarthestCorner) {
  std::mt19937_64 rng(11);
  for (int n = 0; n < 500; ++n) {
    const OrientedBox box(PoseFrom(reference::RandomOrientation(rng), RandomUnitVector(rng)),
                          reference::RandomHalfExtents(rng));
    const Eigen::Vector3d d = Uniform(rng, 1e-3, 10) * RandomUnitVector(rng);
    const Eigen::Vector3d s = box.Support(d);
    double best = -std::numeric_limits<double>::infinity();
    double nearest_corner = std::numeric_limits<double>::infinity();
    for (const auto& c : box.Corners()) {
      best = std::max(best, c.dot(d));
      nearest_corner = std::min(nearest_corner, (c - s).norm());
    }
    EXPECT_NEAR(s.dot(d), best, 1e-12 * d.norm());
    EXPECT_LT(nearest_corner, 1e-12);
  }
  // Along an axis every point of a face is a support point; any corner is fine.
  const OrientedBox box(Eigen::Isometry3d::Identity(), {0.1, 0.2, 0.3});
  EXPECT_NEAR(box.Support({0, 0, 1}).z(), 0.3, 1e-15);
  EXPECT_NEAR(box.Support({0, 0, -1}).z(), -0.3, 1e-15);
}

TEST(OrientedBoxTest, TransformedByMovesTheBoxRigidly) {
  std::mt19937_64 rng(3);
  const OrientedBox box(MakePose(0.1, 0.2, 0.3, 0.4, 0.5, 0.6), {0.1, 0.05, 0.2});
  const Eigen::Isometry3d X_G_F = MakePose(1, -2, 0.5, -0.3, 0.2, 2.0);
  const OrientedBox moved = box.TransformedBy(X_G_F);
  EXPECT_TRUE(moved.half_extents().isApprox(box.half_extents()));
  for (int n = 0; n < 200; ++n) {
    const Eigen::Vector3d p_F = Uniform(rng, 0, 0.6) * RandomUnitVector(rng);
    EXPECT_NEAR(moved.SignedDistance(X_G_F * p_F), box.SignedDistance(p_F), 1e-12);
  }
  const auto corners = box.Corners();
  const auto moved_corners = moved.Corners();
  for (int i = 0; i < 8; ++i) EXPECT_TRUE(moved_corners[i].isApprox(X_G_F * corners[i], 1e-12));
}

}  // namespace
}  // namespace pickplace::worldmodel
