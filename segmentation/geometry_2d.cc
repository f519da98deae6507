#include "segmentation/geometry_2d.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>

namespace pickplace::segmentation {
namespace {

double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Akl-Toussaint: the points extreme in eight directions span a convex polygon whose strict
// interior holds no hull vertex, so those points can go before the sort. Usually removes nearly
// all of a dense cloud's points; the hull is unchanged.
void DropInteriorPoints(std::vector<Eigen::Vector2d>& points) {
  if (points.size() < 64) return;
  // Directions in counter-clockwise order: E, NE, N, NW, W, SW, S, SE.
  const std::array<Eigen::Vector2d, 8> dirs = {Eigen::Vector2d(1, 0),  Eigen::Vector2d(1, 1),
                                               Eigen::Vector2d(0, 1),  Eigen::Vector2d(-1, 1),
                                               Eigen::Vector2d(-1, 0), Eigen::Vector2d(-1, -1),
                                               Eigen::Vector2d(0, -1), Eigen::Vector2d(1, -1)};
  std::array<std::size_t, 8> best{};
  std::array<double, 8> best_value;
  best_value.fill(-std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (int d = 0; d < 8; ++d) {
      const double v = dirs[d].dot(points[i]);
      if (v > best_value[d]) {
        best_value[d] = v;
        best[d] = i;
      }
    }
  }
  std::vector<Eigen::Vector2d> poly;
  for (int d = 0; d < 8; ++d) {
    const Eigen::Vector2d& p = points[best[d]];
    if (poly.empty() || p != poly.back()) poly.push_back(p);
  }
  while (poly.size() > 1 && poly.back() == poly.front()) poly.pop_back();
  if (poly.size() < 3) return;
  const auto strictly_inside = [&poly](const Eigen::Vector2d& p) {
    for (std::size_t i = 0; i < poly.size(); ++i) {
      if (Cross(poly[i], poly[(i + 1) % poly.size()], p) <= 0.0) return false;
    }
    return true;
  };
  points.erase(std::remove_if(points.begin(), points.end(), strictly_inside), points.end());
}

}  // namespace

std::vector<Eigen::Vector2d> ConvexHull2d(std::vector<Eigen::Vector2d> points) {
  points.erase(std::remove_if(points.begin(), points.end(),
                              [](const Eigen::Vector2d& p) { return !p.allFinite(); }),
               points.end());
  DropInteriorPoints(points);
  std::sort(points.begin(), points.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() < 3) return points;
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  std::size_t k = 0;
  for (const auto& p : points) {
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], p) <= 0.0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && Cross(hull[k - 2], hull[k - 1], points[i]) <= 0.0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);
  return hull;
}

double PolygonArea(const std::vector<Eigen::Vector2d>& polygon) {
  double twice = 0.0;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const auto& a = polygon[i];
    const auto& b = polygon[(i + 1) % polygon.size()];
    twice += a.x() * b.y() - a.y() * b.x();
  }
  return 0.5 * twice;
}

std::vector<Eigen::Vector2d> ConvexIntersection(const std::vector<Eigen::Vector2d>& a,
                                                const std::vector<Eigen::Vector2d>& b) {
  if (a.size() < 3 || b.size() < 3) return {};
  std::vector<Eigen::Vector2d> out = a;
  for (std::size_t i = 0; i < b.size() && !out.empty(); ++i) {
    const Eigen::Vector2d& e0 = b[i];
    const Eigen::Vector2d& e1 = b[(i + 1) % b.size()];
    std::vector<Eigen::Vector2d> in;
    in.swap(out);
    for (std::size_t j = 0; j < in.size(); ++j) {
      const Eigen::Vector2d& p = in[j];
      const Eigen::Vector2d& q = in[(j + 1) % in.size()];
      const double sp = Cross(e0, e1, p);
      const double sq = Cross(e0, e1, q);
      if (sp >= 0.0) out.push_back(p);
      if ((sp >= 0.0) != (sq >= 0.0)) out.push_back(p + (q - p) * (sp / (sp - sq)));
    }
  }
  if (out.size() < 3) return {};
  return out;
}

double DistanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

bool InConvexPolygon(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& p,
                     double margin_m) {
  const std::size_t n = hull.size();
  if (n < 3) return false;
  // Binary search for the fan triangle (hull[0], hull[k], hull[k + 1]) around p: O(log n).
  bool inside = false;
  if (Cross(hull[0], hull[1], p) >= 0.0 && Cross(hull[0], hull[n - 1], p) <= 0.0) {
    std::size_t lo = 1, hi = n - 1;
    while (hi - lo > 1) {
      const std::size_t mid = (lo + hi) / 2;
      if (Cross(hull[0], hull[mid], p) >= 0.0) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    inside = Cross(hull[lo], hull[lo + 1], p) >= 0.0;
  }
  if (inside || margin_m <= 0.0) return inside;
  for (std::size_t i = 0; i < n; ++i) {
    if (DistanceToSegment(p, hull[i], hull[(i + 1) % n]) <= margin_m) return true;
  }
  return false;
}

double Rectangle2d::DistanceToBoundary(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d perp(-axis.y(), axis.x());
  const Eigen::Vector2d d = p - center;
  const double u = std::abs(d.dot(axis)) - half_extents.x();
  const double v = std::abs(d.dot(perp)) - half_extents.y();
  if (u <= 0.0 && v <= 0.0) return -std::max(u, v);  // inside: distance to the nearest side
  return Eigen::Vector2d(std::max(u, 0.0), std::max(v, 0.0)).norm();
}

Rectangle2d MinAreaRectangle(const std::vector<Eigen::Vector2d>& points) {
  if (points.empty()) throw std::invalid_argument("MinAreaRectangle: no points");
  const std::vector<Eigen::Vector2d> hull = ConvexHull2d(points);
  Rectangle2d best;
  if (hull.empty()) throw std::invalid_argument("MinAreaRectangle: no finite points");
  if (hull.size() < 3) {
    // A point or a segment: a degenerate rectangle along it.
    const Eigen::Vector2d a = hull.front();
    const Eigen::Vector2d b = hull.back();
    best.center = 0.5 * (a + b);
    const double len = (b - a).norm();
    best.axis = len > 0.0 ? Eigen::Vector2d((b - a) / len) : Eigen::Vector2d::UnitX();
    best.half_extents = Eigen::Vector2d(0.5 * len, 0.0);
    return best;
  }
  double best_area = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d edge = hull[(i + 1) % hull.size()] - hull[i];
    const Eigen::Vector2d u = edge.normalized();
    const Eigen::Vector2d v(-u.y(), u.x());
    double umin = std::numeric_limits<double>::infinity(), umax = -umin;
    double vmin = umin, vmax = -umin;
    for (const auto& p : hull) {
      umin = std::min(umin, p.dot(u));
      umax = std::max(umax, p.dot(u));
      vmin = std::min(vmin, p.dot(v));
      vmax = std::max(vmax, p.dot(v));
    }
    const double area = (umax - umin) * (vmax - vmin);
    if (area < best_area) {
      best_area = area;
      best.axis = u;
      best.center = 0.5 * (umin + umax) * u + 0.5 * (vmin + vmax) * v;
      best.half_extents = Eigen::Vector2d(0.5 * (umax - umin), 0.5 * (vmax - vmin));
    }
  }
  return best;
}

std::optional<Circle2d> FitCircle(const std::vector<Eigen::Vector2d>& points) {
  if (points.size() < 3) return std::nullopt;
  // Centre the data for conditioning.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  // Kasa: x^2 + y^2 + D x + E y + F = 0, linear least squares.
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector2d q = p - mean;
    const Eigen::Vector3d row(q.x(), q.y(), 1.0);
    ata += row * row.transpose();
    atb += row * (-(q.squaredNorm()));
  }
  Eigen::FullPivLU<Eigen::Matrix3d> lu(ata);
  if (lu.rank() < 3) return std::nullopt;
  const Eigen::Vector3d s = lu.solve(atb);
  Eigen::Vector2d c(-0.5 * s.x(), -0.5 * s.y());
  const double r2 = c.squaredNorm() - s.z();
  if (!(r2 > 0.0) || !c.allFinite()) return std::nullopt;
  double r = std::sqrt(r2);
  // Gauss-Newton on sum (|q - c| - r)^2.
  for (int iteration = 0; iteration < 10; ++iteration) {
    Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
    Eigen::Vector3d jtr = Eigen::Vector3d::Zero();
    for (const auto& p : points) {
      const Eigen::Vector2d d = (p - mean) - c;
      const double dist = d.norm();
      if (dist < 1e-12) continue;
      const Eigen::Vector3d j(-d.x() / dist, -d.y() / dist, -1.0);
      const double residual = dist - r;
      jtj += j * j.transpose();
      jtr += j * residual;
    }
    Eigen::LDLT<Eigen::Matrix3d> ldlt(jtj);
    if (ldlt.info() != Eigen::Success) break;
    const Eigen::Vector3d step = ldlt.solve(-jtr);
    if (!step.allFinite()) break;
    c += step.head<2>();
    r += step.z();
    if (step.norm() < 1e-9) break;
  }
  if (!(r > 0.0) || !std::isfinite(r)) return std::nullopt;
  Circle2d circle;
  circle.center = c + mean;
  circle.radius_m = r;
  double sum = 0.0;
  for (const auto& p : points) {
    const double e = (p - circle.center).norm() - r;
    sum += e * e;
  }
  circle.rms_m = std::sqrt(sum / static_cast<double>(points.size()));
  return circle;
}

}  // namespace pickplace::segmentation
