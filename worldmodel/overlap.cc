#include "worldmodel/overlap.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace pickplace::worldmodel {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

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
// A plain 3-vector for the inner loops of the separating-axis test and GJK. Eigen's expression
// templates cost nothing in an optimised build but about fifty times plain arithmetic in the
// Debug + AddressSanitizer builds the test suites run in, and every collision check of the
// planner goes through these loops. The public interface stays on Eigen types.

struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

Vec3 operator+(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3 operator-(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3 operator-(const Vec3& a) { return {-a.x, -a.y, -a.z}; }
Vec3 operator*(double s, const Vec3& a) { return {s * a.x, s * a.y, s * a.z}; }
bool operator==(const Vec3& a, const Vec3& b) { return a.x == b.x && a.y == b.y && a.z == b.z; }
double Dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3 Cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double SquaredNorm(const Vec3& a) { return Dot(a, a); }
double Norm(const Vec3& a) { return std::sqrt(Dot(a, a)); }
Vec3 ToVec3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d ToEigen(const Vec3& v) { return {v.x, v.y, v.z}; }

// A solid's pose as plain vectors: its centre and its three unit axes.
struct Frame {
  explicit Frame(const Eigen::Isometry3d& X)
      : origin(ToVec3(X.translation())),
        axes{ToVec3(X.linear().col(0)), ToVec3(X.linear().col(1)), ToVec3(X.linear().col(2))} {}

  /// Components of a direction along the three axes.
  Vec3 Local(const Vec3& d) const { return {Dot(axes[0], d), Dot(axes[1], d), Dot(axes[2], d)}; }
  Vec3 World(const Vec3& d_local) const {
    return d_local.x * axes[0] + d_local.y * axes[1] + d_local.z * axes[2];
  }

  Vec3 origin;
  std::array<Vec3, 3> axes;
};

// Support mappings on plain vectors, the same as OrientedBox::Support and Cylinder::Support.
struct BoxSupport {
  explicit BoxSupport(const OrientedBox& box)
      : frame(box.pose()), half_extents(ToVec3(box.half_extents())) {}
  const Vec3& center() const { return frame.origin; }
  Vec3 operator()(const Vec3& d) const {
    const Vec3 d_box = frame.Local(d);
    return frame.origin + frame.World({d_box.x < 0.0 ? -half_extents.x : half_extents.x,
                                       d_box.y < 0.0 ? -half_extents.y : half_extents.y,
                                       d_box.z < 0.0 ? -half_extents.z : half_extents.z});
  }

  Frame frame;
  Vec3 half_extents;
};

struct CylinderSupport {
  explicit CylinderSupport(const Cylinder& cylinder)
      : frame(cylinder.pose()), radius(cylinder.radius()), half_height(0.5 * cylinder.height()) {}
  const Vec3& center() const { return frame.origin; }
  Vec3 operator()(const Vec3& d) const {
    // The radial part from the local x, y components stays exactly perpendicular to the axis;
    // see Cylinder::Support.
    const Vec3 d_cyl = frame.Local(d);
    const double radial = std::hypot(d_cyl.x, d_cyl.y);
    Vec3 p_cyl{0.0, 0.0, d_cyl.z < 0.0 ? -half_height : half_height};
    if (radial > 0.0) {
      p_cyl.x = radius * (d_cyl.x / radial);
      p_cyl.y = radius * (d_cyl.y / radial);
    }
    return frame.origin + frame.World(p_cyl);
  }

  Frame frame;
  double radius;
  double half_height;
};

// ---------------------------------------------------------------------------------------------
// GJK distance (Gilbert, Johnson & Keerthi 1988) in van den Bergen's formulation ("Collision
// Detection in Interactive 3D Environments", 2004, ch. 4). The closest point on the simplex
// follows Ericson's region tests ("Real-Time Collision Detection", 2005, 5.1) with barycentric
// coordinates as signed areas and volumes, as in the signed-volumes method of Montanari, Petrinic
// & Barbieri (2017). It assumes nothing about which vertex was added last, so rounding cannot push
// it into an inconsistent state.

struct Simplex {
  std::array<Vec3, 4> points;
  int size = 0;

  void Add(const Vec3& p) { points[size++] = p; }
};

struct ClosestPoint {
  Vec3 point;
  Simplex support;  // the vertices of the smallest face that holds `point`
};

ClosestPoint Make(const Vec3& point, std::initializer_list<Vec3> vertices) {
  ClosestPoint result{point, {}};
  for (const Vec3& v : vertices) result.support.Add(v);
  return result;
}

ClosestPoint ClosestOnSegment(const Vec3& a, const Vec3& b) {
  // Interpolate from the endpoint nearer the origin: the long edge to a far vertex then costs no
  // precision near the answer.
  const bool from_a = SquaredNorm(a) <= SquaredNorm(b);
  const Vec3& base = from_a ? a : b;
  const Vec3& other = from_a ? b : a;
  const Vec3 edge = other - base;
  const double length2 = SquaredNorm(edge);
  const double t = length2 > 0.0 ? -Dot(base, edge) / length2 : 0.0;
  if (t <= 0.0) return Make(base, {base});
  if (t >= 1.0) return Make(other, {other});
  return Make(base + t * edge, {a, b});
}

ClosestPoint ClosestOnTriangle(const Vec3& a, const Vec3& b, const Vec3& c) {
  // The projection of the origin on the triangle's plane, with its barycentric coordinates as
  // signed areas (triple products with the normal). Ericson's dot-product form (5.1.5) is
  // algebraically the same but differences products of dot products, which loses about half the
  // digits on the long, thin triangles GJK builds against curved surfaces.
  const Vec3 normal = Cross(b - a, c - a);
  const double normal2 = SquaredNorm(normal);
  const double edge2 = std::max({SquaredNorm(b - a), SquaredNorm(c - a), SquaredNorm(c - b)});
  // Which edges may hold the nearest point: those whose line the projection is (nearly) beyond.
  // A near-zero weight counts as beyond, so that rounding in its sign cannot hide the right edge.
  std::array<bool, 3> beyond = {true, true, true};  // the edges opposite a, b, c
  if (normal2 > 1e-24 * edge2 * edge2) {
    const Vec3 projection = (Dot(a, normal) / normal2) * normal;
    const std::array<double, 3> weights = {Dot(normal, Cross(b - projection, c - projection)),
                                           Dot(normal, Cross(c - projection, a - projection)),
                                           Dot(normal, Cross(a - projection, b - projection))};
    if (weights[0] >= 0.0 && weights[1] >= 0.0 && weights[2] >= 0.0) {
      return Make(projection, {a, b, c});
    }
    for (int k = 0; k < 3; ++k) beyond[k] = weights[k] < 1e-12 * normal2;
  }
  // Outside the triangle (or a collinear one, whose edges cover it): the nearest edge.
  ClosestPoint best{{kInfinity, kInfinity, kInfinity}, {}};
  const auto consider = [&best](const ClosestPoint& candidate) {
    if (SquaredNorm(candidate.point) < SquaredNorm(best.point)) best = candidate;
  };
  if (beyond[0]) consider(ClosestOnSegment(b, c));
  if (beyond[1]) consider(ClosestOnSegment(a, c));
  if (beyond[2]) consider(ClosestOnSegment(a, b));
  return best;
}

ClosestPoint ClosestOnTetrahedron(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const double volume = Dot(b - a, Cross(c - a, d - a));
  const double edge =
      std::sqrt(std::max({SquaredNorm(b - a), SquaredNorm(c - a), SquaredNorm(d - a),
                          SquaredNorm(c - b), SquaredNorm(d - b), SquaredNorm(d - c)}));
  // Which faces may hold the nearest point: those the origin is (nearly) beyond, by the
  // barycentric signed volumes (vertex k's weight is the volume with vertex k replaced by the
  // origin). A flat tetrahedron has no inside, and its four faces together cover its hull.
  std::array<bool, 4> beyond = {true, true, true, true};  // the faces opposite a, b, c, d
  const double margin = 1e-12 * edge * edge * edge;
  if (std::abs(volume) > margin) {
    const double sign = volume > 0.0 ? 1.0 : -1.0;
    const std::array<double, 4> weights = {
        sign * Dot(b, Cross(c, d)), -sign * Dot(a, Cross(c - a, d - a)),
        sign * Dot(b - a, Cross(-a, d - a)), sign * Dot(b - a, Cross(c - a, -a))};
    if (weights[0] >= 0.0 && weights[1] >= 0.0 && weights[2] >= 0.0 && weights[3] >= 0.0) {
      return Make({}, {a, b, c, d});
    }
    for (int k = 0; k < 4; ++k) beyond[k] = weights[k] < margin;
  }
  ClosestPoint best{{kInfinity, kInfinity, kInfinity}, {}};
  const auto consider = [&best](const ClosestPoint& candidate) {
    if (SquaredNorm(candidate.point) < SquaredNorm(best.point)) best = candidate;
  };
  if (beyond[0]) consider(ClosestOnTriangle(b, c, d));
  if (beyond[1]) consider(ClosestOnTriangle(a, c, d));
  if (beyond[2]) consider(ClosestOnTriangle(a, b, d));
  if (beyond[3]) consider(ClosestOnTriangle(a, b, c));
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

// Distance between two convex solids given by their support mappings; 0 when they touch or
// overlap. For a yes/no question the search stops early, as soon as the distance is known to be
// at most `accept_at_or_below` (returning an upper bound) or above `reject_above` (returning a
// lower bound).
template <class SupportA, class SupportB>
double GjkDistance(const SupportA& a, const SupportB& b, double accept_at_or_below = -1.0,
                   double reject_above = kInfinity) {
  // The centre difference is a point of the Minkowski difference a - b: a valid start.
  Vec3 v = a.center() - b.center();
  double upper = Norm(v);
  if (upper == 0.0) return 0.0;
  if (upper <= accept_at_or_below) return upper;
  Simplex simplex;
  simplex.Add(v);
  double lower = 0.0;
  int restarts = 0;
  for (int iteration = 0; iteration < kGjkMaxIterations; ++iteration) {
    const Vec3 w = a(-v) - b(v);
    // The plane through w normal to v separates the origin from a - b: a lower bound.
    lower = std::max(lower, Dot(v, w) / upper);
    if (lower > reject_above) return lower;
    if (upper - lower <= kGjkRelativeTolerance * upper + kGjkAbsoluteTolerance) return upper;
    double scale2 = SquaredNorm(w);
    bool repeated = false;
    for (int k = 0; k < simplex.size; ++k) {
      scale2 = std::max(scale2, SquaredNorm(simplex.points[k]));
      repeated = repeated || simplex.points[k] == w;
    }
    ClosestPoint closest;
    if (!repeated) {
      simplex.Add(w);
      closest = ClosestOnSimplex(simplex);
      if (closest.support.size == 4 ||
          Norm(closest.point) <= kGjkZeroRelative * std::sqrt(scale2)) {
        return 0.0;
      }
    }
    // In exact arithmetic w is new and |v| strictly decreases. When rounding stops that (support
    // points clustered on a curved surface next to a far vertex), restart from v alone: v is a
    // point of a - b itself, and a fresh simplex has no ill-conditioned vertices.
    if (repeated || !(Norm(closest.point) < upper)) {
      if (++restarts > kGjkMaxRestarts) return upper;
      simplex = Simplex();
      simplex.Add(v);
      continue;
    }
    v = closest.point;
    simplex = closest.support;
    upper = Norm(v);
    if (upper <= accept_at_or_below) return upper;
  }
  return upper;
}

template <class SupportA, class SupportB>
bool GjkWithin(const SupportA& a, const SupportB& b, double threshold) {
  return GjkDistance(a, b, threshold, threshold) <= threshold;
}

// ---------------------------------------------------------------------------------------------
// Separating axes of two boxes (Gottschalk, Lin & Manocha 1996; Ericson 4.4.1). Every axis is
// normalised and its projected radii are computed from that very vector, so each gap is a true
// lower bound on the distance whatever the rounding in the axis: a positive gap rejects without
// an epsilon. Ericson's epsilon on |R| for near-parallel edges (which would inflate the radii by
// 1e-6 of the box size and break the 1e-9 band) appears instead as the conditioning bands above,
// which decide when "no separating axis" can be trusted.

struct SatResult {
  double max_gap = -kInfinity;     // the largest gap over the axes
  double min_overlap = kInfinity;  // the smallest -gap
  Vec3 min_overlap_axis{0, 0, 1};  // its axis in world, pointing from a towards b
  bool trusted = true;             // false when an ill-conditioned cross axis was involved
};

SatResult SeparatingAxes(const OrientedBox& a, const OrientedBox& b) {
  const Frame frame_a(a.pose());
  const Frame frame_b(b.pose());
  // b's axes and centre in a's frame.
  const std::array<Vec3, 3> b_axes = {frame_a.Local(frame_b.axes[0]),
                                      frame_a.Local(frame_b.axes[1]),
                                      frame_a.Local(frame_b.axes[2])};
  const Vec3 t = frame_a.Local(frame_b.origin - frame_a.origin);
  const Vec3 ha = ToVec3(a.half_extents());
  const Vec3 hb = ToVec3(b.half_extents());
  SatResult result;
  // u: a unit axis in a's frame.
  const auto consider = [&](const Vec3& u) {
    const double ra = ha.x * std::abs(u.x) + ha.y * std::abs(u.y) + ha.z * std::abs(u.z);
    const double rb = hb.x * std::abs(Dot(b_axes[0], u)) + hb.y * std::abs(Dot(b_axes[1], u)) +
                      hb.z * std::abs(Dot(b_axes[2], u));
    const double projection = Dot(t, u);
    const double gap = std::abs(projection) - ra - rb;
    result.max_gap = std::max(result.max_gap, gap);
    if (-gap < result.min_overlap) {
      result.min_overlap = -gap;
      result.min_overlap_axis = frame_a.World(projection < 0.0 ? -u : u);
    }
  };
  const std::array<Vec3, 3> units = {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}};
  for (const Vec3& u : units) consider(u);
  for (const Vec3& axis : b_axes) consider((1.0 / Norm(axis)) * axis);
  for (const Vec3& u : units) {
    for (const Vec3& axis : b_axes) {
      const Vec3 cross = Cross(u, axis);
      const double length = Norm(cross);
      if (length >= kSatParallel && length < kSatWellConditioned) result.trusted = false;
      if (length >= kSatNoAxis) consider((1.0 / length) * cross);
    }
  }
  return result;
}

// b's centre in a's frame, split into the part along a's axis and the radial part. The radial
// part is taken from a's x and y coordinates, so it is exactly perpendicular to the axis;
// subtracting the axial part in world instead leaves a rounding residue that dominates a
// near-coaxial radial vector.
struct AxialRadial {
  double axial = 0.0;
  double radial_x = 0.0;
  double radial_y = 0.0;
  double radial() const { return std::hypot(radial_x, radial_y); }
};

AxialRadial OffsetInAxisFrame(const Cylinder& a, const Cylinder& b) {
  const Vec3 d = Frame(a.pose()).Local(ToVec3(b.center() - a.center()));
  return {d.z, d.x, d.y};
}

// Exact distance between cylinders with parallel axes: their Minkowski difference is itself a
// cylinder, of radius ra + rb and height (ha + hb).
double ParallelCylindersDistance(const Cylinder& a, const Cylinder& b) {
  const AxialRadial offset = OffsetInAxisFrame(a, b);
  const double axial_gap = std::abs(offset.axial) - 0.5 * (a.height() + b.height());
  const double radial_gap = offset.radial() - (a.radius() + b.radius());
  return std::hypot(std::max(axial_gap, 0.0), std::max(radial_gap, 0.0));
}

bool AxesParallel(const Cylinder& a, const Cylinder& b, double sine_tolerance) {
  return Norm(Cross(ToVec3(a.axis()), ToVec3(b.axis()))) <= sine_tolerance;
}

// Half the width of a solid's projection on the unit direction u (its support value about the
// centre).
double ProjectedRadius(const BoxSupport& box, const Vec3& u) {
  const Vec3 u_box = box.frame.Local(u);
  return box.half_extents.x * std::abs(u_box.x) + box.half_extents.y * std::abs(u_box.y) +
         box.half_extents.z * std::abs(u_box.z);
}

double ProjectedRadius(const CylinderSupport& cylinder, const Vec3& u) {
  const Vec3 u_cyl = cylinder.frame.Local(u);
  return cylinder.half_height * std::abs(u_cyl.z) + cylinder.radius * std::hypot(u_cyl.x, u_cyl.y);
}

// Cheap lower bound on the box-cylinder distance from the box's three face axes, used to reject
// far pairs before GJK.
double BoxCylinderFaceGap(const BoxSupport& box, const CylinderSupport& cylinder) {
  const Vec3 d = cylinder.center() - box.center();
  double gap = -kInfinity;
  for (const Vec3& u : box.frame.axes) {
    gap =
        std::max(gap, std::abs(Dot(d, u)) - ProjectedRadius(box, u) - ProjectedRadius(cylinder, u));
  }
  return gap;
}

double BoxBoxDistance(const OrientedBox& a, const OrientedBox& b) {
  const SatResult sat = SeparatingAxes(a, b);
  if (sat.trusted && sat.max_gap <= 0.0) return 0.0;
  return GjkDistance(BoxSupport(a), BoxSupport(b));
}

double CylinderCylinderDistance(const Cylinder& a, const Cylinder& b) {
  if (AxesParallel(a, b, kCylindersParallel)) return ParallelCylindersDistance(a, b);
  return GjkDistance(CylinderSupport(a), CylinderSupport(b));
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
  return GjkWithin(BoxSupport(a), BoxSupport(b), threshold);
}

bool Overlaps(const OrientedBox& a, const Cylinder& b, double tolerance_m) {
  CheckTolerance(tolerance_m, "Overlaps");
  const double threshold = tolerance_m + kContactSlack;
  const BoxSupport box(a);
  const CylinderSupport cylinder(b);
  if (BoxCylinderFaceGap(box, cylinder) > threshold) return false;
  return GjkWithin(box, cylinder, threshold);
}

bool Overlaps(const Cylinder& a, const OrientedBox& b, double tolerance_m) {
  return Overlaps(b, a, tolerance_m);
}

bool Overlaps(const Cylinder& a, const Cylinder& b, double tolerance_m) {
  CheckTolerance(tolerance_m, "Overlaps");
  const double threshold = tolerance_m + kContactSlack;
  if (AxesParallel(a, b, kCylindersParallel)) return ParallelCylindersDistance(a, b) <= threshold;
  return GjkWithin(CylinderSupport(a), CylinderSupport(b), threshold);
}

bool Overlaps(const Shape& a, const Shape& b, double tolerance_m) {
  return std::visit([&](const auto& sa, const auto& sb) { return Overlaps(sa, sb, tolerance_m); },
                    a, b);
}

double Distance(const Shape& a, const Shape& b) {
  if (const auto* box_a = std::get_if<OrientedBox>(&a)) {
    if (const auto* box_b = std::get_if<OrientedBox>(&b)) return BoxBoxDistance(*box_a, *box_b);
    return GjkDistance(BoxSupport(*box_a), CylinderSupport(std::get<Cylinder>(b)));
  }
  const auto& cylinder_a = std::get<Cylinder>(a);
  if (const auto* box_b = std::get_if<OrientedBox>(&b)) {
    return GjkDistance(CylinderSupport(cylinder_a), BoxSupport(*box_b));
  }
  return CylinderCylinderDistance(cylinder_a, std::get<Cylinder>(b));
}

std::optional<Penetration> PenetrationDepth(const OrientedBox& a, const OrientedBox& b) {
  if (!Overlaps(a, b, 0.0)) return std::nullopt;
  // The Minkowski difference of two boxes is a polytope whose face normals are among the 15
  // axes, so the smallest overlap over them is the exact depth.
  const SatResult sat = SeparatingAxes(a, b);
  Penetration result;
  result.depth_m = std::max(sat.min_overlap, 0.0);
  result.direction = ToEigen(sat.min_overlap_axis);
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
  const double radial = offset.radial();
  const double axial_overlap = 0.5 * (a.height() + b.height()) - std::abs(offset.axial);
  const double radial_overlap = a.radius() + b.radius() - radial;
  Penetration result;
  if (axial_overlap <= radial_overlap) {
    result.depth_m = std::max(axial_overlap, 0.0);
    result.direction = offset.axial < 0.0 ? Eigen::Vector3d(-a.axis()) : a.axis();
  } else {
    result.depth_m = std::max(radial_overlap, 0.0);
    // Coaxial: every radial direction is equally short; take a's x axis.
    const Frame frame(a.pose());
    result.direction = radial > 0.0 ? ToEigen((offset.radial_x / radial) * frame.axes[0] +
                                              (offset.radial_y / radial) * frame.axes[1])
                                    : ToEigen(frame.axes[0]);
  }
  return result;
}

bool ContainedIn(const Shape& inner, const OrientedBox& outer, double tolerance_m) {
  CheckTolerance(tolerance_m, "ContainedIn");
  // Along each face normal u of the box, the inner shape reaches centre . u +- its projected
  // radius (its support values in u and -u).
  const Frame frame(outer.pose());
  const Vec3 d = ToVec3(PoseOf(inner).translation()) - frame.origin;
  const Vec3 limits = ToVec3(outer.half_extents());
  const std::array<double, 3> limit = {limits.x, limits.y, limits.z};
  for (int k = 0; k < 3; ++k) {
    const Vec3& u = frame.axes[k];
    const double reach = std::holds_alternative<OrientedBox>(inner)
                             ? ProjectedRadius(BoxSupport(std::get<OrientedBox>(inner)), u)
                             : ProjectedRadius(CylinderSupport(std::get<Cylinder>(inner)), u);
    if (std::abs(Dot(d, u)) + reach > limit[k] + tolerance_m + kContactSlack) return false;
  }
  return true;
}

}  // namespace pickplace::worldmodel
