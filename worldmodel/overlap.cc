#include "worldmodel/overlap.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace pickplace::worldmodel {

namespace {

// Decisions are made against tolerance + kContactSlack so that touching shapes (distance 0 up to
// rounding) overlap at tolerance 0, while staying inside the 1e-9 m band promised in overlap.h.
constexpr double kContactSlack = 5e-10;

// GJK stops when its upper and lower distance bounds agree to this relative (plus absolute)
// precision; 1e-10 relative keeps the error far below the contact slack for robot-sized gaps.
constexpr double kGjkRelativeTolerance = 1e-10;
constexpr double kGjkAbsoluteTolerance = 1e-13;
// A closest point this close to the origin (relative to the simplex size) is a contact.
constexpr double kGjkZeroRelative = 1e-14;
// Polytopes converge in a handful of iterations and curved shapes in a few dozen; the cap only
// guards against rounding cycles. On the cap the current (upper-bound) distance is returned.
constexpr int kGjkMaxIterations = 256;
// Restarts from the current closest point after rounding stalls the simplex (see GjkDistance).
constexpr int kGjkMaxRestarts = 4;

// Separating-axis conditioning (box-box). A cross axis a_i x b_j with |a_i x b_j| below
// kSatParallel comes from edges so close to parallel that dropping it moves the answer by less
// than |a_i x b_j| * size (the face axes cover exactly parallel edges); above
// kSatWellConditioned its direction is known to 1e-16 / |a_i x b_j|. In between neither is
// accurate to 1e-9 m, so an "overlap" verdict is confirmed by GJK.
constexpr double kSatParallel = 1e-11;
constexpr double kSatWellConditioned = 1e-6;
// Shorter cross products than this are not normalised at all (no usable direction).
constexpr double kSatNoAxis = 1e-14;

// Cylinder axes count as parallel for the exact test when |a x b| is below this: the exact
// formula is then off by at most kCylindersParallel * size.
constexpr double kCylindersParallel = 1e-12;
// PenetrationDepth's documented parallel tolerance for cylinders.
constexpr double kPenetrationParallel = 1e-9;

void CheckTolerance(double tolerance_m, const char* function) {
  if (!std::isfinite(tolerance_m) || tolerance_m < 0.0) {
    std::ostringstream message;
    message << function << ": tolerance_m must be finite and >= 0, got " << tolerance_m;
    throw std::invalid_argument(message.str());
  }
}

// ---------------------------------------------------------------------------------------------
// GJK distance (Gilbert, Johnson & Keerthi 1988) in van den Bergen's formulation, with the
// closest-point-on-simplex regions of Ericson, "Real-Time Collision Detection" (2005), 5.1. The
// sub-algorithm assumes nothing about which vertex was added last, so rounding cannot push it
// into an inconsistent state; degenerate triangles and tetrahedra fall back to their faces.

struct Simplex {
  std::array<Eigen::Vector3d, 4> points;
  int size = 0;

  void Add(const Eigen::Vector3d& p) { points[size++] = p; }
};

struct ClosestPoint {
  Eigen::Vector3d point;
  Simplex support;  // the vertices whose hull contains `point` (smallest such face)
};

ClosestPoint Make(const Eigen::Vector3d& point, std::initializer_list<Eigen::Vector3d> vertices) {
  ClosestPoint result{point, {}};
  for (const auto& v : vertices) result.support.Add(v);
  return result;
}

ClosestPoint ClosestOnSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  // Interpolate from the endpoint nearer the origin: the long edge to a far vertex then costs no
  // precision near the answer.
  const bool from_a = a.squaredNorm() <= b.squaredNorm();
  const Eigen::Vector3d& base = from_a ? a : b;
  const Eigen::Vector3d& other = from_a ? b : a;
  const Eigen::Vector3d edge = other - base;
  const double length2 = edge.squaredNorm();
  const double t = length2 > 0.0 ? -base.dot(edge) / length2 : 0.0;
  if (t <= 0.0) return Make(base, {base});
  if (t >= 1.0) return Make(other, {other});
  return Make(base + t * edge, {a, b});
}

ClosestPoint ClosestOnTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c) {
  // The projection of the origin on the triangle's plane, and its barycentric coordinates as
  // signed areas (triple products with the normal). Ericson's Voronoi-region form (5.1.5) is
  // algebraically the same but differences products of dot products, which loses about half the
  // digits on the long, thin triangles that GJK builds against curved surfaces.
  const Eigen::Vector3d normal = (b - a).cross(c - a);
  const double normal2 = normal.squaredNorm();
  const double edge2 = std::max({(b - a).squaredNorm(), (c - a).squaredNorm(),
                                 (c - b).squaredNorm()});
  if (normal2 > 1e-24 * edge2 * edge2) {
    const Eigen::Vector3d projection = (a.dot(normal) / normal2) * normal;
    const double weight_a = normal.dot((b - projection).cross(c - projection));
    const double weight_b = normal.dot((c - projection).cross(a - projection));
    const double weight_c = normal.dot((a - projection).cross(b - projection));
    if (weight_a >= 0.0 && weight_b >= 0.0 && weight_c >= 0.0) {
      return Make(projection, {a, b, c});
    }
  }
  // Outside the triangle (or a collinear one): the nearest point is on an edge.
  ClosestPoint best = ClosestOnSegment(a, b);
  for (const ClosestPoint& candidate : {ClosestOnSegment(a, c), ClosestOnSegment(b, c)}) {
    if (candidate.point.squaredNorm() < best.point.squaredNorm()) best = candidate;
  }
  return best;
}

ClosestPoint ClosestOnTetrahedron(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                  const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
  const std::array<std::array<const Eigen::Vector3d*, 3>, 4> faces = {
      {{&b, &c, &d}, {&a, &c, &d}, {&a, &b, &d}, {&a, &b, &c}}};
  const double volume = (b - a).dot((c - a).cross(d - a));
  const double edge = std::max({(b - a).norm(), (c - a).norm(), (d - a).norm(), (c - b).norm(),
                                (d - b).norm(), (d - c).norm()});
  // Barycentric signed volumes of the origin: vertex k's weight is the volume with vertex k
  // replaced by the origin.
  if (std::abs(volume) > 1e-12 * edge * edge * edge) {
    const std::array<double, 4> weights = {
        b.dot(c.cross(d)), -a.dot((c - a).cross(d - a)), (b - a).dot((-a).cross(d - a)),
        (b - a).dot((c - a).cross(-a))};
    bool inside = true;
    for (int k = 0; k < 4; ++k) inside = inside && (volume > 0.0 ? weights[k] >= 0.0 : weights[k] <= 0.0);
    if (inside) return Make(Eigen::Vector3d::Zero(), {a, b, c, d});
  }
  // Outside (or flat, when the four triangles together cover the hull): the nearest face. All
  // four are tried rather than only those the signs point at, so a rounding error in a sign
  // cannot hide the right face.
  ClosestPoint best{Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), {}};
  for (int k = 0; k < 4; ++k) {
    ClosestPoint candidate = ClosestOnTriangle(*faces[k][0], *faces[k][1], *faces[k][2]);
    if (candidate.point.squaredNorm() < best.point.squaredNorm()) best = candidate;
  }
  return best;
}

ClosestPoint ClosestOnSimplex(const Simplex& s) {
  switch (s.size) {
    case 1:
      return Make(s.points[0], {s.points[0]});
    case 2:
      return ClosestOnSegment(s.points[0], s.points[1]);
    case 3:
      return ClosestOnTriangle(s.points[0], s.points[1], s.points[2]);
    default:
      return ClosestOnTetrahedron(s.points[0], s.points[1], s.points[2], s.points[3]);
  }
}

// Distance between two convex solids given by their support functions. Returns 0 when they
// touch or overlap. For a yes/no query the search stops early: as soon as the distance is known
// to be at most `accept_at_or_below` (returning an upper bound) or above `reject_above`
// (returning a lower bound).
template <class ShapeA, class ShapeB>
double GjkDistance(const ShapeA& a, const ShapeB& b, double accept_at_or_below = -1.0,
                   double reject_above = std::numeric_limits<double>::infinity()) {
  // The centre difference is a point of the Minkowski difference a - b: a valid start.
  Eigen::Vector3d v = a.center() - b.center();
  double upper = v.norm();
  if (upper == 0.0) return 0.0;
  if (upper <= accept_at_or_below) return upper;
  Simplex simplex;
  simplex.Add(v);
  double lower = 0.0;
  int restarts = 0;
  for (int iteration = 0; iteration < kGjkMaxIterations; ++iteration) {
    const Eigen::Vector3d w = a.Support(-v) - b.Support(v);
    // The plane through w normal to v separates the origin from a - b: a lower bound.
    lower = std::max(lower, v.dot(w) / upper);
    if (lower > reject_above) return lower;
    if (upper - lower <= kGjkRelativeTolerance * upper + kGjkAbsoluteTolerance) return upper;
    double scale2 = w.squaredNorm();
    bool repeated = false;
    for (int k = 0; k < simplex.size; ++k) {
      scale2 = std::max(scale2, simplex.points[k].squaredNorm());
      repeated = repeated || simplex.points[k] == w;
    }
    ClosestPoint closest;
    if (!repeated) {
      simplex.Add(w);
      closest = ClosestOnSimplex(simplex);
      if (closest.support.size == 4 || closest.point.norm() <= kGjkZeroRelative * std::sqrt(scale2)) {
        return 0.0;
      }
    }
    // In exact arithmetic |v| strictly decreases and w is new. When rounding stops that (support
    // points clustered on a curved surface next to a far vertex), restart from v alone: it is a
    // point of a - b itself, and a fresh simplex has no ill-conditioned vertices.
    if (repeated || !(closest.point.norm() < upper)) {
      if (++restarts > kGjkMaxRestarts) return upper;
      simplex = Simplex();
      simplex.Add(v);
      continue;
    }
    const double norm = closest.point.norm();
    v = closest.point;
    simplex = closest.support;
    upper = norm;
    if (upper <= accept_at_or_below) return upper;
  }
  return upper;
}

template <class ShapeA, class ShapeB>
bool GjkWithin(const ShapeA& a, const ShapeB& b, double threshold) {
  return GjkDistance(a, b, threshold, threshold) <= threshold;
}

// ---------------------------------------------------------------------------------------------
// Separating axes of two boxes (Gottschalk, Lin & Manocha 1996; Ericson 4.4.1). Every axis is
// normalised and its projected radii are computed from that very vector, so each gap is a true
// lower bound on the distance whatever the rounding in the axis; that is what lets a positive
// gap reject without an epsilon. The epsilon for near-parallel edges appears instead as the
// conditioning bands above, which decide when "no separating axis" is trusted.

struct SatResult {
  double max_gap = -std::numeric_limits<double>::infinity();  // largest gap over the axes
  double min_overlap = std::numeric_limits<double>::infinity();  // = -gap, smallest
  Eigen::Vector3d min_overlap_axis_a = Eigen::Vector3d::UnitZ();  // in a's frame, a towards b
  bool trusted = true;  // false when an ill-conditioned cross axis was involved
};

SatResult SeparatingAxes(const OrientedBox& a, const OrientedBox& b) {
  const Eigen::Matrix3d R = a.pose().linear().transpose() * b.pose().linear();
  const Eigen::Vector3d t = a.pose().linear().transpose() * (b.center() - a.center());
  const Eigen::Vector3d& ha = a.half_extents();
  const Eigen::Vector3d& hb = b.half_extents();
  SatResult result;
  const auto consider = [&](const Eigen::Vector3d& u) {
    const double ra = ha.dot(u.cwiseAbs());
    const double rb = hb.dot((R.transpose() * u).cwiseAbs());
    const double projection = t.dot(u);
    const double gap = std::abs(projection) - ra - rb;
    result.max_gap = std::max(result.max_gap, gap);
    if (-gap < result.min_overlap) {
      result.min_overlap = -gap;
      result.min_overlap_axis_a = projection < 0.0 ? Eigen::Vector3d(-u) : u;
    }
  };
  for (int i = 0; i < 3; ++i) consider(Eigen::Vector3d::Unit(i));
  for (int j = 0; j < 3; ++j) consider(R.col(j).normalized());
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d cross = Eigen::Vector3d::Unit(i).cross(R.col(j));
      const double length = cross.norm();
      if (length >= kSatParallel && length < kSatWellConditioned) result.trusted = false;
      if (length >= kSatNoAxis) consider(cross / length);
    }
  }
  return result;
}

// Offset of b's centre from a's in a's frame, split into the axial part and the radial part
// (exactly perpendicular to the axis: computed from a's x and y coordinates, not by subtracting
// the axial part in world, whose rounding residue would dominate a near-coaxial radial vector).
struct AxialRadial {
  double axial = 0.0;
  Eigen::Vector2d radial_a = Eigen::Vector2d::Zero();  // in a's xy-plane
};

AxialRadial OffsetInAxisFrame(const Cylinder& a, const Cylinder& b) {
  const Eigen::Vector3d d = a.pose().linear().transpose() * (b.center() - a.center());
  return {d.z(), d.head<2>()};
}

// Exact distance between cylinders with parallel axes: the Minkowski difference is itself a
// cylinder of radius ra + rb and height (ha + hb).
double ParallelCylindersDistance(const Cylinder& a, const Cylinder& b) {
  const AxialRadial offset = OffsetInAxisFrame(a, b);
  const double axial_gap = std::abs(offset.axial) - 0.5 * (a.height() + b.height());
  const double radial_gap = offset.radial_a.norm() - (a.radius() + b.radius());
  return std::hypot(std::max(axial_gap, 0.0), std::max(radial_gap, 0.0));
}

bool AxesParallel(const Cylinder& a, const Cylinder& b, double sine_tolerance) {
  return a.axis().cross(b.axis()).norm() <= sine_tolerance;
}

// Half the width of a cylinder's projection on the unit direction u.
double ProjectedRadius(const Cylinder& c, const Eigen::Vector3d& u) {
  const double along = std::min(std::abs(u.dot(c.axis())), 1.0);
  return 0.5 * c.height() * along + c.radius() * std::sqrt(1.0 - along * along);
}

// Cheap exact lower bound on the box-cylinder distance (the box's three face axes), used to
// reject far pairs before GJK.
double BoxCylinderFaceGap(const OrientedBox& a, const Cylinder& b) {
  const Eigen::Vector3d d = b.center() - a.center();
  double gap = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d u = a.pose().linear().col(k);
    gap = std::max(gap, std::abs(d.dot(u)) - a.half_extents()[k] - ProjectedRadius(b, u));
  }
  return gap;
}

double BoxBoxDistance(const OrientedBox& a, const OrientedBox& b) {
  const SatResult sat = SeparatingAxes(a, b);
  if (sat.trusted && sat.max_gap <= 0.0) return 0.0;
  return GjkDistance(a, b);
}

double CylinderCylinderDistance(const Cylinder& a, const Cylinder& b) {
  if (AxesParallel(a, b, kCylindersParallel)) return ParallelCylindersDistance(a, b);
  return GjkDistance(a, b);
}

}  // namespace

bool Overlaps(const OrientedBox& a, const OrientedBox& b, double tolerance_m) {
  CheckTolerance(tolerance_m, "Overlaps");
  const double threshold = tolerance_m + kContactSlack;
  const SatResult sat = SeparatingAxes(a, b);
  if (sat.max_gap > threshold) return false;
  if (sat.trusted && sat.max_gap <= 0.0) return true;
  // Inside the tolerance band the axes only bound the distance from below (a corner facing a
  // corner is up to sqrt(3) times farther than any axis shows): GJK decides.
  return GjkWithin(a, b, threshold);
}

bool Overlaps(const OrientedBox& a, const Cylinder& b, double tolerance_m) {
  CheckTolerance(tolerance_m, "Overlaps");
  const double threshold = tolerance_m + kContactSlack;
  if (BoxCylinderFaceGap(a, b) > threshold) return false;
  return GjkWithin(a, b, threshold);
}

bool Overlaps(const Cylinder& a, const OrientedBox& b, double tolerance_m) {
  return Overlaps(b, a, tolerance_m);
}

bool Overlaps(const Cylinder& a, const Cylinder& b, double tolerance_m) {
  CheckTolerance(tolerance_m, "Overlaps");
  const double threshold = tolerance_m + kContactSlack;
  if (AxesParallel(a, b, kCylindersParallel)) return ParallelCylindersDistance(a, b) <= threshold;
  return GjkWithin(a, b, threshold);
}

bool Overlaps(const Shape& a, const Shape& b, double tolerance_m) {
  return std::visit([&](const auto& sa, const auto& sb) { return Overlaps(sa, sb, tolerance_m); },
                    a, b);
}

double Distance(const Shape& a, const Shape& b) {
  if (const auto* box_a = std::get_if<OrientedBox>(&a)) {
    if (const auto* box_b = std::get_if<OrientedBox>(&b)) return BoxBoxDistance(*box_a, *box_b);
    return GjkDistance(*box_a, std::get<Cylinder>(b));
  }
  const auto& cylinder_a = std::get<Cylinder>(a);
  if (const auto* box_b = std::get_if<OrientedBox>(&b)) return GjkDistance(cylinder_a, *box_b);
  return CylinderCylinderDistance(cylinder_a, std::get<Cylinder>(b));
}

std::optional<Penetration> PenetrationDepth(const OrientedBox& a, const OrientedBox& b) {
  if (!Overlaps(a, b, 0.0)) return std::nullopt;
  // The Minkowski difference of two boxes is a polytope whose face normals are among the 15
  // axes, so the smallest overlap over them is the exact depth.
  const SatResult sat = SeparatingAxes(a, b);
  Penetration result;
  result.depth_m = std::max(sat.min_overlap, 0.0);
  result.direction = a.pose().linear() * sat.min_overlap_axis_a;
  return result;
}

std::optional<Penetration> PenetrationDepth(const Cylinder& a, const Cylinder& b) {
  if (!AxesParallel(a, b, kPenetrationParallel)) {
    throw std::invalid_argument(
        "PenetrationDepth: the cylinders' axes are not parallel (within 1e-9 rad); only parallel "
        "cylinders are supported");
  }
  if (ParallelCylindersDistance(a, b) > kContactSlack) return std::nullopt;
  // The Minkowski difference is a cylinder (radius ra + rb, height (ha + hb)) around b - a: the
  // depth is the distance from its centre offset to the nearer of its side and its caps.
  const AxialRadial offset = OffsetInAxisFrame(a, b);
  const double radial_norm = offset.radial_a.norm();
  const double axial_overlap = 0.5 * (a.height() + b.height()) - std::abs(offset.axial);
  const double radial_overlap = a.radius() + b.radius() - radial_norm;
  Penetration result;
  if (axial_overlap <= radial_overlap) {
    result.depth_m = std::max(axial_overlap, 0.0);
    result.direction = offset.axial < 0.0 ? Eigen::Vector3d(-a.axis()) : a.axis();
  } else {
    result.depth_m = std::max(radial_overlap, 0.0);
    // Coaxial: every radial direction is equally short; take a's x axis.
    const Eigen::Vector2d radial_unit =
        radial_norm > 0.0 ? Eigen::Vector2d(offset.radial_a / radial_norm) : Eigen::Vector2d::UnitX();
    result.direction = a.pose().linear().leftCols<2>() * radial_unit;
  }
  return result;
}

bool ContainedIn(const Shape& inner, const OrientedBox& outer, double tolerance_m) {
  CheckTolerance(tolerance_m, "ContainedIn");
  const double limit_slack = tolerance_m + kContactSlack;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d u = outer.pose().linear().col(k);
    const double centre = outer.center().dot(u);
    const double limit = outer.half_extents()[k] + limit_slack;
    if (Support(inner, u).dot(u) - centre > limit) return false;
    if (centre - Support(inner, -u).dot(u) > limit) return false;
  }
  return true;
}

}  // namespace pickplace::worldmodel
