#pragma once

// Reference computations for the geometry tests, independent of the code under test: surface
// samplers with a provable covering radius, analytic support functions, and seeded random
// shapes. The samplers use only a shape's pose and dimensions; nothing here calls Overlaps,
// Distance, Support or PenetrationDepth.

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "worldmodel/cylinder.h"
#include "worldmodel/oriented_box.h"
#include "worldmodel/shape.h"

namespace pickplace::worldmodel::reference {

constexpr double kPi = 3.14159265358979323846;

/// Points of a solid (surface grid plus a few interior points) in the shape's frame, with a bound
/// on how far any point of the surface is from the nearest sample.
struct Samples {
  std::vector<Eigen::Vector3d> points;
  double surface_covering_m = 0.0;
};

/// A grid on each of the six faces with spacing at most `spacing_m` along each face axis, so every
/// face point is within half a grid diagonal of a sample; plus, unless `surface_only`, the centre
/// and a 3x3x3 interior grid.
inline Samples SampleBox(const OrientedBox& box, double spacing_m, bool surface_only = false) {
  const Eigen::Vector3d h = box.half_extents();
  std::array<int, 3> cells{};
  Eigen::Vector3d step;
  for (int k = 0; k < 3; ++k) {
    cells[k] = std::max(1, static_cast<int>(std::ceil(2.0 * h[k] / spacing_m)));
    step[k] = 2.0 * h[k] / cells[k];
  }
  Samples samples;
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3;
    const int j = (k + 2) % 3;
    samples.surface_covering_m =
        std::max(samples.surface_covering_m, 0.5 * std::hypot(step[i], step[j]));
    for (const double sign : {-1.0, 1.0}) {
      for (int a = 0; a <= cells[i]; ++a) {
        for (int b = 0; b <= cells[j]; ++b) {
          Eigen::Vector3d q;
          q[k] = sign * h[k];
          q[i] = -h[i] + a * step[i];
          q[j] = -h[j] + b * step[j];
          samples.points.push_back(box.pose() * q);
        }
      }
    }
  }
  if (surface_only) return samples;
  for (const double x : {-0.5, 0.0, 0.5}) {
    for (const double y : {-0.5, 0.0, 0.5}) {
      for (const double z : {-0.5, 0.0, 0.5}) {
        samples.points.push_back(box.pose() * h.cwiseProduct(Eigen::Vector3d(x, y, z)));
      }
    }
  }
  return samples;
}

/// Rings on the side (axial step dz, angular step dphi) and on the caps (radial step dr): a side
/// point is within sqrt((dz/2)^2 + (r dphi/2)^2) of a sample, a cap point within
/// sqrt((dr/2)^2 + (r dphi/2)^2) (chord <= arc, and 2 rho rho_i (1 - cos d) <= r^2 d^2). Unless
/// `surface_only`, a few points on and around the axis are added.
inline Samples SampleCylinder(const Cylinder& cylinder, double spacing_m,
                              bool surface_only = false) {
  const double r = cylinder.radius();
  const double half_height = 0.5 * cylinder.height();
  const int n_phi = std::max(8, static_cast<int>(std::ceil(2.0 * kPi * r / spacing_m)));
  const int n_z = std::max(1, static_cast<int>(std::ceil(cylinder.height() / spacing_m)));
  const int n_r = std::max(1, static_cast<int>(std::ceil(r / spacing_m)));
  const double dphi = 2.0 * kPi / n_phi;
  const double dz = cylinder.height() / n_z;
  const double dr = r / n_r;
  Samples samples;
  samples.surface_covering_m =
      std::max(std::hypot(0.5 * dz, 0.5 * r * dphi), std::hypot(0.5 * dr, 0.5 * r * dphi));
  const auto ring = [&](double rho, double z) {
    for (int k = 0; k < n_phi; ++k) {
      const double phi = k * dphi;
      samples.points.push_back(cylinder.pose() *
                               Eigen::Vector3d(rho * std::cos(phi), rho * std::sin(phi), z));
    }
  };
  for (int k = 0; k <= n_z; ++k) ring(r, -half_height + k * dz);
  for (const double z : {-half_height, half_height}) {
    samples.points.push_back(cylinder.pose() * Eigen::Vector3d(0, 0, z));
    for (int k = 1; k < n_r; ++k) ring(k * dr, z);
  }
  if (surface_only) return samples;
  for (const double z : {-0.5 * half_height, 0.0, 0.5 * half_height}) {
    samples.points.push_back(cylinder.pose() * Eigen::Vector3d(0, 0, z));
    samples.points.push_back(cylinder.pose() * Eigen::Vector3d(0.5 * r, 0, z));
    samples.points.push_back(cylinder.pose() * Eigen::Vector3d(0, -0.5 * r, z));
  }
  return samples;
}

inline Samples SampleShape(const Shape& shape, double spacing_m) {
  if (const auto* box = std::get_if<OrientedBox>(&shape)) return SampleBox(*box, spacing_m);
  return SampleCylinder(std::get<Cylinder>(shape), spacing_m);
}

/// Largest dimension of a shape (box edge, cylinder diameter or height).
inline double LargestDimension(const Shape& shape) {
  if (const auto* box = std::get_if<OrientedBox>(&shape)) return 2.0 * box->half_extents().maxCoeff();
  const auto& c = std::get<Cylinder>(shape);
  return std::max(2.0 * c.radius(), c.height());
}

/// Half the width of the shape's projection on the unit direction u, from the definition.
inline double ProjectedRadius(const Shape& shape, const Eigen::Vector3d& u) {
  if (const auto* box = std::get_if<OrientedBox>(&shape)) {
    double radius = 0.0;
    for (int k = 0; k < 3; ++k) {
      radius += box->half_extents()[k] * std::abs(u.dot(box->pose().linear().col(k)));
    }
    return radius;
  }
  const auto& c = std::get<Cylinder>(shape);
  const Eigen::Vector3d axis = c.pose().linear().col(2);
  const double along = u.dot(axis);
  return 0.5 * c.height() * std::abs(along) + c.radius() * (u - along * axis).norm();
}

/// A point of the shape farthest along d, from the definition (corner by signs; cap rim point).
inline Eigen::Vector3d SupportPoint(const Shape& shape, const Eigen::Vector3d& d) {
  if (const auto* box = std::get_if<OrientedBox>(&shape)) {
    Eigen::Vector3d p = box->pose().translation();
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d axis = box->pose().linear().col(k);
      p += (axis.dot(d) >= 0.0 ? 1.0 : -1.0) * box->half_extents()[k] * axis;
    }
    return p;
  }
  const auto& c = std::get<Cylinder>(shape);
  const Eigen::Matrix3d R = c.pose().linear();
  const double along = d.dot(R.col(2));
  Eigen::Vector3d p = c.pose().translation() + (along >= 0.0 ? 0.5 : -0.5) * c.height() * R.col(2);
  // The radial direction from its components on the frame's x and y axes, so that it stays
  // perpendicular to the axis even when d is almost along it.
  const double x = d.dot(R.col(0));
  const double y = d.dot(R.col(1));
  const double rho = std::hypot(x, y);
  if (rho > 0.0) p += c.radius() * (x / rho * R.col(0) + y / rho * R.col(1));
  return p;
}

inline Eigen::Isometry3d PoseFrom(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = t;
  return X;
}

inline double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

inline double LogUniform(std::mt19937_64& rng, double lo, double hi) {
  return std::exp(Uniform(rng, std::log(lo), std::log(hi)));
}

inline Eigen::Vector3d RandomUnitVector(std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  Eigen::Vector3d v;
  do {
    v = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
  } while (v.norm() < 1e-6);
  return v.normalized();
}

/// Uniformly distributed rotation (normalised Gaussian quaternion).
inline Eigen::Matrix3d RandomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
  return q.normalized().toRotationMatrix();
}

/// One of the 24 exact axis-aligned rotations (a signed permutation with determinant +1).
inline Eigen::Matrix3d RandomAxisAlignedRotation(std::mt19937_64& rng) {
  std::array<int, 3> perm = {0, 1, 2};
  std::shuffle(perm.begin(), perm.end(), rng);
  Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
  for (int k = 0; k < 3; ++k) R(perm[k], k) = (rng() & 1) ? 1.0 : -1.0;
  if (R.determinant() < 0) R.col(2) = -R.col(2);
  return R;
}

inline Eigen::Matrix3d RotationAbout(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

/// Exact rotation about z by `angle` (columns 2 stays exactly (0, 0, 1)).
inline Eigen::Matrix3d RotationZ(double angle) {
  Eigen::Matrix3d R;
  R << std::cos(angle), -std::sin(angle), 0, std::sin(angle), std::cos(angle), 0, 0, 0, 1;
  return R;
}

/// An orientation for a second shape relative to a first one's R: often related (edges or axes
/// exactly parallel, or parallel to within 1e-12 .. 1e-4 rad), otherwise random.
inline Eigen::Matrix3d RelatedRotation(std::mt19937_64& rng, const Eigen::Matrix3d& R,
                                       bool keep_z_axis) {
  const double pick = Uniform(rng, 0, 1);
  if (pick < 0.2) {
    if (keep_z_axis) {
      // Same axis line, either direction.
      Eigen::Matrix3d flip = Eigen::Matrix3d::Identity();
      if (rng() & 1) flip.diagonal() << 1, -1, -1;
      return R * flip * RotationZ(Uniform(rng, -kPi, kPi));
    }
    return R * RandomAxisAlignedRotation(rng);
  }
  if (pick < 0.3) {
    return R * RotationAbout(RandomUnitVector(rng), LogUniform(rng, 1e-12, 1e-4));
  }
  if (pick < 0.4) return RandomAxisAlignedRotation(rng);
  return RandomRotation(rng);
}

inline Eigen::Matrix3d RandomOrientation(std::mt19937_64& rng) {
  return Uniform(rng, 0, 1) < 0.25 ? RandomAxisAlignedRotation(rng) : RandomRotation(rng);
}

/// Half extents from 5 mm to 25 cm, sometimes a 1 mm slab, rarely a flat (zero) side.
inline Eigen::Vector3d RandomHalfExtents(std::mt19937_64& rng) {
  Eigen::Vector3d h(LogUniform(rng, 0.005, 0.25), LogUniform(rng, 0.005, 0.25),
                    LogUniform(rng, 0.005, 0.25));
  const double pick = Uniform(rng, 0, 1);
  const int axis = static_cast<int>(rng() % 3);
  if (pick < 0.15) {
    h[axis] = 0.0005;
  } else if (pick < 0.17) {
    h[axis] = 0.0;
  }
  return h;
}

/// Radius and height from 5 mm to 25 cm / 1 mm to 50 cm; sometimes a 1 mm disc or 1 mm needle.
inline std::pair<double, double> RandomRadiusHeight(std::mt19937_64& rng) {
  double radius = LogUniform(rng, 0.005, 0.2);
  double height = LogUniform(rng, 0.01, 0.5);
  const double pick = Uniform(rng, 0, 1);
  if (pick < 0.1) {
    height = 0.001;
  } else if (pick < 0.2) {
    radius = 0.0005;
  }
  return {radius, height};
}

inline Shape RandomShapeOfKind(std::mt19937_64& rng, bool box, const Eigen::Matrix3d& R,
                               const Eigen::Vector3d& centre) {
  if (box) return OrientedBox(PoseFrom(R, centre), RandomHalfExtents(rng));
  const auto [radius, height] = RandomRadiusHeight(rng);
  return Cylinder(PoseFrom(R, centre), radius, height);
}

}  // namespace pickplace::worldmodel::reference
