#include "drivers/sim/raycaster.h"

#include <cmath>
#include <limits>

namespace pickplace::drivers::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Slab test in the box frame. Returns the entry distance and the entry face's normal (box frame);
// rays starting inside the box report no hit, as a sensor inside a solid sees nothing useful.
bool RayBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& half,
            double tmin, double tmax, double* t_hit, Eigen::Vector3d* n_box) {
  double t0 = -kInf, t1 = kInf;
  int axis = -1;
  double sign = 0.0;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-300) {
      if (std::abs(o[k]) > half[k]) return false;
      continue;
    }
    const double inv = 1.0 / d[k];
    double a = (-half[k] - o[k]) * inv;
    double b = (half[k] - o[k]) * inv;
    double s = -1.0;  // entering through the -half face when d[k] > 0
    if (a > b) {
      std::swap(a, b);
      s = 1.0;
    }
    if (a > t0) {
      t0 = a;
      axis = k;
      sign = s;
    }
    t1 = std::min(t1, b);
    if (t0 > t1) return false;
  }
  if (axis < 0 || t0 < tmin || t0 > tmax) return false;
  *t_hit = t0;
  *n_box = Eigen::Vector3d::Zero();
  (*n_box)[axis] = sign;
  return true;
}

bool RayCylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double r, double hh,
                 double tmin, double tmax, double* t_hit, Eigen::Vector3d* n_cyl) {
  double best = kInf;
  Eigen::Vector3d best_n;
  // Side: |o_xy + t d_xy| = r.
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > 1e-300) {
    const double b = o.x() * d.x() + o.y() * d.y();
    const double c = o.x() * o.x() + o.y() * o.y() - r * r;
    const double disc = b * b - a * c;
    if (disc >= 0.0) {
      const double t = (-b - std::sqrt(disc)) / a;  // entry through the side
      const double z = o.z() + t * d.z();
      if (t >= tmin && t <= tmax && std::abs(z) <= hh) {
        best = t;
        best_n = Eigen::Vector3d(o.x() + t * d.x(), o.y() + t * d.y(), 0.0).normalized();
      }
    }
  }
  // Caps: entering through z = +hh from above or z = -hh from below.
  if (std::abs(d.z()) > 1e-300) {
    const double zc = d.z() < 0 ? hh : -hh;
    const double t = (zc - o.z()) / d.z();
    if (t >= tmin && t <= tmax && t < best) {
      const double x = o.x() + t * d.x();
      const double y = o.y() + t * d.y();
      if (x * x + y * y <= r * r) {
        best = t;
        best_n = Eigen::Vector3d(0, 0, d.z() < 0 ? 1.0 : -1.0);
      }
    }
  }
  if (best == kInf) return false;
  *t_hit = best;
  *n_cyl = best_n;
  return true;
}

}  // namespace

Raycaster::Raycaster(std::vector<worldmodel::Solid> solids, bool with_floor,
                     double floor_half_size_m)
    : solids_(std::move(solids)), with_floor_(with_floor), floor_half_size_m_(floor_half_size_m) {
  for (std::size_t i = 0; i < solids_.size(); ++i) {
    const int index = static_cast<int>(i);
    if (const auto* box = std::get_if<worldmodel::OrientedBox>(&solids_[i].shape)) {
      boxes_.push_back({box->pose().linear(), box->center(), box->half_extents(), index});
    } else if (const auto* cyl = std::get_if<worldmodel::Cylinder>(&solids_[i].shape)) {
      cylinders_.push_back(
          {cyl->pose().linear(), cyl->center(), cyl->radius(), 0.5 * cyl->height(), index});
    }
  }
}

std::optional<RayHit> Raycaster::Cast(const Eigen::Vector3d& origin,
                                      const Eigen::Vector3d& direction, double max_range_m,
                                      double min_range_m) const {
  RayHit hit;
  double best = max_range_m;
  bool found = false;
  double t;
  Eigen::Vector3d n;
  for (const auto& b : boxes_) {
    const Eigen::Vector3d o = b.R_world_box.transpose() * (origin - b.center);
    const Eigen::Vector3d d = b.R_world_box.transpose() * direction;
    if (RayBox(o, d, b.half, min_range_m, best, &t, &n)) {
      best = t;
      found = true;
      hit = RayHit{t, b.R_world_box * n, b.solid};
    }
  }
  for (const auto& c : cylinders_) {
    const Eigen::Vector3d o = c.R_world_cyl.transpose() * (origin - c.center);
    const Eigen::Vector3d d = c.R_world_cyl.transpose() * direction;
    if (RayCylinder(o, d, c.radius, c.half_height, min_range_m, best, &t, &n)) {
      best = t;
      found = true;
      hit = RayHit{t, c.R_world_cyl * n, c.solid};
    }
  }
  if (with_floor_ && direction.z() < 0.0 && origin.z() > 0.0) {
    t = -origin.z() / direction.z();
    if (t >= min_range_m && t <= best) {
      const Eigen::Vector3d p = origin + t * direction;
      if (std::abs(p.x()) <= floor_half_size_m_ && std::abs(p.y()) <= floor_half_size_m_) {
        found = true;
        hit = RayHit{t, Eigen::Vector3d::UnitZ(), -1};
      }
    }
  }
  if (!found) return std::nullopt;
  return hit;
}

bool Raycaster::SegmentBlocked(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                               double end_slack_m) const {
  const Eigen::Vector3d delta = to - from;
  const double length = delta.norm();
  if (length <= end_slack_m) return false;
  return Cast(from, delta / length, length - end_slack_m).has_value();
}

}  // namespace pickplace::drivers::sim
