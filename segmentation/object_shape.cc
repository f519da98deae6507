#include "segmentation/object_shape.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "segmentation/geometry_2d.h"

namespace pickplace::segmentation {

namespace {

// How well straight faces explain points: the smallest RMS distance of the points to the
// boundary of their bounding rectangle, over the orientations of their convex hull's edges (one
// or two faces of a box lie on such a rectangle; an arc of a can lies on none).
double RectangleRms(const std::vector<Eigen::Vector2d>& points) {
  const std::vector<Eigen::Vector2d> hull = ConvexHull2d(points);
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d edge = hull[(i + 1) % hull.size()] - hull[i];
    if (edge.norm() < 1e-9) continue;
    const Eigen::Vector2d u = edge.normalized(), v(-u.y(), u.x());
    double umin = std::numeric_limits<double>::infinity(), umax = -umin, vmin = umin, vmax = -umin;
    for (const auto& p : hull) {
      umin = std::min(umin, p.dot(u));
      umax = std::max(umax, p.dot(u));
      vmin = std::min(vmin, p.dot(v));
      vmax = std::max(vmax, p.dot(v));
    }
    double sum = 0.0;
    for (const auto& p : points) {
      const double pu = p.dot(u), pv = p.dot(v);
      const double d = std::min({pu - umin, umax - pu, pv - vmin, vmax - pv});
      sum += d * d;
    }
    best = std::min(best, sum);
  }
  return std::isfinite(best) ? std::sqrt(best / static_cast<double>(points.size())) : 0.0;
}

}  // namespace

void ShapeParams::Validate() const {
  const auto bad = [](const std::string& what) {
    throw std::invalid_argument("ShapeParams: " + what);
  };
  if (!(top_quantile > 0.0 && top_quantile <= 1.0)) bad("top_quantile must be in (0, 1]");
  if (!(side_max_tilt_rad >= 0.0 && side_max_tilt_rad <= M_PI / 2)) {
    bad("side_max_tilt_rad must be in [0, pi/2]");
  }
  if (min_side_points < 3) bad("min_side_points must be >= 3");
  if (!(max_circle_rms_m >= 0.0) || !(max_circle_rms_fraction >= 0.0) ||
      !(circle_to_box_rms > 0.0) || !(max_radius_m > 0.0) || !(max_diameter_to_footprint > 0.0)) {
    bad("circle thresholds must be >= 0 (ratio and radius > 0)");
  }
}

ObjectShape FitObjectShape(const std::vector<Eigen::Vector3d>& points,
                           const std::vector<Eigen::Vector3d>& normals, const Table& table,
                           const ShapeParams& params) {
  params.Validate();
  if (points.empty()) throw std::invalid_argument("FitObjectShape: no points");
  if (!normals.empty() && normals.size() != points.size()) {
    throw std::invalid_argument("FitObjectShape: " + std::to_string(normals.size()) +
                                " normals for " + std::to_string(points.size()) + " points");
  }
  // Table coordinates: x, y on the table, z = height above it.
  const Eigen::Isometry3d X_table_F = table.X_F_table.inverse();
  std::vector<Eigen::Vector2d> footprint;
  std::vector<double> heights;
  std::vector<Eigen::Vector2d> side;
  footprint.reserve(points.size());
  heights.reserve(points.size());
  const double sin_side = std::sin(params.side_max_tilt_rad);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) continue;
    const Eigen::Vector3d q = X_table_F * points[i];
    footprint.push_back(q.head<2>());
    heights.push_back(q.z());
    if (!normals.empty() && normals[i].allFinite() &&
        std::abs(normals[i].dot(table.up)) <= sin_side) {
      side.push_back(q.head<2>());
    }
  }
  if (footprint.empty()) throw std::invalid_argument("FitObjectShape: no finite points");
  const std::size_t top_index = std::min(
      heights.size() - 1, static_cast<std::size_t>(params.top_quantile * (heights.size() - 1)));
  std::nth_element(heights.begin(), heights.begin() + top_index, heights.end());
  const double top = std::max(heights[top_index], 0.0);

  const Rectangle2d rect = MinAreaRectangle(footprint);
  const Eigen::Vector2d perp(-rect.axis.y(), rect.axis.x());
  Eigen::Isometry3d X_table_box = Eigen::Isometry3d::Identity();
  X_table_box.linear().col(0) = Eigen::Vector3d(rect.axis.x(), rect.axis.y(), 0.0);
  X_table_box.linear().col(1) = Eigen::Vector3d(perp.x(), perp.y(), 0.0);
  X_table_box.linear().col(2) = Eigen::Vector3d::UnitZ();
  X_table_box.translation() = Eigen::Vector3d(rect.center.x(), rect.center.y(), 0.5 * top);
  ObjectShape shape;
  shape.box = worldmodel::OrientedBox(
      table.X_F_table * X_table_box,
      Eigen::Vector3d(rect.half_extents.x(), rect.half_extents.y(), 0.5 * top));

  if (static_cast<int>(side.size()) < params.min_side_points) return shape;
  // A random subsample (fixed seed, so deterministic) is plenty for the two fits; a regular stride
  // could alias with the order of the points.
  constexpr std::size_t kMaxSidePoints = 500;
  if (side.size() > kMaxSidePoints) {
    std::mt19937 rng(1);
    for (std::size_t k = 0; k < kMaxSidePoints; ++k) {
      std::swap(side[k], side[k + rng() % (side.size() - k)]);
    }
    side.resize(kMaxSidePoints);
  }
  const std::optional<Circle2d> circle = FitCircle(side);
  shape.rectangle_rms_m = RectangleRms(side);
  if (!circle) return shape;
  shape.circle_rms_m = circle->rms_m;
  // The circle must also be the footprint's: centred in it and no wider than it (a nearly
  // straight face fits an arc of a large circle as well).
  const Eigen::Vector2d offset = circle->center - rect.center;
  const bool centred = std::abs(offset.dot(rect.axis)) <= rect.half_extents.x() &&
                       std::abs(offset.dot(perp)) <= rect.half_extents.y();
  const double footprint_size = 2.0 * rect.half_extents.maxCoeff();
  const bool round = circle->radius_m <= params.max_radius_m && centred &&
                     2.0 * circle->radius_m <= params.max_diameter_to_footprint * footprint_size &&
                     circle->rms_m <= params.max_circle_rms_m +
                                          params.max_circle_rms_fraction * circle->radius_m &&
                     circle->rms_m <= params.circle_to_box_rms * shape.rectangle_rms_m;
  if (round) {
    Eigen::Isometry3d X_table_cylinder = Eigen::Isometry3d::Identity();
    X_table_cylinder.translation() =
        Eigen::Vector3d(circle->center.x(), circle->center.y(), 0.5 * top);
    shape.cylinder =
        worldmodel::Cylinder(table.X_F_table * X_table_cylinder, circle->radius_m, top);
  }
  return shape;
}

}  // namespace pickplace::segmentation
