#include "worldmodel/oriented_box.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "worldmodel/pose.h"

namespace pickplace::worldmodel {

namespace {

void CheckTolerance(double tolerance_m) {
  if (!std::isfinite(tolerance_m) || tolerance_m < 0.0) {
    std::ostringstream message;
    message << "OrientedBox::Contains: tolerance_m must be finite and >= 0, got " << tolerance_m;
    throw std::invalid_argument(message.str());
  }
}

}  // namespace

OrientedBox::OrientedBox(const Eigen::Isometry3d& X_F_box, const Eigen::Vector3d& half_extents_m)
    : X_F_box_(X_F_box), half_extents_(half_extents_m) {
  if (!IsRigidTransform(X_F_box)) {
    throw std::invalid_argument(
        "OrientedBox: the pose must be a finite rigid transform (orthonormal rotation, "
        "determinant +1)");
  }
  if (!half_extents_m.allFinite() || (half_extents_m.array() < 0.0).any()) {
    std::ostringstream message;
    message << "OrientedBox: half extents must be finite and >= 0, got ["
            << half_extents_m.transpose() << "]";
    throw std::invalid_argument(message.str());
  }
}

double OrientedBox::Volume() const { return 8.0 * half_extents_.prod(); }

std::array<Eigen::Vector3d, 8> OrientedBox::Corners() const {
  std::array<Eigen::Vector3d, 8> corners;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d signs((i & 1) ? 1.0 : -1.0, (i & 2) ? 1.0 : -1.0, (i & 4) ? 1.0 : -1.0);
    corners[i] = X_F_box_ * signs.cwiseProduct(half_extents_);
  }
  return corners;
}

double OrientedBox::SignedDistance(const Eigen::Vector3d& p_F) const {
  // Exact box SDF in the box frame: the outside part is the distance to the clamped point, the
  // inside part the (negative) distance to the nearest face.
  const Eigen::Vector3d p_box = X_F_box_.linear().transpose() * (p_F - X_F_box_.translation());
  const Eigen::Vector3d excess = p_box.cwiseAbs() - half_extents_;
  const double outside = excess.cwiseMax(0.0).norm();
  const double inside = std::min(excess.maxCoeff(), 0.0);
  return outside + inside;
}

bool OrientedBox::Contains(const Eigen::Vector3d& p_F, double tolerance_m) const {
  CheckTolerance(tolerance_m);
  const Eigen::Vector3d p_box = X_F_box_.linear().transpose() * (p_F - X_F_box_.translation());
  return (p_box.cwiseAbs().array() <= (half_extents_.array() + tolerance_m)).all();
}

Eigen::Vector3d OrientedBox::Support(const Eigen::Vector3d& direction_F) const {
  const Eigen::Vector3d d_box = X_F_box_.linear().transpose() * direction_F;
  Eigen::Vector3d corner_box;
  for (int k = 0; k < 3; ++k) {
    corner_box[k] = d_box[k] < 0.0 ? -half_extents_[k] : half_extents_[k];
  }
  return X_F_box_ * corner_box;
}

OrientedBox OrientedBox::TransformedBy(const Eigen::Isometry3d& X_G_F) const {
  return OrientedBox(X_G_F * X_F_box_, half_extents_);
}

}  // namespace pickplace::worldmodel
