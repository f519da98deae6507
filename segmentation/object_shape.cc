#include "segmentation/object_shape.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "segmentation/geometry_2d.h"

namespace pickplace::segmentation {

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
      !(circle_to_box_rms > 0.0) || !(max_radius_m > 0.0)) {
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
  const std::optional<Circle2d> circle = FitCircle(side);
  double rect_sum = 0.0;
  for (const auto& p : side) rect_sum += std::pow(rect.DistanceToBoundary(p), 2);
  shape.rectangle_rms_m = std::sqrt(rect_sum / static_cast<double>(side.size()));
  if (!circle) return shape;
  shape.circle_rms_m = circle->rms_m;
  const bool round =
      circle->radius_m <= params.max_radius_m &&
      circle->rms_m <= params.max_circle_rms_m + params.max_circle_rms_fraction * circle->radius_m &&
      circle->rms_m <= params.circle_to_box_rms * shape.rectangle_rms_m;
  if (round) {
    Eigen::Isometry3d X_table_cylinder = Eigen::Isometry3d::Identity();
    X_table_cylinder.translation() = Eigen::Vector3d(circle->center.x(), circle->center.y(), 0.5 * top);
    shape.cylinder = worldmodel::Cylinder(table.X_F_table * X_table_cylinder, circle->radius_m, top);
  }
  return shape;
}

}  // namespace pickplace::segmentation
