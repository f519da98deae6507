#pragma once

#include <Eigen/Geometry>

namespace pickplace::worldmodel {

/// A pose from a translation (metres) and URDF-style fixed-axis roll, pitch, yaw (radians):
/// R = Rz(yaw) * Ry(pitch) * Rx(roll).
Eigen::Isometry3d MakePose(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy = {0, 0, 0});

/// Shorthand for MakePose({x, y, z}, {roll, pitch, yaw}).
Eigen::Isometry3d MakePose(double x, double y, double z, double roll = 0, double pitch = 0,
                           double yaw = 0);

/// Roll, pitch, yaw (radians) of a rotation, the inverse of MakePose's convention; pitch in
/// [-pi/2, pi/2].
Eigen::Vector3d RpyFromRotation(const Eigen::Matrix3d& R);

/// Heading of a pose's x axis in its parent's xy-plane, radians in (-pi, pi].
double YawOf(const Eigen::Isometry3d& X);

/// True when every entry of the pose is finite and its linear part is a rotation (orthonormal,
/// determinant +1) within `tolerance`.
bool IsRigidTransform(const Eigen::Isometry3d& X, double tolerance = 1e-6);

}  // namespace pickplace::worldmodel
