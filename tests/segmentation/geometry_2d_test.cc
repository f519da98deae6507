#include "segmentation/geometry_2d.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

namespace pickplace::segmentation {
namespace {

using Points = std::vector<Eigen::Vector2d>;

TEST(ConvexHull2dTest, DropsInteriorAndCollinearPoints) {
  const Points pts = {{0, 0}, {1, 0}, {2, 0}, {2, 2}, {0, 2}, {1, 1}, {0.5, 1.5}, {0, 1}};
  const Points hull = ConvexHull2d(pts);
  ASSERT_EQ(hull.size(), 4u);
  EXPECT_NEAR(PolygonArea(hull), 4.0, 1e-12);  // counter-clockwise: positive area
}

TEST(ConvexHull2dTest, DegenerateInputs) {
  EXPECT_TRUE(ConvexHull2d({}).empty());
  EXPECT_EQ(ConvexHull2d({{1, 1}, {1, 1}}).size(), 1u);
  EXPECT_EQ(ConvexHull2d({{0, 0}, {1, 1}}).size(), 2u);
  EXPECT_EQ(ConvexHull2d({{0, 0}, {NAN, 1}, {1, 0}, {0, 1}}).size(), 3u);
}

// Large inputs go through the interior-point prefilter; the hull must be exactly the points no
// other pair of points' edge has strictly outside (brute force over candidate vertices).
TEST(ConvexHull2dTest, LargeInputsMatchBruteForceHullVertices) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Points pts;
    const int n = 200 + 300 * trial;
    for (int i = 0; i < n; ++i) {
      // Squares, discs and grids (many collinear and duplicate points).
      if (trial % 3 == 0)
        pts.emplace_back(u(rng), 0.3 * u(rng));
      else if (trial % 3 == 1)
        pts.emplace_back(std::round(10 * u(rng)) / 10, std::round(10 * u(rng)) / 10);
      else {
        const double a = M_PI * u(rng), r = std::sqrt(std::abs(u(rng)));
        pts.emplace_back(r * std::cos(a), r * std::sin(a));
      }
    }
    const Points hull = ConvexHull2d(pts);
    ASSERT_GE(hull.size(), 3u);
    // Every point inside or on the hull; the hull counter-clockwise and strictly convex.
    for (const auto& p : pts) EXPECT_TRUE(InConvexPolygon(hull, p, 1e-12));
    for (std::size_t i = 0; i < hull.size(); ++i) {
      const auto& a = hull[i];
      const auto& b = hull[(i + 1) % hull.size()];
      const auto& c = hull[(i + 2) % hull.size()];
      EXPECT_GT((b - a).x() * (c - b).y() - (b - a).y() * (c - b).x(), 0.0);
    }
    // Each hull vertex is an input point, and each input point that is a strict vertex of the
    // hull of all points (some direction makes it the unique maximum) appears in the hull.
    for (const auto& v : hull) {
      EXPECT_NE(std::find(pts.begin(), pts.end(), v), pts.end());
    }
    for (int d = 0; d < 64; ++d) {
      const double a = 2 * M_PI * (d + 0.37) / 64;
      const Eigen::Vector2d dir(std::cos(a), std::sin(a));
      const auto best =
          *std::max_element(pts.begin(), pts.end(),
                            [&](const auto& x, const auto& y) { return dir.dot(x) < dir.dot(y); });
      EXPECT_NE(std::find(hull.begin(), hull.end(), best), hull.end()) << "trial " << trial;
    }
  }
}

TEST(InConvexPolygonTest, AgreesWithHalfPlaneTestsOnRandomPoints) {
  // A regular 12-gon; the independent test checks every edge's half plane.
  Points poly;
  for (int i = 0; i < 12; ++i) {
    const double a = 2 * M_PI * i / 12;
    poly.emplace_back(std::cos(a), 0.5 * std::sin(a));
  }
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector2d p(u(rng), u(rng));
    bool inside = true;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const Eigen::Vector2d e = poly[(i + 1) % poly.size()] - poly[i];
      const Eigen::Vector2d d = p - poly[i];
      if (e.x() * d.y() - e.y() * d.x() < 0) inside = false;
    }
    EXPECT_EQ(InConvexPolygon(poly, p), inside) << p.transpose();
  }
}

TEST(InConvexPolygonTest, MarginAndDegenerate) {
  const Points square = ConvexHull2d({{0, 0}, {1, 0}, {1, 1}, {0, 1}});
  EXPECT_TRUE(InConvexPolygon(square, {0.5, 0.5}));
  EXPECT_FALSE(InConvexPolygon(square, {1.05, 0.5}));
  EXPECT_TRUE(InConvexPolygon(square, {1.05, 0.5}, 0.06));
  EXPECT_FALSE(InConvexPolygon(square, {1.05, 1.05}, 0.06));  // corner: sqrt(2) * 0.05 > 0.06
  EXPECT_FALSE(InConvexPolygon({{0, 0}, {1, 0}}, {0.5, 0}));
}

TEST(DistanceToSegmentTest, EndpointsAndInterior) {
  EXPECT_DOUBLE_EQ(DistanceToSegment({0.5, 1}, {0, 0}, {1, 0}), 1.0);
  EXPECT_DOUBLE_EQ(DistanceToSegment({2, 0}, {0, 0}, {1, 0}), 1.0);
  EXPECT_DOUBLE_EQ(DistanceToSegment({3, 4}, {0, 0}, {0, 0}), 5.0);
}

TEST(ConvexIntersectionTest, OverlappingAndDisjointSquares) {
  const Points a = ConvexHull2d({{0, 0}, {2, 0}, {2, 2}, {0, 2}});
  const Points b = ConvexHull2d({{1, 1}, {3, 1}, {3, 3}, {1, 3}});
  EXPECT_NEAR(PolygonArea(ConvexIntersection(a, b)), 1.0, 1e-12);
  const Points c = ConvexHull2d({{5, 5}, {6, 5}, {6, 6}});
  EXPECT_TRUE(ConvexIntersection(a, c).empty());
  EXPECT_NEAR(PolygonArea(ConvexIntersection(a, a)), 4.0, 1e-12);
}

TEST(MinAreaRectangleTest, RecoversARotatedRectangle) {
  const double yaw = 0.4;
  const Eigen::Vector2d axis(std::cos(yaw), std::sin(yaw));
  const Eigen::Vector2d perp(-axis.y(), axis.x());
  const Eigen::Vector2d centre(0.3, -0.2);
  Points pts;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 500; ++i) pts.push_back(centre + 0.15 * u(rng) * axis + 0.05 * u(rng) * perp);
  for (double s : {-1.0, 1.0}) {
    for (double t : {-1.0, 1.0}) pts.push_back(centre + 0.15 * s * axis + 0.05 * t * perp);
  }
  const Rectangle2d r = MinAreaRectangle(pts);
  EXPECT_NEAR(r.center.x(), centre.x(), 1e-9);
  EXPECT_NEAR(r.center.y(), centre.y(), 1e-9);
  const double longer = std::max(r.half_extents.x(), r.half_extents.y());
  const double shorter = std::min(r.half_extents.x(), r.half_extents.y());
  EXPECT_NEAR(longer, 0.15, 1e-9);
  EXPECT_NEAR(shorter, 0.05, 1e-9);
  EXPECT_NEAR(std::abs(r.axis.dot(axis)) + std::abs(r.axis.dot(perp)), 1.0, 1e-9);
}

TEST(MinAreaRectangleTest, IsNoLargerThanAnyBruteForceOrientation) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  Points pts;
  for (int i = 0; i < 60; ++i) pts.emplace_back(g(rng), 0.3 * g(rng) + 0.2 * g(rng));
  const Rectangle2d r = MinAreaRectangle(pts);
  const double area = 4 * r.half_extents.x() * r.half_extents.y();
  for (int k = 0; k < 720; ++k) {
    const double a = M_PI * k / 720;
    const Eigen::Vector2d u(std::cos(a), std::sin(a)), v(-std::sin(a), std::cos(a));
    double umin = 1e9, umax = -1e9, vmin = 1e9, vmax = -1e9;
    for (const auto& p : pts) {
      umin = std::min(umin, p.dot(u));
      umax = std::max(umax, p.dot(u));
      vmin = std::min(vmin, p.dot(v));
      vmax = std::max(vmax, p.dot(v));
    }
    EXPECT_LE(area, (umax - umin) * (vmax - vmin) + 1e-9);
  }
  for (const auto& p : pts) EXPECT_GE(r.DistanceToBoundary(p), 0.0);
}

TEST(MinAreaRectangleTest, DegenerateAndEmpty) {
  EXPECT_THROW(MinAreaRectangle({}), std::invalid_argument);
  const Rectangle2d seg = MinAreaRectangle({{0, 0}, {2, 0}});
  EXPECT_NEAR(seg.half_extents.x(), 1.0, 1e-12);
  EXPECT_NEAR(seg.half_extents.y(), 0.0, 1e-12);
}

TEST(Rectangle2dTest, DistanceToBoundary) {
  Rectangle2d r;
  r.half_extents = Eigen::Vector2d(1.0, 0.5);
  EXPECT_DOUBLE_EQ(r.DistanceToBoundary({0, 0}), 0.5);
  EXPECT_NEAR(r.DistanceToBoundary({0.9, 0}), 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(r.DistanceToBoundary({2, 0}), 1.0);
  EXPECT_DOUBLE_EQ(r.DistanceToBoundary({4, 4.5}), 5.0);
}

TEST(FitCircleTest, FitsANoisyArc) {
  std::mt19937 rng(2);
  std::normal_distribution<double> noise(0.0, 0.0005);
  Points arc;
  for (int i = 0; i < 200; ++i) {
    const double a = -0.3 + 2.0 * i / 199.0;  // about 115 degrees of arc
    arc.emplace_back(0.4 + 0.035 * std::cos(a) + noise(rng),
                     -0.1 + 0.035 * std::sin(a) + noise(rng));
  }
  const auto c = FitCircle(arc);
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR(c->center.x(), 0.4, 0.002);
  EXPECT_NEAR(c->center.y(), -0.1, 0.002);
  EXPECT_NEAR(c->radius_m, 0.035, 0.002);
  EXPECT_LT(c->rms_m, 0.001);
}

TEST(FitCircleTest, RejectsTooFewOrCollinearPoints) {
  EXPECT_FALSE(FitCircle({{0, 0}, {1, 1}}).has_value());
  EXPECT_FALSE(FitCircle({{0, 0}, {1, 1}, {2, 2}, {3, 3}}).has_value());
}

}  // namespace
}  // namespace pickplace::segmentation
