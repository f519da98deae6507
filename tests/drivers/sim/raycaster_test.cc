#include "drivers/sim/raycaster.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "worldmodel/pose.h"

namespace pickplace::drivers::sim {
namespace {

using worldmodel::Cylinder;
using worldmodel::MakePose;
using worldmodel::OrientedBox;
using worldmodel::Solid;
using worldmodel::SolidKind;

Solid Box(const Eigen::Isometry3d& X, const Eigen::Vector3d& half) {
  return Solid{"box", SolidKind::kObject, OrientedBox(X, half), {}, true};
}
Solid Cyl(const Eigen::Isometry3d& X, double r, double h) {
  return Solid{"cyl", SolidKind::kObject, Cylinder(X, r, h), {}, true};
}

TEST(RaycasterTest, HitsABoxFaceWithItsNormal) {
  Raycaster rc({Box(MakePose(2, 0, 1), {0.5, 0.5, 0.5})}, false);
  const auto hit = rc.Cast({0, 0, 1}, {1, 0, 0}, 10);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->range_m, 1.5, 1e-12);
  EXPECT_TRUE(hit->normal.isApprox(Eigen::Vector3d(-1, 0, 0)));
  EXPECT_EQ(hit->solid, 0);
  EXPECT_FALSE(rc.Cast({0, 0, 1}, {-1, 0, 0}, 10).has_value());
  EXPECT_FALSE(rc.Cast({0, 0, 1}, {1, 0, 0}, 1.4).has_value());      // beyond max range
  EXPECT_FALSE(rc.Cast({0, 0, 1}, {1, 0, 0}, 10, 1.6).has_value());  // entry before min range
}

TEST(RaycasterTest, HitsCylinderSideAndCap) {
  Raycaster rc({Cyl(MakePose(1, 0, 0.5), 0.2, 0.4)}, false);
  const auto side = rc.Cast({0, 0, 0.5}, {1, 0, 0}, 10);
  ASSERT_TRUE(side.has_value());
  EXPECT_NEAR(side->range_m, 0.8, 1e-12);
  EXPECT_TRUE(side->normal.isApprox(Eigen::Vector3d(-1, 0, 0), 1e-12));
  const auto cap = rc.Cast({1.1, 0, 2}, {0, 0, -1}, 10);
  ASSERT_TRUE(cap.has_value());
  EXPECT_NEAR(cap->range_m, 2 - 0.7, 1e-12);
  EXPECT_TRUE(cap->normal.isApprox(Eigen::Vector3d(0, 0, 1)));
  EXPECT_FALSE(rc.Cast({1.25, 0, 2}, {0, 0, -1}, 10).has_value());  // just outside the radius
}

TEST(RaycasterTest, FloorIsHitOnlyWithinItsSquareAndNearestWins) {
  Raycaster rc({Box(MakePose(1, 0, 0.1), {0.1, 0.1, 0.1})}, true, 2.0);
  const auto box = rc.Cast({1, 0, 1}, {0, 0, -1}, 10);
  ASSERT_TRUE(box.has_value());
  EXPECT_EQ(box->solid, 0);
  EXPECT_NEAR(box->range_m, 0.8, 1e-12);
  const auto floor = rc.Cast({0, 0, 1}, {0, 0, -1}, 10);
  ASSERT_TRUE(floor.has_value());
  EXPECT_EQ(floor->solid, -1);
  EXPECT_NEAR(floor->range_m, 1.0, 1e-12);
  EXPECT_FALSE(rc.Cast({3, 0, 1}, {0, 0, -1}, 10).has_value());
}

TEST(RaycasterTest, SegmentBlockedIgnoresTheEndPoint) {
  Raycaster rc({Box(MakePose(1, 0, 0), {0.1, 0.1, 0.1})}, false);
  EXPECT_TRUE(rc.SegmentBlocked({0, 0, 0}, {2, 0, 0}));
  EXPECT_FALSE(rc.SegmentBlocked({0, 0, 0}, {0.9, 0, 0}));  // ends on the face
  EXPECT_FALSE(rc.SegmentBlocked({0, 0, 0.5}, {2, 0, 0.5}));
}

// Sphere tracing with the shapes' own signed distance functions is an independent way to find
// the first surface along a ray.
double SphereTrace(const std::vector<Solid>& solids, const Eigen::Vector3d& o,
                   const Eigen::Vector3d& d, double max_range) {
  double t = 0;
  for (int i = 0; i < 200000 && t < max_range; ++i) {
    double dist = 1e9;
    for (const auto& s : solids)
      dist = std::min(dist, worldmodel::SignedDistance(s.shape, o + t * d));
    if (dist < 1e-9) return t;
    t += dist;
  }
  return t < max_range ? NAN : INFINITY;  // NaN: grazing, no verdict
}

TEST(RaycasterTest, AgreesWithSphereTracingOnRandomScenes) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> pos(-1, 1), size(0.02, 0.4), ang(-M_PI, M_PI);
  int hits = 0;
  for (int scene = 0; scene < 40; ++scene) {
    std::vector<Solid> solids;
    for (int k = 0; k < 4; ++k) {
      const auto X = MakePose(pos(rng), pos(rng), pos(rng), ang(rng), ang(rng), ang(rng));
      if (k % 2) {
        solids.push_back(Box(X, {size(rng), size(rng), size(rng)}));
      } else {
        solids.push_back(Cyl(X, size(rng), 2 * size(rng)));
      }
    }
    Raycaster rc(solids, false);
    for (int r = 0; r < 100; ++r) {
      const Eigen::Vector3d o = Eigen::Vector3d(pos(rng), pos(rng), pos(rng)).normalized() * 3.0;
      const Eigen::Vector3d target(0.5 * pos(rng), 0.5 * pos(rng), 0.5 * pos(rng));
      const Eigen::Vector3d d = (target - o).normalized();
      const auto hit = rc.Cast(o, d, 10);
      const double traced = SphereTrace(solids, o, d, 10);
      if (std::isnan(traced)) continue;
      if (!hit) {
        EXPECT_TRUE(std::isinf(traced)) << "scene " << scene << " ray " << r;
        continue;
      }
      ++hits;
      EXPECT_NEAR(hit->range_m, traced, 1e-6) << "scene " << scene << " ray " << r;
      const Eigen::Vector3d p = o + hit->range_m * d;
      EXPECT_NEAR(worldmodel::SignedDistance(solids[hit->solid].shape, p), 0.0, 1e-9);
      // The normal points back against the ray and out of the solid.
      EXPECT_LT(hit->normal.dot(d), 0.0);
      EXPECT_GT(worldmodel::SignedDistance(solids[hit->solid].shape, p + 1e-4 * hit->normal), 0.0);
    }
  }
  EXPECT_GT(hits, 1000);
}

}  // namespace
}  // namespace pickplace::drivers::sim
