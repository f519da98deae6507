#pragma once

#include <Eigen/Geometry>

namespace pickplace::worldmodel {

/// A solid circular cylinder: a pose whose origin is the centre and whose z axis is the cylinder
/// axis, a radius and a height (along z, centred on the origin). In scenes cylinders stand upright
/// (the soup can), but every test here works for any orientation. Throws std::invalid_argument on
/// a non-rigid pose or a negative or non-finite radius or height.
class Cylinder {
 public:
  Cylinder(const Eigen::Isometry3d& X_F_cylinder, double radius_m, double height_m);

  const Eigen::Isometry3d& pose() const { return X_F_cylinder_; }
  double radius() const { return radius_; }
  double height() const { return height_; }
  Eigen::Vector3d center() const { return X_F_cylinder_.translation(); }
  /// Unit axis direction in F.
  Eigen::Vector3d axis() const { return X_F_cylinder_.linear().col(2); }
  double Volume() const;

  /// Signed distance (metres) from a point in F to the cylinder surface: negative inside.
  double SignedDistance(const Eigen::Vector3d& p_F) const;

  /// True when the point lies inside the cylinder inflated by `tolerance_m` (>= 0) radially
  /// and at both caps.
  bool Contains(const Eigen::Vector3d& p_F, double tolerance_m = 0.0) const;

  /// A point of the cylinder that is farthest along `direction_F`.
  Eigen::Vector3d Support(const Eigen::Vector3d& direction_F) const;

  /// The same cylinder expressed in frame G, given X_G_F.
  Cylinder TransformedBy(const Eigen::Isometry3d& X_G_F) const;

 private:
  Eigen::Isometry3d X_F_cylinder_;
  double radius_;
  double height_;
};

}  // namespace pickplace::worldmodel
