#pragma once

#include <array>

#include <Eigen/Geometry>

namespace pickplace::worldmodel {

/// A solid box: a pose (centre and axes) in some frame F and half extents along its own axes.
/// Copyable value. Throws std::invalid_argument on a non-rigid pose or a negative or non-finite
/// half extent (zero is allowed: a flat or degenerate box).
class OrientedBox {
 public:
  OrientedBox(const Eigen::Isometry3d& X_F_box, const Eigen::Vector3d& half_extents_m);

  /// Pose of the box centre in F; the box's axes are the pose's columns.
  const Eigen::Isometry3d& pose() const { return X_F_box_; }
  const Eigen::Vector3d& half_extents() const { return half_extents_; }
  Eigen::Vector3d center() const { return X_F_box_.translation(); }
  Eigen::Vector3d size() const { return 2.0 * half_extents_; }
  double Volume() const;

  /// The 8 corners in F; corner i has sign +1 along axis k when bit k of i is set.
  std::array<Eigen::Vector3d, 8> Corners() const;

  /// Signed distance (metres) from a point in F to the box surface: negative inside.
  double SignedDistance(const Eigen::Vector3d& p_F) const;

  /// True when the point lies inside the box inflated by `tolerance_m` (>= 0) on every face.
  bool Contains(const Eigen::Vector3d& p_F, double tolerance_m = 0.0) const;

  /// A point of the box that is farthest along `direction_F` (any corner on ties).
  Eigen::Vector3d Support(const Eigen::Vector3d& direction_F) const;

  /// The same box expressed in frame G, given X_G_F.
  OrientedBox TransformedBy(const Eigen::Isometry3d& X_G_F) const;

 private:
  Eigen::Isometry3d X_F_box_;
  Eigen::Vector3d half_extents_;
};

}  // namespace pickplace::worldmodel
