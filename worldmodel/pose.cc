#include "worldmodel/pose.h"

#include <cmath>

namespace pickplace::worldmodel {

Eigen::Isometry3d MakePose(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = xyz;
  return X;
}

Eigen::Isometry3d MakePose(double x, double y, double z, double roll, double pitch, double yaw) {
  return MakePose(Eigen::Vector3d(x, y, z), Eigen::Vector3d(roll, pitch, yaw));
}

Eigen::Vector3d RpyFromRotation(const Eigen::Matrix3d& R) {
  // R = Rz(y) Ry(p) Rx(r): R(2,0) = -sin p, R(2,1) = cos p sin r, R(2,2) = cos p cos r.
  // atan2 of -R(2,0) against the norm of the last row's other entries keeps full precision near
  // pitch = +-pi/2, where asin would not.
  const double cos_pitch = std::hypot(R(2, 1), R(2, 2));
  const double pitch = std::atan2(-R(2, 0), cos_pitch);
  // Near gimbal lock roll is ill-conditioned (and undefined at the lock: take 0). Yaw is then fit
  // to what Rx(roll) and Ry(pitch) leave, so that any error in roll is absorbed and the rotation
  // is reproduced to rounding everywhere.
  const double roll = cos_pitch < 1e-12 ? 0.0 : std::atan2(R(2, 1), R(2, 2));
  const Eigen::Matrix3d Rz = R * (Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                     .toRotationMatrix()
                                     .transpose();
  return {roll, pitch, std::atan2(Rz(1, 0), Rz(0, 0))};
}

double YawOf(const Eigen::Isometry3d& X) { return std::atan2(X.linear()(1, 0), X.linear()(0, 0)); }

bool IsRigidTransform(const Eigen::Isometry3d& X, double tolerance) {
  if (!X.matrix().allFinite()) return false;
  const Eigen::Matrix3d R = X.linear();
  if (((R.transpose() * R) - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > tolerance) {
    return false;
  }
  return std::abs(R.determinant() - 1.0) <= tolerance;
}

}  // namespace pickplace::worldmodel
