#include "planning/motion/collision_checker.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <random>
#include <stdexcept>
#include <type_traits>
#include <unordered_set>

#include "planning/motion/distance_grid.h"
#include "worldmodel/overlap.h"

// Conservativeness, in one place (planning/README.md, "Collision checking", says the same):
//
// * The world grid stores, per 1 cm cell and per layer, the distance from the cell's centre v to
//   the nearest obstacle of that layer, rounded DOWN to whole millimetres (so q <= d(v)). A
//   distance to a set is 1-Lipschitz, so for any point p of the cell d(p) >= d(v) - |p - v| >=
//   q - |p - v|. A sphere (p, r) is declared free of a layer only when q - |p - v| >= r + 1e-9:
//   then every point of the layer is farther than r from p. Ignoring objects or cells (the named
//   exceptions) only removes obstacles, which only increases distances, so the grids stay lower
//   bounds under every exception.
// * Voxel and laser distances are exact Euclidean distances to the union of the cubes (not to
//   their centres); known-object distances are max(signed distance, 0) evaluated at the centre.
// * Whenever the bound does not prove a sphere free, the layer is tested exactly: the sphere
//   against each known object's distance, and against every occupied cube in its reach (a bit
//   set over the grid plus a margin, or the sparse cell sets outside it), with the support-surface
//   band applied per cell exactly as worldmodel::CollisionMap does. So the answer is the exact one
//   except within 1e-9 m of touching, where it is "collision".
// * A stereo or laser layer is declared hit without the exact test only when the upper bound
//   (q + 1 mm + |p - v|) is below the radius and no band rule (support or noise surface) applies;
//   a yes/no query that excepts nothing may also stop at the coarse block's upper bound.
// * A 2 x 2 x 2 coarse block stores the minimum of its cells over all channels: a smaller lower
//   bound, used with the same test (so it never proves more than the fine cells would).
// * The arm's sphere centres come from the checker's own kinematics and per-link templates, both
//   checked against worldmodel at construction (to 1e-12 m, well inside the 1e-9 m band) and
//   replaced by the worldmodel calls if they do not match.
// * Outside the grid every test is exact, except beyond the obstacles' bounds grown by more than
//   the stored range, where a sphere of radius below 255 mm has nothing within reach.

namespace pickplace::planning::motion {
namespace {

using internal::CellBox;
using internal::CellCentre;
using internal::CellIndex;
using internal::CellOf;
using internal::kEpsM;
using internal::kQuantumM;
using internal::kSaturated;
using worldmodel::CollisionExceptions;
using worldmodel::CollisionHit;
using worldmodel::CollisionLayer;
using worldmodel::Shape;

enum Channel : int { kFixed = 0, kStereo = 1, kLaser = 2, kMovable = 3, kChannels = 4 };

/// True when a stored lower bound q (mm) proves a sphere of radius r at distance e from the
/// cell centre free.
inline bool Free(std::uint8_t q, double r, double e) { return q * kQuantumM - r - kEpsM >= e; }
/// Free, from the squared distance to the cell centre (no square root on the fast path).
inline bool FreeSq(std::uint8_t q, double r, double e2) {
  const double t = q * kQuantumM - r - kEpsM;
  return t >= 0 && t * t >= e2;
}
/// True when the bound proves contact (q is at most 1 mm + rounding below the true distance).
inline bool CertainHit(std::uint8_t q, double r, double e, int extra_q = 0) {
  return q < kSaturated && (q + extra_q + 1) * kQuantumM + 2e-7 + e <= r;
}

/// The sink of a yes/no query: stops at the first contact and never looks at it, so a contact may
/// be reported without naming its part.
struct StopAtFirst {
  bool operator()(const worldmodel::CollisionHit&) const { return true; }
};
template <typename Sink>
inline constexpr bool kAnswerOnly = std::is_same_v<std::decay_t<Sink>, StopAtFirst>;

/// Euclidean floor division for lattice indices.
inline int FloorDiv(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

std::uint64_t Pack(const Eigen::Vector3i& c) {
  constexpr std::int64_t kOffset = 1 << 20;
  return (static_cast<std::uint64_t>(c.x() + kOffset) << 42) |
         (static_cast<std::uint64_t>(c.y() + kOffset) << 21) |
         static_cast<std::uint64_t>(c.z() + kOffset);
}

/// The cells of one layer at its own resolution, for exact queries outside the bit sets.
struct SparseLayer {
  double cell_m = 0.01;
  std::unordered_set<std::uint64_t> keys;
  std::vector<Eigen::Vector3i> cells;
  Eigen::Vector3i lo = Eigen::Vector3i::Constant(std::numeric_limits<int>::max());
  Eigen::Vector3i hi = Eigen::Vector3i::Constant(std::numeric_limits<int>::min());

  void Add(const Eigen::Vector3i& c) {
    if (keys.insert(Pack(c)).second) {
      cells.push_back(c);
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
    }
  }
  /// f(cell) for every cell in the inclusive range; stops when f returns true.
  template <typename F>
  bool AnyInRange(Eigen::Vector3i a, Eigen::Vector3i b, F&& f) const {
    if (cells.empty()) return false;
    a = a.cwiseMax(lo);
    b = b.cwiseMin(hi);
    if ((a.array() > b.array()).any()) return false;
    const double n = double(b.x() - a.x() + 1) * double(b.y() - a.y() + 1) * (b.z() - a.z() + 1);
    if (n > static_cast<double>(cells.size())) {
      for (const auto& c : cells) {
        if ((c.array() >= a.array()).all() && (c.array() <= b.array()).all() && f(c)) return true;
      }
      return false;
    }
    for (int z = a.z(); z <= b.z(); ++z) {
      for (int y = a.y(); y <= b.y(); ++y) {
        for (int x = a.x(); x <= b.x(); ++x) {
          const Eigen::Vector3i c(x, y, z);
          if (keys.count(Pack(c)) && f(c)) return true;
        }
      }
    }
    return false;
  }
};

struct Known {
  std::string id;
  Shape shape;
  bool movable;
  internal::FastShapeDistance distance;
};

/// Which known objects a query part ignores (bit i for known object i).
class IgnoreMask {
 public:
  void Set(std::size_t i) {
    if (i < 64) {
      small_ |= std::uint64_t{1} << i;
    } else {
      if (large_.size() <= i) large_.resize(i + 1, false);
      large_[i] = true;
    }
  }
  bool Test(std::size_t i) const {
    return i < 64 ? ((small_ >> i) & 1) : (i < large_.size() && large_[i]);
  }
  bool Any() const { return small_ != 0 || !large_.empty(); }

 private:
  std::uint64_t small_ = 0;
  std::vector<bool> large_;
};

/// The rules of one query part, resolved against the known objects once per query.
struct Rules {
  IgnoreMask ignored;
  bool any_fixed_ignored = false;
  bool stereo = true;
  bool laser = true;
  /// Every known object whose id is the support surface or the noise surface: stereo and laser
  /// cells within support_band_m of one of them are excused (CollisionMap's band rule).
  std::vector<const Known*> band_surfaces;
  double support_band_m = 0.0;
  /// Nothing excepted: the query's obstacles are exactly the grid's (upper bounds apply).
  bool complete = true;
};

/// A sphere of the arm template: its centre in its frame's link.
struct TemplateSphere {
  int frame = 0;  ///< ArmLink whose pose places it
  int link = 0;   ///< the link reported in contacts (kGripperFingerLink for fingers)
  Eigen::Vector3d local;
  double radius = 0.0;
};

/// Spheres of one link frame and their bounding sphere (in that frame).
struct SphereGroup {
  int frame = 0;
  std::size_t begin = 0, end = 0;  ///< range in the sphere list
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

/// A body box whose centre and half extents are affine in the torso value.
struct BodyBox {
  Eigen::Matrix3d R;
  Eigen::Vector3d c0, dc, h0, dh;
  bool torso_rigid = false;  ///< moves with torso_lift_link unchanged
  worldmodel::OrientedBox At(double t) const {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = R;
    X.translation() = c0 + t * dc;
    return worldmodel::OrientedBox(X, (h0 + t * dh).cwiseMax(0.0));
  }
};

double SphereBoxDistance(const Eigen::Matrix3d& R, const Eigen::Vector3d& c,
                         const Eigen::Vector3d& h, const Eigen::Vector3d& p) {
  return ((R.transpose() * (p - c)).cwiseAbs() - h).cwiseMax(0.0).norm();
}

double BoundingRadius(const Shape& s) {
  if (const auto* b = std::get_if<worldmodel::OrientedBox>(&s)) return b->half_extents().norm();
  const auto& c = std::get<worldmodel::Cylinder>(s);
  return std::hypot(c.radius(), 0.5 * c.height());
}

worldmodel::OrientedBox CubeAt(const Eigen::Vector3i& cell, double cell_m) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = CellCentre(cell, cell_m);
  return worldmodel::OrientedBox(X, Eigen::Vector3d::Constant(0.5 * cell_m));
}

/// Exact overlap of a shape and a lattice cube (touching counts), with cheap rejections first.
bool ShapeTouchesCell(const Shape& s, const Eigen::Vector3i& cell, double cell_m) {
  const double sd = worldmodel::SignedDistance(s, CellCentre(cell, cell_m));
  if (sd > 0.5 * std::sqrt(3.0) * cell_m + 1e-7) return false;
  if (sd <= 0) return true;
  return worldmodel::Overlaps(Shape(CubeAt(cell, cell_m)), s);
}

// Elementary post-rotations R <- R * R_axis(a): two columns change.
inline void PostRotateZ(Eigen::Matrix3d& R, double c, double s) {
  const Eigen::Vector3d c0 = R.col(0);
  R.col(0) = c * c0 + s * R.col(1);
  R.col(1) = c * R.col(1) - s * c0;
}
inline void PostRotateY(Eigen::Matrix3d& R, double c, double s) {
  const Eigen::Vector3d c0 = R.col(0);
  R.col(0) = c * c0 - s * R.col(2);
  R.col(2) = s * c0 + c * R.col(2);
}
inline void PostRotateX(Eigen::Matrix3d& R, double c, double s) {
  const Eigen::Vector3d c1 = R.col(1);
  R.col(1) = c * c1 + s * R.col(2);
  R.col(2) = c * R.col(2) - s * c1;
}

/// Link frames of the right arm in base_link, from the chain's structure (axes z y x y x y x, link
/// offsets along x); verified against worldmodel::RightArmForwardKinematics at construction.
struct LinkFrames {
  std::array<Eigen::Matrix3d, worldmodel::kArmLinkCount> R;
  std::array<Eigen::Vector3d, worldmodel::kArmLinkCount> p;
  Eigen::Isometry3d Tool() const {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = R[worldmodel::kWristRollLink];
    X.translation() = p[worldmodel::kWristRollLink] +
                      worldmodel::kToolOffsetX * R[worldmodel::kWristRollLink].col(0);
    return X;
  }
};

void FastArmFrames(const Eigen::Vector3d& pan_at_zero_torso, double torso_m,
                   const worldmodel::ArmJoints& q, LinkFrames* f) {
  double c[7], s[7];
  for (int i = 0; i < 7; ++i) internal::SinCos(q[i], &s[i], &c[i]);
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = pan_at_zero_torso + Eigen::Vector3d(0, 0, torso_m);
  PostRotateZ(R, c[0], s[0]);
  f->R[0] = R;
  f->p[0] = p;
  p += worldmodel::kShoulderLiftX * R.col(0);
  PostRotateY(R, c[1], s[1]);
  f->R[1] = R;
  f->p[1] = p;
  PostRotateX(R, c[2], s[2]);
  f->R[2] = R;
  f->p[2] = p;
  p += worldmodel::kUpperArmLength * R.col(0);
  PostRotateY(R, c[3], s[3]);
  f->R[3] = R;
  f->p[3] = p;
  PostRotateX(R, c[4], s[4]);
  f->R[4] = R;
  f->p[4] = p;
  p += worldmodel::kForearmLength * R.col(0);
  PostRotateY(R, c[5], s[5]);
  f->R[5] = R;
  f->p[5] = p;
  PostRotateX(R, c[6], s[6]);
  f->R[6] = R;
  f->p[6] = p;
}

}  // namespace

struct CollisionChecker::Impl {
  CollisionCheckerParams params;
  CollisionCheckerStats stats;
  worldmodel::CollisionMapParams map_params;
  std::vector<Known> known;

  // Bounds of all obstacles grown by more than kMaxStoredM (see FarClear).
  bool has_obstacles = false;
  Eigen::Vector3d near_lo = Eigen::Vector3d::Zero(), near_hi = Eigen::Vector3d::Zero();
  bool has_grid = false;
  // World grid: kChannels bytes per cell over grid_box.
  double cell_m = 0.01;
  double inv_cell = 100.0;
  Eigen::Vector3d grid_origin = Eigen::Vector3d::Zero();  ///< corner of grid_box.lo
  CellBox grid_box;
  std::vector<std::array<std::uint8_t, kChannels>> grid;
  /// Blocks of 2 x 2 x 2 fine cells: the minimum over the block and over all channels. For a
  /// point p of a fine cell with centre v, d(p) >= q(v) - |p - v| >= coarse - |p - v|: the same
  /// test as the fine one with a smaller value, from an eighth of the memory (1 byte per 8 cells).
  std::vector<std::uint8_t> coarse;
  /// The block's maximum of the all-layer minimum: d(p) < coarse_hi + 1 mm + |p - v|, an upper
  /// bound that proves a contact when nothing is excepted (Rules::complete). Only read when the
  /// lower bound fails, so it stays out of the hot cache lines.
  std::vector<std::uint8_t> coarse_hi;
  std::size_t coarse_nx = 0, coarse_ny = 0;
  // Occupancy at cell_m over grid_box grown by the transform's reach.
  internal::OccupancyBits stereo_bits, laser_bits;
  int laser_factor = 0;  ///< laser cell / grid cell when an integer (laser_bits exact), else 0
  /// How far (quanta) the grid's laser channel may lie below the distance itself, beyond the
  /// quantum (0 when it is transformed on the grid's lattice): upper bounds add it.
  int laser_slack_q = 0;
  SparseLayer stereo_sparse, laser_sparse;

  // Arm model.
  bool fast_fk = false;               ///< FastArmFrames verified against worldmodel's kinematics
  Eigen::Vector3d pan_at_zero_torso;  ///< r_shoulder_pan_joint origin at torso 0, base_link
  bool fast_spheres = false;
  std::vector<TemplateSphere> spheres;  ///< ordered by group
  std::vector<SphereGroup> groups;      ///< distal first
  double template_opening = 0.0;
  mutable std::mutex finger_mutex;
  mutable std::map<double, std::vector<Eigen::Vector3d>> finger_cache;  ///< opening -> locals

  // Body model.
  bool fast_body = false;
  std::vector<BodyBox> body;
  internal::ShapeDistanceGrid body_torso_grid;  ///< torso-rigid boxes, torso_lift_link frame
  internal::ShapeDistanceGrid body_base_grid;   ///< the others over the torso range, base_link

  // ---- construction ----
  void BuildWorld(const worldmodel::CollisionMap& map);
  /// The laser channel of the grid when laser cells are laser_factor >= 2 grid cells wide.
  void LaserTransformOnItsLattice(const std::vector<Eigen::Vector3d>& laser_centres);
  void BuildArm();
  void BuildBody();
  /// BuildArm and BuildBody, or a copy of what they built for the same robot parameters and
  /// torso range (they depend on nothing else; ~7 ms, once per world revision otherwise).
  void BuildRobot();

  // ---- queries ----
  Rules ResolveRules(const CollisionExceptions& except, const std::string* held_id) const;
  bool NearSupport(const Rules& rules, const Eigen::Vector3d& cell_centre) const {
    for (const Known* k : rules.band_surfaces) {
      if (worldmodel::SignedDistance(k->shape, cell_centre) <= rules.support_band_m) return true;
    }
    return false;
  }
  /// Where p falls in the grid: the fine cell's index, the coarse block's index, the squared
  /// distance from p to the fine cell's centre; false outside the grid. Truncation instead of
  /// floor: inside the grid the coordinates are positive. (Which cell rounding picks does not
  /// matter: the bound holds for any cell centre.)
  struct Where {
    std::size_t fine = 0, coarse = 0;
    double e2 = 0.0;
  };
  bool Locate(const Eigen::Vector3d& p, Where* w) const {
    if (!has_grid) return false;
    const Eigen::Vector3d u = (p - grid_origin) * inv_cell;
    if (!(u.x() >= 0 && u.y() >= 0 && u.z() >= 0 && u.x() < grid_box.size.x() &&
          u.y() < grid_box.size.y() && u.z() < grid_box.size.z())) {
      return false;
    }
    const int ix = static_cast<int>(u.x()), iy = static_cast<int>(u.y()),
              iz = static_cast<int>(u.z());
    const Eigen::Vector3d v =
        grid_origin + (Eigen::Vector3d(ix, iy, iz).array() + 0.5).matrix() * cell_m;
    w->e2 = (p - v).squaredNorm();
    w->fine = static_cast<std::size_t>(ix) +
              static_cast<std::size_t>(grid_box.size.x()) *
                  (static_cast<std::size_t>(iy) + static_cast<std::size_t>(grid_box.size.y()) * iz);
    w->coarse = static_cast<std::size_t>(ix >> 1) +
                coarse_nx * (static_cast<std::size_t>(iy >> 1) + coarse_ny * (iz >> 1));
    return true;
  }
  /// The fine cell of p and the squared distance to its centre (nullptr outside the grid).
  const std::array<std::uint8_t, kChannels>* Lookup(const Eigen::Vector3d& p, double* e2) const {
    Where w;
    if (!Locate(p, &w)) return nullptr;
    *e2 = w.e2;
    return &grid[w.fine];
  }
  /// True when the grid proves a sphere clear of the world under `rules`: first the coarse
  /// block's minimum over all layers (2 MB, cache-resident), then the fine cell.
  /// True when p lies outside the obstacles' grown bounds, so that every obstacle is farther than
  /// kMaxStoredM, and the radius is below that.
  bool FarClear(const Eigen::Vector3d& p, double r) const {
    if (r + kEpsM > internal::kMaxStoredM) return false;
    return !has_obstacles || (p.array() < near_lo.array()).any() ||
           (p.array() > near_hi.array()).any();
  }
  bool ProvesClear(const Eigen::Vector3d& p, double r, const Rules& rules) const {
    Where w;
    if (!Locate(p, &w)) return FarClear(p, r);
    if (FreeSq(coarse[w.coarse], r, w.e2)) return true;
    return FreeSq(Combined(grid[w.fine], rules), r, w.e2);
  }
  static std::uint8_t Combined(const std::array<std::uint8_t, kChannels>& q, const Rules& r) {
    std::uint8_t m = std::min(q[kFixed], q[kMovable]);
    if (r.stereo) m = std::min(m, q[kStereo]);
    if (r.laser) m = std::min(m, q[kLaser]);
    return m;
  }
  /// Exact: does the sphere touch a non-excused cell of the stereo / laser layer?
  bool StereoExact(const Eigen::Vector3d& p, double r, const Rules& rules) const;
  bool LaserExact(const Eigen::Vector3d& p, double r, const Rules& rules) const;
  /// The world test of one sphere: sink(hit) for each world part it touches, stopping as soon
  /// as sink returns true (then returns true).
  template <typename Sink>
  bool SphereWorld(const Eigen::Vector3d& p, double r, const Rules& rules, Sink&& sink) const;
  /// SphereWorld after the coarse test: `w` where Locate put p (nullptr outside the grid).
  template <typename Sink>
  bool SphereWorldFine(const Eigen::Vector3d& p, double r, const Rules& rules, const Where* w,
                       Sink&& sink) const;
  /// The self test of one sphere against the body boxes at torso t.
  bool SphereSelf(const Eigen::Vector3d& p, double r, double t,
                  const std::vector<worldmodel::OrientedBox>* slow_body) const;
  template <typename Sink>
  bool HeldWorld(const Shape& shape, const Rules& rules, Sink&& sink) const;
  bool HeldSelf(const Shape& shape, double t,
                const std::vector<worldmodel::OrientedBox>* slow_body) const;
  Eigen::Isometry3d ToolPose(const RobotState& state) const {
    if (!fast_fk) return worldmodel::RightArmToolPose(state.torso_m, state.q);
    LinkFrames f;
    FastArmFrames(pan_at_zero_torso, state.torso_m, state.q, &f);
    return f.Tool();
  }
  /// Sphere locals of the fingers for an opening (the template's, or cached).
  const std::vector<Eigen::Vector3d>* FingerLocals(double opening,
                                                   std::vector<Eigen::Vector3d>* storage) const;
  /// The state's arm spheres in base_link (slow path and Contacts).
  template <typename Visit>
  bool ForEachSphere(const RobotState& state, bool prune, const Rules& arm, bool check_self,
                     const std::vector<worldmodel::OrientedBox>* slow_body, Visit&& visit) const;
};

// ---------------------------------------------------------------------------------------------
// Construction.

void CollisionChecker::Impl::BuildWorld(const worldmodel::CollisionMap& map) {
  map_params = map.params();
  cell_m = map_params.stereo_voxel_m;
  for (const auto& k : map.known_objects()) {
    known.push_back({k.id, k.shape, k.movable, internal::FastShapeDistance(k.shape)});
  }

  // The grid covers the arm's reach for the torso range: a box around the shoulder pan origin's
  // path, grown by the reach of the sphere model and the margin.
  double reach = 0.0;
  for (const auto& s : spheres) {
    // Chain lengths up to the sphere's frame, plus its offset and radius: a bound on its distance
    // from the pan origin for every joint value.
    double chain = 0.0;
    if (s.frame >= worldmodel::kShoulderLiftLink) chain += worldmodel::kShoulderLiftX;
    if (s.frame >= worldmodel::kElbowFlexLink) chain += worldmodel::kUpperArmLength;
    if (s.frame >= worldmodel::kWristFlexLink) chain += worldmodel::kForearmLength;
    reach = std::max(reach, chain + s.local.norm() + s.radius);
  }
  if (spheres.empty()) reach = 1.2;
  const Eigen::Vector3d pan_min = worldmodel::TorsoLiftPose(params.torso_min_m) *
                                  Eigen::Vector3d(0, worldmodel::kRightShoulderY, 0);
  const Eigen::Vector3d pan_max = worldmodel::TorsoLiftPose(params.torso_max_m) *
                                  Eigen::Vector3d(0, worldmodel::kRightShoulderY, 0);
  const Eigen::Vector3d grow = Eigen::Vector3d::Constant(reach + params.grid_margin_m);
  const Eigen::Vector3d lo = pan_min.cwiseMin(pan_max) - grow;
  const Eigen::Vector3d hi = pan_min.cwiseMax(pan_max) + grow;
  // The obstacles' bounds: beyond them grown by more than the stored range every point is
  // farther than kMaxStoredM from everything (FarClear), so the grid stops there.
  const auto stereo_centres = map.StereoVoxelCentres();
  const auto laser_centres = map.LaserCellCentres();
  const double laser_m = map_params.laser_resolution_m;
  near_lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  near_hi = -near_lo;
  for (const auto& k : known) {
    Eigen::Vector3d a, b;
    internal::ShapeBounds(k.shape, &a, &b);
    near_lo = near_lo.cwiseMin(a);
    near_hi = near_hi.cwiseMax(b);
  }
  for (const auto& c : stereo_centres) {
    near_lo = near_lo.cwiseMin(c - Eigen::Vector3d::Constant(cell_m));
    near_hi = near_hi.cwiseMax(c + Eigen::Vector3d::Constant(cell_m));
  }
  for (const auto& c : laser_centres) {
    near_lo = near_lo.cwiseMin(c - Eigen::Vector3d::Constant(laser_m));
    near_hi = near_hi.cwiseMax(c + Eigen::Vector3d::Constant(laser_m));
  }
  has_obstacles = (near_lo.array() <= near_hi.array()).all();
  const Eigen::Vector3d far = Eigen::Vector3d::Constant(internal::kMaxStoredM + 2 * cell_m);
  near_lo -= far;
  near_hi += far;
  const Eigen::Vector3d glo = lo.cwiseMax(near_lo), ghi = hi.cwiseMin(near_hi);
  has_grid = has_obstacles && (glo.array() < ghi.array()).all();
  // The distance transform must see every cube within the stored range of the grid.
  const int reach_cells = static_cast<int>(std::ceil(internal::kMaxStoredM / cell_m)) + 2;
  CellBox ext;
  if (has_grid) {
    grid_box.lo = CellOf(glo, cell_m);
    grid_box.size = CellOf(ghi, cell_m) - grid_box.lo + Eigen::Vector3i::Ones();
    ext = grid_box.Grown(reach_cells);
    stereo_bits = internal::OccupancyBits(cell_m, ext);
    laser_bits = internal::OccupancyBits(cell_m, ext);
  }
  stereo_sparse.cell_m = cell_m;
  for (const auto& c : stereo_centres) {
    const Eigen::Vector3i cell = CellOf(c, cell_m);
    stereo_sparse.Add(cell);
    if (has_grid) stereo_bits.Set(cell);
  }
  laser_sparse.cell_m = laser_m;
  const double ratio = laser_m / cell_m;
  laser_factor = static_cast<int>(std::lround(ratio));
  if (laser_factor < 1 || std::abs(ratio - laser_factor) > 1e-9 * ratio) laser_factor = 0;
  for (const auto& c : laser_centres) {
    const Eigen::Vector3i cell = CellOf(c, laser_m);
    laser_sparse.Add(cell);
    if (!has_grid) continue;
    if (laser_factor > 0) {
      const Eigen::Vector3i base = cell * laser_factor;
      for (int z = 0; z < laser_factor; ++z) {
        for (int y = 0; y < laser_factor; ++y) {
          for (int x = 0; x < laser_factor; ++x) laser_bits.Set(base + Eigen::Vector3i(x, y, z));
        }
      }
    } else {
      // Every grid cell the laser cube touches: a superset, so the distances stay lower bounds;
      // exact laser tests then use the sparse cells.
      const Eigen::Vector3d a = cell.cast<double>() * laser_m;
      const Eigen::Vector3i c0 = CellOf(a, cell_m);
      const Eigen::Vector3i c1 = CellOf(a + Eigen::Vector3d::Constant(laser_m), cell_m);
      for (int z = c0.z(); z <= c1.z(); ++z) {
        for (int y = c0.y(); y <= c1.y(); ++y) {
          for (int x = c0.x(); x <= c1.x(); ++x) laser_bits.Set(Eigen::Vector3i(x, y, z));
        }
      }
    }
  }

  inv_cell = 1.0 / cell_m;
  if (!has_grid) return;
  grid_origin = grid_box.lo.cast<double>() * cell_m;
  grid.assign(grid_box.Count(), {kSaturated, kSaturated, kSaturated, kSaturated});
  // Quarter-cells-squared -> stored millimetres, as a table.
  const int cap_cells = reach_cells;
  std::vector<std::uint8_t> table(4 * cap_cells * cap_cells + 1);
  for (std::size_t i = 0; i < table.size(); ++i) {
    table[i] = internal::QuantiseDown(0.5 * cell_m * std::sqrt(static_cast<double>(i)));
  }
  // Only the grid's cells (the bits' box is the grid grown by the cap).
  const auto transform = [&](const internal::OccupancyBits& bits, int channel) {
    const std::vector<std::uint16_t> d = internal::CubeDistanceTransform(bits, cap_cells, grid_box);
    for (std::size_t i = 0; i < d.size(); ++i) {
      grid[i][channel] = d[i] < table.size() ? table[d[i]] : kSaturated;
    }
  };
  transform(stereo_bits, kStereo);
  if (laser_factor >= 2) {
    LaserTransformOnItsLattice(laser_centres);
  } else {
    transform(laser_bits, kLaser);
  }
  for (const auto& k : known) {
    internal::RasteriseShapeDistance(k.shape, cell_m, grid_box, kChannels,
                                     k.movable ? kMovable : kFixed, grid.front().data());
  }
  coarse_nx = (grid_box.size.x() + 1) / 2;
  coarse_ny = (grid_box.size.y() + 1) / 2;
  const std::size_t coarse_nz = (grid_box.size.z() + 1) / 2;
  coarse.assign(coarse_nx * coarse_ny * coarse_nz, kSaturated);
  coarse_hi.assign(coarse.size(), 0);
  for (int z = 0; z < grid_box.size.z(); ++z) {
    for (int y = 0; y < grid_box.size.y(); ++y) {
      const std::size_t row = coarse_nx * ((y >> 1) + coarse_ny * (z >> 1));
      const auto* cell = &grid[grid_box.Linear(grid_box.lo + Eigen::Vector3i(0, y, z))];
      for (int x = 0; x < grid_box.size.x(); ++x, ++cell) {
        const auto& q = *cell;
        const std::uint8_t m = std::min(std::min(q[0], q[1]), std::min(q[2], q[3]));
        std::uint8_t& c = coarse[row + (x >> 1)];
        c = std::min(c, m);
        // The upper bound: the laser channel's value is up to laser_slack_q below its own.
        const std::uint8_t laser_hi = static_cast<std::uint8_t>(std::min<int>(
            kSaturated, q[kLaser] == kSaturated ? kSaturated : q[kLaser] + laser_slack_q));
        const std::uint8_t m_hi = std::min({q[kFixed], q[kMovable], q[kStereo], laser_hi});
        std::uint8_t& h = coarse_hi[row + (x >> 1)];
        h = std::max(h, m_hi);
      }
    }
  }
}

void CollisionChecker::Impl::LaserTransformOnItsLattice(
    const std::vector<Eigen::Vector3d>& laser_centres) {
  // The transform runs on the laser's own lattice (laser_factor^3 times fewer cells, lines
  // laser_factor times shorter), and each grid cell takes the distance from the centre of the
  // laser-lattice cell it lies in, less the farthest a grid cell's centre is from that centre
  // (the triangle inequality): a lower bound up to `slack` below the grid cell's own distance,
  // which is all the grid promises (LaserExact decides near laser cells).
  const int f = laser_factor;
  const double laser_m = map_params.laser_resolution_m;  // cell_m * f, to 1e-9 relative
  const double slack = std::sqrt(3.0) * 0.5 * (f - 1) * cell_m + 1e-9;
  // The grid cell's own distance d is within `slack` of the lattice cell centre's dc, so a stored
  // value v = QuantiseDown(dc - slack) bounds it from above by (v + 1) quanta + 2 slack.
  laser_slack_q = static_cast<int>(std::ceil(2 * slack / internal::kQuantumM));
  const auto coarse_of = [f](const Eigen::Vector3i& c) {
    return Eigen::Vector3i(FloorDiv(c.x(), f), FloorDiv(c.y(), f), FloorDiv(c.z(), f));
  };
  // Every laser cell within the transform's reach of the grid (the fine bits' box, grown).
  const CellBox& ext = laser_bits.box();
  CellBox lattice;
  lattice.lo = coarse_of(ext.lo);
  lattice.size =
      coarse_of(ext.lo + ext.size - Eigen::Vector3i::Ones()) - lattice.lo + Eigen::Vector3i::Ones();
  internal::OccupancyBits bits(laser_m, lattice);
  for (const auto& c : laser_centres) bits.Set(CellOf(c, laser_m));
  CellBox out;
  out.lo = coarse_of(grid_box.lo);
  out.size = coarse_of(grid_box.lo + grid_box.size - Eigen::Vector3i::Ones()) - out.lo +
             Eigen::Vector3i::Ones();
  // Far (beyond the cap) must still mean at least kMaxStoredM after the slack.
  const int cap = static_cast<int>(std::ceil((internal::kMaxStoredM + slack) / laser_m)) + 1;
  const std::vector<std::uint16_t> d = internal::CubeDistanceTransform(bits, cap, out);
  std::vector<std::uint8_t> table(4 * cap * cap + 1);
  for (std::size_t i = 0; i < table.size(); ++i) {
    table[i] = internal::QuantiseDown(0.5 * laser_m * std::sqrt(static_cast<double>(i)) - slack);
  }
  std::vector<std::size_t> column(grid_box.size.x());  // x offset of each grid column in `d`
  for (int x = 0; x < grid_box.size.x(); ++x) {
    column[x] = static_cast<std::size_t>(FloorDiv(grid_box.lo.x() + x, f) - out.lo.x());
  }
  for (int z = 0; z < grid_box.size.z(); ++z) {
    for (int y = 0; y < grid_box.size.y(); ++y) {
      const Eigen::Vector3i row = grid_box.lo + Eigen::Vector3i(0, y, z);
      const std::uint16_t* src = d.data() + out.Linear(coarse_of(row)) - column[0];
      auto* dst = &grid[grid_box.Linear(row)];
      for (int x = 0; x < grid_box.size.x(); ++x) {
        const std::uint16_t v = src[column[x]];
        dst[x][kLaser] = v < table.size() ? table[v] : kSaturated;
      }
    }
  }
}

void CollisionChecker::Impl::BuildArm() {
  // The fast kinematics must reproduce worldmodel's to 1e-12 on a spread of configurations.
  pan_at_zero_torso =
      worldmodel::TorsoLiftPose(0.0) * Eigen::Vector3d(0, worldmodel::kRightShoulderY, 0);
  {
    std::mt19937_64 rng(12345);
    std::uniform_real_distribution<double> u(-3.5, 3.5), torso(0.0, 0.4);
    fast_fk = true;
    for (int i = 0; i < 50 && fast_fk; ++i) {
      worldmodel::ArmJoints q;
      for (auto& v : q) v = u(rng);
      const double t = torso(rng);
      LinkFrames f;
      FastArmFrames(pan_at_zero_torso, t, q, &f);
      const auto truth = worldmodel::RightArmForwardKinematics(t, q);
      for (int k = 0; k < worldmodel::kArmLinkCount; ++k) {
        if ((f.R[k] - truth.X_base_link[k].linear()).norm() > 1e-12 ||
            (f.p[k] - truth.X_base_link[k].translation()).norm() > 1e-12) {
          fast_fk = false;
        }
      }
      if ((f.Tool().matrix() - truth.X_base_tool.matrix()).norm() > 1e-12) fast_fk = false;
    }
  }
  // The sphere model is worldmodel's (RightArmSpheres). For speed, each sphere is expressed once
  // in the frame of the link that carries it and placed per query with that link's pose; the
  // template is verified against RightArmSpheres on several configurations and dropped (every
  // query then calls RightArmSpheres) if any sphere does not match.
  template_opening = params.robot.gripper_opening_m;
  const worldmodel::ArmJoints q_ref = {-0.3, 0.4, -1.1, -1.2, 0.7, -0.9, 0.5};
  const auto ref = worldmodel::RightArmSpheres(0.0, q_ref, params.robot);
  const auto poses = worldmodel::RightArmForwardKinematics(0.0, q_ref);
  std::vector<TemplateSphere> list;
  for (const auto& s : ref) {
    TemplateSphere t;
    t.link = s.link;
    t.frame = s.link == worldmodel::kGripperFingerLink ? worldmodel::kWristRollLink : s.link;
    if (t.frame < 0 || t.frame >= worldmodel::kArmLinkCount) return;
    t.local = poses.X_base_link[t.frame].inverse() * s.centre;
    t.radius = s.radius_m;
    list.push_back(t);
  }
  const worldmodel::ArmJoints checks[] = {{0.5, -0.3, -2.9, -0.2, 2.1, -1.9, -2.5},
                                          {-2.0, 1.2, 0.3, -2.0, -3.0, -0.2, 3.0},
                                          {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0}};
  const double torsos[] = {0.0, 0.17, 0.33};
  for (int i = 0; i < 3; ++i) {
    const auto truth = worldmodel::RightArmSpheres(torsos[i], checks[i], params.robot);
    const auto p = worldmodel::RightArmForwardKinematics(torsos[i], checks[i]);
    if (truth.size() != list.size()) return;
    for (std::size_t k = 0; k < list.size(); ++k) {
      const Eigen::Vector3d c = p.X_base_link[list[k].frame] * list[k].local;
      if ((c - truth[k].centre).norm() > 1e-12 || truth[k].link != list[k].link ||
          std::abs(truth[k].radius_m - list[k].radius) > 1e-12) {
        return;
      }
    }
  }
  // Group by frame, distal frames first (they meet obstacles first).
  for (int frame = worldmodel::kArmLinkCount - 1; frame >= 0; --frame) {
    SphereGroup g;
    g.frame = frame;
    g.begin = spheres.size();
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
    for (const auto& s : list) {
      if (s.frame != frame) continue;
      spheres.push_back(s);
      lo = lo.cwiseMin(s.local);
      hi = hi.cwiseMax(s.local);
    }
    g.end = spheres.size();
    if (g.end == g.begin) continue;
    g.centre = 0.5 * (lo + hi);
    for (std::size_t k = g.begin; k < g.end; ++k) {
      g.radius = std::max(g.radius, (spheres[k].local - g.centre).norm() + spheres[k].radius);
    }
    groups.push_back(g);
  }
  fast_spheres = true;
}

namespace {

// What BuildArm and BuildBody make.
struct RobotPart {
  double padding_m, gripper_opening_m, torso_min_m, torso_max_m;  // the key
  bool fast_fk, fast_spheres, fast_body;
  Eigen::Vector3d pan_at_zero_torso;
  std::vector<TemplateSphere> spheres;
  std::vector<SphereGroup> groups;
  double template_opening;
  std::vector<BodyBox> body;
  internal::ShapeDistanceGrid body_torso_grid, body_base_grid;
};

}  // namespace

void CollisionChecker::Impl::BuildRobot() {
  static std::mutex mutex;
  static std::vector<RobotPart> cache;  // a few entries: planners share their parameters
  const auto matches = [this](const RobotPart& r) {
    return r.padding_m == params.robot.padding_m &&
           r.gripper_opening_m == params.robot.gripper_opening_m &&
           r.torso_min_m == params.torso_min_m && r.torso_max_m == params.torso_max_m;
  };
  {
    std::lock_guard<std::mutex> lock(mutex);
    for (const RobotPart& r : cache) {
      if (!matches(r)) continue;
      fast_fk = r.fast_fk;
      fast_spheres = r.fast_spheres;
      fast_body = r.fast_body;
      pan_at_zero_torso = r.pan_at_zero_torso;
      spheres = r.spheres;
      groups = r.groups;
      template_opening = r.template_opening;
      body = r.body;
      body_torso_grid = r.body_torso_grid;
      body_base_grid = r.body_base_grid;
      return;
    }
  }
  BuildArm();
  BuildBody();
  RobotPart r{params.robot.padding_m,
              params.robot.gripper_opening_m,
              params.torso_min_m,
              params.torso_max_m,
              fast_fk,
              fast_spheres,
              fast_body,
              pan_at_zero_torso,
              spheres,
              groups,
              template_opening,
              body,
              body_torso_grid,
              body_base_grid};
  std::lock_guard<std::mutex> lock(mutex);
  if (cache.size() >= 8) cache.erase(cache.begin());
  cache.push_back(std::move(r));
}

void CollisionChecker::Impl::BuildBody() {
  // RobotBodyBoxes at several torso values: each box must keep its rotation and have an affine
  // centre and size in the torso value (checked); then the body is placed per query without
  // calling RobotBodyBoxes.
  const double t0 = worldmodel::kTorsoMin, t1 = worldmodel::kTorsoMax;
  const auto b0 = worldmodel::RobotBodyBoxes(t0, params.robot);
  const auto b1 = worldmodel::RobotBodyBoxes(t1, params.robot);
  if (b0.size() != b1.size()) return;
  std::vector<BodyBox> boxes;
  for (std::size_t i = 0; i < b0.size(); ++i) {
    BodyBox b;
    b.R = b0[i].pose().linear();
    if ((b1[i].pose().linear() - b.R).norm() > 1e-12) return;
    b.dc = (b1[i].center() - b0[i].center()) / (t1 - t0);
    b.c0 = b0[i].center() - t0 * b.dc;
    b.dh = (b1[i].half_extents() - b0[i].half_extents()) / (t1 - t0);
    b.h0 = b0[i].half_extents() - t0 * b.dh;
    b.torso_rigid = (b.dc - Eigen::Vector3d::UnitZ()).norm() < 1e-12 && b.dh.norm() < 1e-12;
    boxes.push_back(b);
  }
  for (const double t : {0.05, 0.1234, 0.2, 0.29, params.torso_min_m, params.torso_max_m}) {
    const auto truth = worldmodel::RobotBodyBoxes(t, params.robot);
    if (truth.size() != boxes.size()) return;
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      const auto b = boxes[i].At(t);
      if ((b.center() - truth[i].center()).norm() > 1e-12 ||
          (b.half_extents() - truth[i].half_extents()).norm() > 1e-12 ||
          (truth[i].pose().linear() - boxes[i].R).norm() > 1e-12) {
        return;
      }
    }
  }
  body = boxes;
  // Torso-rigid boxes in torso_lift_link (independent of the torso value); the others in
  // base_link, each as the box spanning its extent over the checker's torso range (a superset of
  // the box at every torso value in the range, so the grid stays a lower bound there).
  std::vector<Shape> torso_shapes, base_shapes;
  const Eigen::Vector3d torso_at_zero = worldmodel::TorsoLiftPose(0.0).translation();
  for (const auto& b : body) {
    if (b.torso_rigid) {
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.linear() = b.R;
      X.translation() = b.c0 - torso_at_zero;
      torso_shapes.push_back(worldmodel::OrientedBox(X, b.h0));
    } else {
      const auto a = b.At(params.torso_min_m), c = b.At(params.torso_max_m);
      // Extents of both boxes along the shared axes.
      const Eigen::Vector3d ca = b.R.transpose() * a.center(), cc = b.R.transpose() * c.center();
      const Eigen::Vector3d lo = (ca - a.half_extents()).cwiseMin(cc - c.half_extents());
      const Eigen::Vector3d hi = (ca + a.half_extents()).cwiseMax(cc + c.half_extents());
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.linear() = b.R;
      X.translation() = b.R * (0.5 * (lo + hi));
      base_shapes.push_back(worldmodel::OrientedBox(X, 0.5 * (hi - lo)));
    }
  }
  // 2 cm cells: the two grids stay small enough (about 0.5 MB) to live in cache.
  body_torso_grid = internal::ShapeDistanceGrid(torso_shapes, 0.02);
  body_base_grid = internal::ShapeDistanceGrid(base_shapes, 0.02);
  fast_body = true;
}

// ---------------------------------------------------------------------------------------------
// Queries.

Rules CollisionChecker::Impl::ResolveRules(const CollisionExceptions& except,
                                           const std::string* held_id) const {
  Rules r;
  r.stereo = !except.ignore_stereo_points;
  r.laser = !except.ignore_laser_points;
  r.support_band_m = except.support_band_m;
  r.complete = r.stereo && r.laser && !except.support_surface && !except.noise_surface;
  const bool any_ids =
      !except.ignore_objects.empty() || except.support_surface || except.noise_surface || held_id;
  if (!any_ids) return r;
  for (std::size_t i = 0; i < known.size(); ++i) {
    const std::string& id = known[i].id;
    const bool is_support = except.support_surface && *except.support_surface == id;
    const bool is_noise = except.noise_surface && *except.noise_surface == id;
    if (is_support || is_noise) r.band_surfaces.push_back(&known[i]);
    if (is_support || except.ignore_objects.count(id) || (held_id && *held_id == id)) {
      r.ignored.Set(i);
      r.complete = false;
      if (!known[i].movable) r.any_fixed_ignored = true;
    }
  }
  return r;
}

bool CollisionChecker::Impl::StereoExact(const Eigen::Vector3d& p, double r,
                                         const Rules& rules) const {
  const auto excused = [&](const Eigen::Vector3i& c) {
    return !NearSupport(rules, CellCentre(c, cell_m));
  };
  if (stereo_bits.SphereInside(p, r)) return stereo_bits.AnyWithin(p, r, excused);
  const double rr = r + kEpsM;
  const Eigen::Vector3d reach = Eigen::Vector3d::Constant(rr);
  return stereo_sparse.AnyInRange(
      CellOf(p - reach, cell_m), CellOf(p + reach, cell_m), [&](const Eigen::Vector3i& c) {
        return internal::PointCellDistance(p, c, cell_m) <= rr && excused(c);
      });
}

bool CollisionChecker::Impl::LaserExact(const Eigen::Vector3d& p, double r,
                                        const Rules& rules) const {
  const double laser_m = laser_sparse.cell_m;
  if (laser_factor > 0 && laser_bits.SphereInside(p, r)) {
    const int f = laser_factor;
    return laser_bits.AnyWithin(p, r, [&](const Eigen::Vector3i& c) {
      const Eigen::Vector3i parent(FloorDiv(c.x(), f), FloorDiv(c.y(), f), FloorDiv(c.z(), f));
      return !NearSupport(rules, CellCentre(parent, laser_m));
    });
  }
  const double rr = r + kEpsM;
  const Eigen::Vector3d reach = Eigen::Vector3d::Constant(rr);
  return laser_sparse.AnyInRange(CellOf(p - reach, laser_m), CellOf(p + reach, laser_m),
                                 [&](const Eigen::Vector3i& c) {
                                   return internal::PointCellDistance(p, c, laser_m) <= rr &&
                                          !NearSupport(rules, CellCentre(c, laser_m));
                                 });
}

template <typename Sink>
bool CollisionChecker::Impl::SphereWorld(const Eigen::Vector3d& p, double r, const Rules& rules,
                                         Sink&& sink) const {
  Where w;
  const bool in_grid = Locate(p, &w);
  if (in_grid) {
    if (FreeSq(coarse[w.coarse], r, w.e2)) return false;
    // A certain contact from the coarse upper bound, when only the answer (not the part) is
    // asked for: the sink is then a plain "stop" that ignores the hit's content.
    if (kAnswerOnly<Sink> && rules.complete) {
      const std::uint8_t h = coarse_hi[w.coarse];
      const double t = r - (h + 1) * kQuantumM - 2e-7;
      if (h < kSaturated && t >= 0 && t * t >= w.e2) {
        return sink(CollisionHit{CollisionLayer::kKnownObjects, ""});
      }
    }
  }
  if (!in_grid && FarClear(p, r)) return false;
  return SphereWorldFine(p, r, rules, in_grid ? &w : nullptr, sink);
}

template <typename Sink>
bool CollisionChecker::Impl::SphereWorldFine(const Eigen::Vector3d& p, double r, const Rules& rules,
                                             const Where* w, Sink&& sink) const {
  const auto* q = w ? &grid[w->fine] : nullptr;
  if (q && FreeSq(Combined(*q, rules), r, w->e2)) return false;
  const double e = w ? std::sqrt(w->e2) : 0.0;
  // Layer 1: the objects whose channel does not prove the sphere clear.
  const bool fixed = !q || !Free((*q)[kFixed], r, e);
  const bool movable = !q || !Free((*q)[kMovable], r, e);
  if (fixed || movable) {
    const double rr = r + kEpsM;
    for (std::size_t i = 0; i < known.size(); ++i) {
      const Known& k = known[i];
      if (!(k.movable ? movable : fixed) || rules.ignored.Test(i)) continue;
      if (k.distance(p) <= rr && sink(CollisionHit{CollisionLayer::kKnownObjects, k.id})) {
        return true;
      }
    }
  }
  // Layers 2 and 3.
  if (rules.stereo && (!q || !Free((*q)[kStereo], r, e))) {
    const bool hit = (q && rules.band_surfaces.empty() && CertainHit((*q)[kStereo], r, e)) ||
                     StereoExact(p, r, rules);
    if (hit && sink(CollisionHit{CollisionLayer::kStereoPoints, ""})) return true;
  }
  if (rules.laser && (!q || !Free((*q)[kLaser], r, e))) {
    const bool hit = (q && laser_factor > 0 && rules.band_surfaces.empty() &&
                      CertainHit((*q)[kLaser], r, e, laser_slack_q)) ||
                     LaserExact(p, r, rules);
    if (hit && sink(CollisionHit{CollisionLayer::kLaserPoints, ""})) return true;
  }
  return false;
}

bool CollisionChecker::Impl::SphereSelf(
    const Eigen::Vector3d& p, double r, double t,
    const std::vector<worldmodel::OrientedBox>* slow_body) const {
  const double rr = r + kEpsM;
  if (slow_body) {
    for (const auto& b : *slow_body) {
      if (SphereBoxDistance(b.pose().linear(), b.center(), b.half_extents(), p) <= rr) return true;
    }
    return false;
  }
  const Eigen::Vector3d torso = worldmodel::TorsoLiftPose(t).translation();
  const bool torso_near = !body_torso_grid.ProvesClear(p - torso, r);
  const bool base_in_range = t >= params.torso_min_m && t <= params.torso_max_m;
  const bool base_near = !base_in_range || !body_base_grid.ProvesClear(p, r);
  if (!torso_near && !base_near) return false;
  for (const auto& b : body) {
    if (!(b.torso_rigid ? torso_near : base_near)) continue;
    if (SphereBoxDistance(b.R, b.c0 + t * b.dc, (b.h0 + t * b.dh).cwiseMax(0.0), p) <= rr) {
      return true;
    }
  }
  return false;
}

template <typename Sink>
bool CollisionChecker::Impl::HeldWorld(const Shape& shape, const Rules& rules, Sink&& sink) const {
  const Eigen::Vector3d centre = worldmodel::PoseOf(shape).translation();
  const double R = BoundingRadius(shape);
  double e2 = 0.0;
  const auto* q = Lookup(centre, &e2);
  if (q && FreeSq(Combined(*q, rules), R, e2)) return false;
  if (!q && FarClear(centre, R)) return false;
  const double e = std::sqrt(e2);
  for (std::size_t i = 0; i < known.size(); ++i) {
    const Known& k = known[i];
    if (rules.ignored.Test(i) || k.distance(centre) > R + 1e-7) continue;
    if (worldmodel::Overlaps(shape, k.shape) &&
        sink(CollisionHit{CollisionLayer::kKnownObjects, k.id})) {
      return true;
    }
  }
  Eigen::Vector3d lo, hi;
  internal::ShapeBounds(shape, &lo, &hi);
  lo.array() -= 1e-7;
  hi.array() += 1e-7;
  if (rules.stereo && (!q || !Free((*q)[kStereo], R, e))) {
    const Eigen::Vector3i a = CellOf(lo, cell_m), b = CellOf(hi, cell_m);
    const auto test = [&](const Eigen::Vector3i& c) {
      return ShapeTouchesCell(shape, c, cell_m) && !NearSupport(rules, CellCentre(c, cell_m));
    };
    const bool hit = stereo_bits.box().ContainsRange(a, b) ? stereo_bits.AnyInRange(a, b, test)
                                                           : stereo_sparse.AnyInRange(a, b, test);
    if (hit && sink(CollisionHit{CollisionLayer::kStereoPoints, ""})) return true;
  }
  if (rules.laser && (!q || !Free((*q)[kLaser], R, e))) {
    const double laser_m = laser_sparse.cell_m;
    const Eigen::Vector3i a = CellOf(lo, cell_m), b = CellOf(hi, cell_m);
    bool hit;
    if (laser_factor > 0 && laser_bits.box().ContainsRange(a, b)) {
      const int f = laser_factor;
      hit = laser_bits.AnyInRange(a, b, [&](const Eigen::Vector3i& c) {
        // A laser cube is the union of its sub-cubes: touching one is touching it.
        const Eigen::Vector3i parent(FloorDiv(c.x(), f), FloorDiv(c.y(), f), FloorDiv(c.z(), f));
        return ShapeTouchesCell(shape, c, cell_m) &&
               !NearSupport(rules, CellCentre(parent, laser_m));
      });
    } else {
      hit = laser_sparse.AnyInRange(CellOf(lo, laser_m), CellOf(hi, laser_m),
                                    [&](const Eigen::Vector3i& c) {
                                      return ShapeTouchesCell(shape, c, laser_m) &&
                                             !NearSupport(rules, CellCentre(c, laser_m));
                                    });
    }
    if (hit && sink(CollisionHit{CollisionLayer::kLaserPoints, ""})) return true;
  }
  return false;
}

bool CollisionChecker::Impl::HeldSelf(const Shape& shape, double t,
                                      const std::vector<worldmodel::OrientedBox>* slow_body) const {
  const Eigen::Vector3d centre = worldmodel::PoseOf(shape).translation();
  const double R = BoundingRadius(shape);
  std::vector<worldmodel::OrientedBox> boxes;
  if (slow_body) {
    boxes = *slow_body;
  } else {
    const Eigen::Vector3d torso = worldmodel::TorsoLiftPose(t).translation();
    const bool base_in_range = t >= params.torso_min_m && t <= params.torso_max_m;
    if (body_torso_grid.ProvesClear(centre - torso, R) && base_in_range &&
        body_base_grid.ProvesClear(centre, R)) {
      return false;
    }
    for (const auto& b : body) boxes.push_back(b.At(t));
  }
  for (const auto& b : boxes) {
    if (b.SignedDistance(centre) <= R + 1e-7 && worldmodel::Overlaps(shape, Shape(b))) return true;
  }
  return false;
}

const std::vector<Eigen::Vector3d>* CollisionChecker::Impl::FingerLocals(
    double opening, std::vector<Eigen::Vector3d>* storage) const {
  std::lock_guard<std::mutex> lock(finger_mutex);
  auto it = finger_cache.find(opening);
  if (it == finger_cache.end()) {
    worldmodel::RobotCollisionParams p = params.robot;
    p.gripper_opening_m = opening;
    const worldmodel::ArmJoints q0{};
    const auto all = worldmodel::RightArmSpheres(0.0, q0, p);
    const auto poses = worldmodel::RightArmForwardKinematics(0.0, q0);
    std::vector<Eigen::Vector3d> locals;
    for (const auto& s : all) {
      if (s.link == worldmodel::kGripperFingerLink) {
        locals.push_back(poses.X_base_link[worldmodel::kWristRollLink].inverse() * s.centre);
      }
    }
    if (finger_cache.size() > 64) finger_cache.clear();
    it = finger_cache.emplace(opening, std::move(locals)).first;
  }
  *storage = it->second;
  return storage;
}

template <typename Visit>
bool CollisionChecker::Impl::ForEachSphere(const RobotState& state, bool prune, const Rules& arm,
                                           bool check_self,
                                           const std::vector<worldmodel::OrientedBox>* slow_body,
                                           Visit&& visit) const {
  // visit(centre, radius, link, world, self) returns true to stop; `world` / `self` say which
  // tests the sphere still needs (its group's bounding sphere may have proven it clear).
  if (!fast_spheres) {
    worldmodel::RobotCollisionParams p = params.robot;
    p.gripper_opening_m = state.gripper_opening_m;
    for (const auto& s : worldmodel::RightArmSpheres(state.torso_m, state.q, p)) {
      if (visit(s.centre, s.radius_m, s.link, true, check_self)) return true;
    }
    return false;
  }
  LinkFrames frames;
  if (fast_fk) {
    FastArmFrames(pan_at_zero_torso, state.torso_m, state.q, &frames);
  } else {
    const auto poses = worldmodel::RightArmForwardKinematics(state.torso_m, state.q);
    for (int i = 0; i < worldmodel::kArmLinkCount; ++i) {
      frames.R[i] = poses.X_base_link[i].linear();
      frames.p[i] = poses.X_base_link[i].translation();
    }
  }
  std::vector<Eigen::Vector3d> finger_storage;
  const std::vector<Eigen::Vector3d>* fingers = nullptr;
  if (state.gripper_opening_m != template_opening) {
    fingers = FingerLocals(state.gripper_opening_m, &finger_storage);
  }
  const double t = state.torso_m;
  for (const auto& g : groups) {
    const Eigen::Matrix3d& R = frames.R[g.frame];
    const Eigen::Vector3d& o = frames.p[g.frame];
    bool world = true, self = check_self;
    // The group's bounding sphere (it bounds the fingers at the template opening only).
    if (prune && (!fingers || g.frame != worldmodel::kWristRollLink) && g.end - g.begin > 1) {
      const Eigen::Vector3d c = R * g.centre + o;
      world = !ProvesClear(c, g.radius, arm);
      self = self && SphereSelf(c, g.radius, t, slow_body);
      if (!world && !self) continue;
    }
    std::size_t finger_index = 0;
    for (std::size_t k = g.begin; k < g.end; ++k) {
      const TemplateSphere& s = spheres[k];
      const Eigen::Vector3d* local = &s.local;
      if (s.link == worldmodel::kGripperFingerLink && fingers) {
        if (finger_index >= fingers->size()) break;
        local = &(*fingers)[finger_index++];
      }
      if (visit(R * *local + o, s.radius, s.link, world, self)) return true;
    }
  }
  return false;
}

// ---------------------------------------------------------------------------------------------
// Public interface.

CollisionChecker::CollisionChecker(const worldmodel::CollisionMap& map,
                                   CollisionCheckerParams params)
    : params_(params) {
  if (!(params_.torso_min_m <= params_.torso_max_m) || !std::isfinite(params_.torso_min_m) ||
      !std::isfinite(params_.torso_max_m) || !(params_.grid_margin_m >= 0) ||
      !std::isfinite(params_.grid_margin_m)) {
    throw std::invalid_argument(
        "CollisionChecker: torso_min_m <= torso_max_m (finite) and grid_margin_m >= 0 expected");
  }
  const auto t0 = std::chrono::steady_clock::now();
  impl_ = std::make_unique<Impl>();
  impl_->params = params_;
  impl_->BuildRobot();
  impl_->BuildWorld(map);
  auto& s = impl_->stats;
  s.cell_m = impl_->cell_m;
  s.grid_min_base = impl_->grid_box.lo.cast<double>() * impl_->cell_m;
  s.grid_max_base = (impl_->grid_box.lo + impl_->grid_box.size).cast<double>() * impl_->cell_m;
  s.grid_cells = impl_->grid_box.Count();
  s.bytes = impl_->grid.size() * kChannels + impl_->coarse.size() + impl_->coarse_hi.size() +
            (impl_->stereo_bits.box().Count() + impl_->laser_bits.box().Count()) / 8 +
            (impl_->stereo_sparse.cells.size() + impl_->laser_sparse.cells.size()) * 40;
  s.fast_kinematics = impl_->fast_fk;
  s.fast_spheres = impl_->fast_spheres;
  s.fast_body = impl_->fast_body;
  s.build_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

CollisionChecker::~CollisionChecker() = default;
CollisionChecker::CollisionChecker(CollisionChecker&&) noexcept = default;
CollisionChecker& CollisionChecker::operator=(CollisionChecker&&) noexcept = default;

CollisionCheckerStats CollisionChecker::stats() const { return impl_->stats; }

namespace {

void CheckState(const RobotState& state) {
  bool finite = std::isfinite(state.torso_m) && std::isfinite(state.gripper_opening_m);
  for (const double v : state.q) finite = finite && std::isfinite(v);
  if (!finite) {
    throw std::invalid_argument(
        "CollisionChecker: torso, joint values and gripper opening must be finite");
  }
}

void CheckSphereArgs(const Eigen::Vector3d& c, double r) {
  if (!c.allFinite() || !(r >= 0) || !std::isfinite(r)) {
    throw std::invalid_argument("CollisionChecker: a sphere needs a finite centre and radius >= 0");
  }
}

}  // namespace

bool CollisionChecker::InCollision(const RobotState& state, const CollisionQuery& query) const {
  CheckState(state);
  const Impl& m = *impl_;
  const std::string* held_id = state.held ? &state.held->id : nullptr;
  const Rules arm = m.ResolveRules(query.arm, held_id);
  std::vector<worldmodel::OrientedBox> slow_body_storage;
  const std::vector<worldmodel::OrientedBox>* slow_body = nullptr;
  if (query.check_self && !m.fast_body) {
    slow_body_storage = worldmodel::RobotBodyBoxes(state.torso_m, params_.robot);
    slow_body = &slow_body_storage;
  }
  const StopAtFirst stop;
  if (m.ForEachSphere(state, true, arm, query.check_self, slow_body,
                      [&](const Eigen::Vector3d& c, double r, int, bool world, bool self) {
                        return (world && m.SphereWorld(c, r, arm, stop)) ||
                               (self && m.SphereSelf(c, r, state.torso_m, slow_body));
                      })) {
    return true;
  }
  if (state.held) {
    const auto X_base_tool = m.ToolPose(state);
    const Shape shape = worldmodel::TransformShape(state.held->shape_tool, X_base_tool);
    const Rules held = m.ResolveRules(query.held, held_id);
    if (m.HeldWorld(shape, held, stop)) return true;
    if (query.check_self && m.HeldSelf(shape, state.torso_m, slow_body)) return true;
  }
  return false;
}

std::vector<CollisionContact> CollisionChecker::Contacts(const RobotState& state,
                                                         const CollisionQuery& query) const {
  CheckState(state);
  const Impl& m = *impl_;
  const std::string* held_id = state.held ? &state.held->id : nullptr;
  const Rules arm = m.ResolveRules(query.arm, held_id);
  std::vector<worldmodel::OrientedBox> slow_body_storage;
  const std::vector<worldmodel::OrientedBox>* slow_body = nullptr;
  if (query.check_self && !m.fast_body) {
    slow_body_storage = worldmodel::RobotBodyBoxes(state.torso_m, params_.robot);
    slow_body = &slow_body_storage;
  }
  std::vector<CollisionContact> out;
  const auto add = [&](CollisionContact c) {
    for (const auto& o : out) {
      if (o.part == c.part && o.link == c.link && o.self == c.self && o.hit.layer == c.hit.layer &&
          o.hit.object_id == c.hit.object_id) {
        return;
      }
    }
    out.push_back(std::move(c));
  };
  m.ForEachSphere(state, false, arm, query.check_self, slow_body,
                  [&](const Eigen::Vector3d& c, double r, int link, bool, bool) {
                    m.SphereWorld(c, r, arm, [&](const CollisionHit& h) {
                      add({CollisionContact::Part::kArm, link, false, h});
                      return false;
                    });
                    if (query.check_self && m.SphereSelf(c, r, state.torso_m, slow_body)) {
                      add({CollisionContact::Part::kArm, link, true,
                           CollisionHit{CollisionLayer::kKnownObjects, kRobotBodyId}});
                    }
                    return false;
                  });
  if (state.held) {
    const auto X_base_tool = m.ToolPose(state);
    const Shape shape = worldmodel::TransformShape(state.held->shape_tool, X_base_tool);
    const Rules held = m.ResolveRules(query.held, held_id);
    m.HeldWorld(shape, held, [&](const CollisionHit& h) {
      add({CollisionContact::Part::kHeldObject, -1, false, h});
      return false;
    });
    if (query.check_self && m.HeldSelf(shape, state.torso_m, slow_body)) {
      add({CollisionContact::Part::kHeldObject, -1, true,
           CollisionHit{CollisionLayer::kKnownObjects, kRobotBodyId}});
    }
  }
  return out;
}

bool CollisionChecker::SpheresInCollision(const std::vector<worldmodel::RobotSphere>& spheres,
                                          const CollisionExceptions& except) const {
  for (const auto& s : spheres) CheckSphereArgs(s.centre, s.radius_m);
  const Rules rules = impl_->ResolveRules(except, nullptr);
  for (const auto& s : spheres) {
    if (impl_->SphereWorld(s.centre, s.radius_m, rules, StopAtFirst{})) {
      return true;
    }
  }
  return false;
}

std::vector<CollisionHit> CollisionChecker::SphereContacts(
    const Eigen::Vector3d& centre, double radius_m, const CollisionExceptions& except) const {
  CheckSphereArgs(centre, radius_m);
  const Rules rules = impl_->ResolveRules(except, nullptr);
  std::vector<CollisionHit> out;
  impl_->SphereWorld(centre, radius_m, rules, [&](const CollisionHit& h) {
    for (const auto& o : out) {
      if (o.layer == h.layer && o.object_id == h.object_id) return false;
    }
    out.push_back(h);
    return false;
  });
  return out;
}

}  // namespace pickplace::planning::motion
