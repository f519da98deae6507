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

/// A plain point. The reference loops run on raw arithmetic because the same loops on Eigen
/// types take about fifty times longer in the Debug + AddressSanitizer builds the tests run in.
struct P3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

inline P3 ToP3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
inline Eigen::Vector3d ToEigen(const P3& p) { return {p.x, p.y, p.z}; }
inline double Distance(const P3& a, const P3& b) {
  return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) +
                   (a.z - b.z) * (a.z - b.z));
}
inline double Dot(const P3& a, const Eigen::Vector3d& d) {
  return a.x * d.x() + a.y * d.y() + a.z * d.z();
}

/// Points of a solid (a surface grid, plus a few interior points) with a bound on how far any
/// point of the surface is from the nearest sample.
struct Samples {
  std::vector<P3> points;
  double surface_covering_m = 0.0;
};

/// A box or a cylinder as plain numbers, with the textbook point queries, written independently
/// of the library's.
class Solid {
 public:
  explicit Solid(const Shape& shape) {
    const Eigen::Isometry3d& X =
        std::visit([](const auto& s) -> const Eigen::Isometry3d& { return s.pose(); }, shape);
    origin_ = ToP3(X.translation());
    for (int k = 0; k < 3; ++k) axes_[k] = ToP3(X.linear().col(k));
    if (const auto* box = std::get_if<OrientedBox>(&shape)) {
      is_box_ = true;
      half_ = ToP3(box->half_extents());
    } else {
      const auto& c = std::get<Cylinder>(shape);
      radius_ = c.radius();
      half_ = {c.radius(), c.radius(), 0.5 * c.height()};
    }
  }

  /// Coordinates of a point in the solid's frame.
  P3 Local(const P3& p) const {
    const P3 d{p.x - origin_.x, p.y - origin_.y, p.z - origin_.z};
    return {Dot3(axes_[0], d), Dot3(axes_[1], d), Dot3(axes_[2], d)};
  }
  P3 World(const P3& q) const {
    return {origin_.x + q.x * axes_[0].x + q.y * axes_[1].x + q.z * axes_[2].x,
            origin_.y + q.x * axes_[0].y + q.y * axes_[1].y + q.z * axes_[2].y,
            origin_.z + q.x * axes_[0].z + q.y * axes_[1].z + q.z * axes_[2].z};
  }

  /// Signed distance to the surface, negative inside: for a box the distance to the clamped
  /// point outside and to the nearest face inside; for a cylinder the same for the rectangle
  /// [0, r] x [-h/2, h/2] in the (radial, axial) half-plane.
  double SignedDistance(const P3& p) const {
    const P3 q = Local(p);
    double ex, ey, ez;
    if (is_box_) {
      ex = std::abs(q.x) - half_.x;
      ey = std::abs(q.y) - half_.y;
      ez = std::abs(q.z) - half_.z;
    } else {
      ex = std::sqrt(q.x * q.x + q.y * q.y) - radius_;
      ey = -kHuge;
      ez = std::abs(q.z) - half_.z;
    }
    const double ox = std::max(ex, 0.0);
    const double oy = std::max(ey, 0.0);
    const double oz = std::max(ez, 0.0);
    return std::sqrt(ox * ox + oy * oy + oz * oz) + std::min(std::max({ex, ey, ez}), 0.0);
  }

  /// For a box: inside it when every face is pushed out by `tolerance`.
  bool InInflatedBox(const P3& p, double tolerance) const {
    const P3 q = Local(p);
    return std::abs(q.x) <= half_.x + tolerance && std::abs(q.y) <= half_.y + tolerance &&
           std::abs(q.z) <= half_.z + tolerance;
  }

  /// Surface samples with spacing at most `spacing_m`, plus interior points unless
  /// `surface_only`. A box gets a grid on each face, so every face point is within half a grid
  /// diagonal of a sample. A cylinder gets rings on the side (axial step dz, angular step dphi)
  /// and on the caps (radial step dr): a side point is within sqrt((dz/2)^2 + (r dphi/2)^2) of a
  /// sample and a cap point within sqrt((dr/2)^2 + (r dphi/2)^2), since the squared distance
  /// between (rho, phi) and (rho_i, phi_j) is (rho - rho_i)^2 + 2 rho rho_i (1 - cos(phi -
  /// phi_j)) and 1 - cos d <= d^2 / 2.
  Samples Sample(double spacing_m, bool surface_only = false) const {
    return is_box_ ? SampleBox(spacing_m, surface_only) : SampleCylinder(spacing_m, surface_only);
  }

 private:
  static constexpr double kHuge = 1e300;
  static double Dot3(const P3& a, const P3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

  Samples SampleBox(double spacing_m, bool surface_only) const {
    const std::array<double, 3> h = {half_.x, half_.y, half_.z};
    std::array<int, 3> cells{};
    std::array<double, 3> step{};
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
            std::array<double, 3> q{};
            q[k] = sign * h[k];
            q[i] = -h[i] + a * step[i];
            q[j] = -h[j] + b * step[j];
            samples.points.push_back(World({q[0], q[1], q[2]}));
          }
        }
      }
    }
    if (surface_only) return samples;
    for (const double x : {-0.5, 0.0, 0.5}) {
      for (const double y : {-0.5, 0.0, 0.5}) {
        for (const double z : {-0.5, 0.0, 0.5}) {
          samples.points.push_back(World({x * h[0], y * h[1], z * h[2]}));
        }
      }
    }
    return samples;
  }

  Samples SampleCylinder(double spacing_m, bool surface_only) const {
    const double r = radius_;
    const double half_height = half_.z;
    const int n_phi = std::max(8, static_cast<int>(std::ceil(2.0 * kPi * r / spacing_m)));
    const int n_z = std::max(1, static_cast<int>(std::ceil(2.0 * half_height / spacing_m)));
    const int n_r = std::max(1, static_cast<int>(std::ceil(r / spacing_m)));
    const double dphi = 2.0 * kPi / n_phi;
    const double dz = 2.0 * half_height / n_z;
    const double dr = r / n_r;
    Samples samples;
    samples.surface_covering_m =
        std::max(std::hypot(0.5 * dz, 0.5 * r * dphi), std::hypot(0.5 * dr, 0.5 * r * dphi));
    std::vector<double> cosines(n_phi), sines(n_phi);
    for (int k = 0; k < n_phi; ++k) {
      cosines[k] = std::cos(k * dphi);
      sines[k] = std::sin(k * dphi);
    }
    const auto ring = [&](double rho, double z) {
      for (int k = 0; k < n_phi; ++k)
        samples.points.push_back(World({rho * cosines[k], rho * sines[k], z}));
    };
    for (int k = 0; k <= n_z; ++k) ring(r, -half_height + k * dz);
    for (const double z : {-half_height, half_height}) {
      samples.points.push_back(World({0, 0, z}));
      for (int k = 1; k < n_r; ++k) ring(k * dr, z);
    }
    if (surface_only) return samples;
    for (const double z : {-0.5 * half_height, 0.0, 0.5 * half_height}) {
      samples.points.push_back(World({0, 0, z}));
      samples.points.push_back(World({0.5 * r, 0, z}));
      samples.points.push_back(World({0, -0.5 * r, z}));
    }
    return samples;
  }

  bool is_box_ = false;
  P3 origin_;
  std::array<P3, 3> axes_;
  P3 half_;  // box half extents; for a cylinder (r, r, h/2)
  double radius_ = 0.0;
};

/// Largest dimension of a shape (box edge, cylinder diameter or height).
inline double LargestDimension(const Shape& shape) {
  if (const auto* box = std::get_if<OrientedBox>(&shape))
    return 2.0 * box->half_extents().maxCoeff();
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
