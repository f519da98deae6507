#include "worldmodel/cylinder.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "worldmodel/pose.h"

namespace pickplace::worldmodel {

namespace {

constexpr double kPi = 3.14159265358979323846;

void CheckTolerance(double tolerance_m) {
  if (!std::isfinite(tolerance_m) || tolerance_m < 0.0) {
    std::ostringstream message;
    message << "Cylinder::Contains: tolerance_m must be finite and >= 0, got " << tolerance_m;
    throw std::invalid_argument(message.str());
  }
}

}  // namespace

Cylinder::Cylinder(const Eigen::Isometry3d& X_F_cylinder, double radius_m, double height_m)
    : X_F_cylinder_(X_F_cylinder), radius_(radius_m), height_(height_m) {
  if (!IsRigidTransform(X_F_cylinder)) {
    throw std::invalid_argument(
        "Cylinder: the pose must be a finite rigid transform (orthonormal rotation, determinant "
        "+1)");
  }
  if (!std::isfinite(radius_m) || radius_m < 0.0 || !std::isfinite(height_m) || height_m < 0.0) {
    std::ostringstream message;
    message << "Cylinder: radius and height must be finite and >= 0, got radius " << radius_m
            << ", height " << height_m;
    throw std::invalid_argument(message.str());
  }
}

double Cylinder::Volume() const { return kPi * radius_ * radius_ * height_; }

double Cylinder::SignedDistance(const Eigen::Vector3d& p_F) const {
  // Exact SDF of a capped cylinder: in the (radial, axial) half-plane it is the SDF of a
  // rectangle [0, r] x [-h/2, h/2].
  const Eigen::Vector3d p_cyl =
      X_F_cylinder_.linear().transpose() * (p_F - X_F_cylinder_.translation());
  const double radial_excess = std::hypot(p_cyl.x(), p_cyl.y()) - radius_;
  const double axial_excess = std::abs(p_cyl.z()) - 0.5 * height_;
  const double outside = std::hypot(std::max(radial_excess, 0.0), std::max(axial_excess, 0.0));
  const double inside = std::min(std::max(radial_excess, axial_excess), 0.0);
  return outside + inside;
}

bool Cylinder::Contains(const Eigen::Vector3d& p_F, double tolerance_m) const {
  CheckTolerance(tolerance_m);
  const Eigen::Vector3d p_cyl =
      X_F_cylinder_.linear().transpose() * (p_F - X_F_cylinder_.translation());
  return std::hypot(p_cyl.x(), p_cyl.y()) <= radius_ + tolerance_m &&
         std::abs(p_cyl.z()) <= 0.5 * height_ + tolerance_m;
}

Eigen::Vector3d Cylinder::Support(const Eigen::Vector3d& direction_F) const {
  // In the cylinder's own frame the radial part of the direction is exactly perpendicular to the
  // axis. Subtracting the axial part in F instead leaves a rounding residue along the axis that,
  // once normalised for a direction almost along the axis, lifts the rim point off the cap.
  const Eigen::Vector3d d = X_F_cylinder_.linear().transpose() * direction_F;
  const double radial_norm = std::hypot(d.x(), d.y());
  Eigen::Vector3d support(0.0, 0.0, d.z() < 0.0 ? -0.5 * height_ : 0.5 * height_);
  // Exactly along the axis every cap point is a support point; the cap centre is the choice.
  if (radial_norm > 0.0) {
    support.x() = radius_ * (d.x() / radial_norm);
    support.y() = radius_ * (d.y() / radial_norm);
  }
  return X_F_cylinder_ * support;
}

Cylinder Cylinder::TransformedBy(const Eigen::Isometry3d& X_G_F) const {
  return Cylinder(X_G_F * X_F_cylinder_, radius_, height_);
}

}  // namespace pickplace::worldmodel
