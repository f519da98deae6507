#include "worldmodel/shape.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace pickplace::worldmodel {

std::string ShapeKindName(const Shape& shape) {
  return std::holds_alternative<OrientedBox>(shape) ? "box" : "cylinder";
}

const Eigen::Isometry3d& PoseOf(const Shape& shape) {
  return std::visit([](const auto& s) -> const Eigen::Isometry3d& { return s.pose(); }, shape);
}

Shape WithPose(const Shape& shape, const Eigen::Isometry3d& X_F_shape) {
  if (const auto* box = std::get_if<OrientedBox>(&shape)) {
    return OrientedBox(X_F_shape, box->half_extents());
  }
  const auto& cylinder = std::get<Cylinder>(shape);
  return Cylinder(X_F_shape, cylinder.radius(), cylinder.height());
}

Shape TransformShape(const Shape& shape, const Eigen::Isometry3d& X_G_F) {
  return std::visit([&](const auto& s) -> Shape { return s.TransformedBy(X_G_F); }, shape);
}

double SignedDistance(const Shape& shape, const Eigen::Vector3d& p_F) {
  return std::visit([&](const auto& s) { return s.SignedDistance(p_F); }, shape);
}

bool Contains(const Shape& shape, const Eigen::Vector3d& p_F, double tolerance_m) {
  return std::visit([&](const auto& s) { return s.Contains(p_F, tolerance_m); }, shape);
}

Eigen::Vector3d Support(const Shape& shape, const Eigen::Vector3d& direction_F) {
  return std::visit([&](const auto& s) { return s.Support(direction_F); }, shape);
}

OrientedBox BoundingBox(const Shape& shape) {
  if (const auto* box = std::get_if<OrientedBox>(&shape)) return *box;
  const auto& cylinder = std::get<Cylinder>(shape);
  return OrientedBox(cylinder.pose(), Eigen::Vector3d(cylinder.radius(), cylinder.radius(),
                                                      0.5 * cylinder.height()));
}

double Volume(const Shape& shape) {
  return std::visit([](const auto& s) { return s.Volume(); }, shape);
}

Shape Shrunk(const Shape& shape, double margin_m) {
  if (!std::isfinite(margin_m) || margin_m < 0.0) {
    std::ostringstream message;
    message << "Shrunk: margin_m must be finite and >= 0, got " << margin_m;
    throw std::invalid_argument(message.str());
  }
  if (const auto* box = std::get_if<OrientedBox>(&shape)) {
    return OrientedBox(box->pose(), (box->half_extents().array() - margin_m).cwiseMax(0.0));
  }
  const auto& cylinder = std::get<Cylinder>(shape);
  return Cylinder(cylinder.pose(), std::max(cylinder.radius() - margin_m, 0.0),
                  std::max(cylinder.height() - 2.0 * margin_m, 0.0));
}

}  // namespace pickplace::worldmodel
