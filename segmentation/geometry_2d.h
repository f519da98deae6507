#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

namespace pickplace::segmentation {

/// Planar geometry on points of a plane (e.g. a table's in-plane coordinates), metres.

/// The convex hull of a point set, counter-clockwise, without repeated or collinear vertices
/// (Andrew's monotone chain). Fewer than three distinct points give those points.
std::vector<Eigen::Vector2d> ConvexHull2d(std::vector<Eigen::Vector2d> points);

/// True when `p` lies in the counter-clockwise convex polygon `hull` grown by `margin_m` (>= 0),
/// i.e. within margin_m of it. A polygon of fewer than three vertices contains nothing.
bool InConvexPolygon(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& p,
                     double margin_m = 0.0);

/// Area of a simple polygon (positive when counter-clockwise), square metres.
double PolygonArea(const std::vector<Eigen::Vector2d>& polygon);

/// The intersection of two counter-clockwise convex polygons (Sutherland-Hodgman clipping),
/// counter-clockwise; empty when they do not overlap.
std::vector<Eigen::Vector2d> ConvexIntersection(const std::vector<Eigen::Vector2d>& a,
                                                const std::vector<Eigen::Vector2d>& b);

/// Distance from `p` to the segment [a, b].
double DistanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b);

/// A rectangle in the plane: centre, unit direction of its first axis, half extents along its
/// first and second axes (the second axis is the first turned by +90 degrees).
struct Rectangle2d {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  Eigen::Vector2d axis = Eigen::Vector2d::UnitX();
  Eigen::Vector2d half_extents = Eigen::Vector2d::Zero();

  /// Distance from `p` to the rectangle's boundary.
  double DistanceToBoundary(const Eigen::Vector2d& p) const;
};

/// The smallest-area rectangle enclosing the points (rotating calipers: one side lies on an edge
/// of the convex hull, Freeman & Shapira 1975). Throws std::invalid_argument on no points.
Rectangle2d MinAreaRectangle(const std::vector<Eigen::Vector2d>& points);

/// A circle fitted to points.
struct Circle2d {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius_m = 0.0;
  double rms_m = 0.0;  ///< root-mean-square distance of the points to the circle
};

/// Least-squares circle through the points: the algebraic fit of Kasa (1976) refined by
/// Gauss-Newton on the geometric distances, so that arcs (a can seen from one side) fit as well
/// as full circles. nullopt for fewer than three points or collinear points.
std::optional<Circle2d> FitCircle(const std::vector<Eigen::Vector2d>& points);

}  // namespace pickplace::segmentation
