#pragma once

// The collision checker's internals, shared by its sources and included by them alone (not part
// of the library's interface): collision_world_layers.cc builds the map's layers (distance grids,
// occupancy bits, sparse cells) and resolves a query's exceptions against them;
// collision_robot_model.cc builds the arm's sphere model and kinematics and the body boxes, and
// tests spheres and the held object against the body; collision_checker.cc answers the queries.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <mutex>
#include <string>
#include <type_traits>
#include <unordered_set>
#include <vector>

#include "planning/motion/collision_checker.h"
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

// The checker's sources name these unqualified.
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

namespace internal {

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

inline std::uint64_t Pack(const Eigen::Vector3i& c) {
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

/// Radius of the shape's bounding sphere about its pose's origin.
inline double BoundingRadius(const Shape& s) {
  if (const auto* b = std::get_if<worldmodel::OrientedBox>(&s)) return b->half_extents().norm();
  const auto& c = std::get<worldmodel::Cylinder>(s);
  return std::hypot(c.radius(), 0.5 * c.height());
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

/// The link frames at torso `torso_m` and joints `q` (pan_at_zero_torso: r_shoulder_pan_joint's
/// origin at torso 0, base_link).
void FastArmFrames(const Eigen::Vector3d& pan_at_zero_torso, double torso_m,
                   const worldmodel::ArmJoints& q, LinkFrames* f);

}  // namespace internal

using internal::BodyBox;
using internal::BoundingRadius;
using internal::CertainHit;
using internal::Channel;
using internal::FastArmFrames;
using internal::FloorDiv;
using internal::Free;
using internal::FreeSq;
using internal::IgnoreMask;
using internal::kAnswerOnly;
using internal::kChannels;
using internal::kFixed;
using internal::kLaser;
using internal::kMovable;
using internal::Known;
using internal::kStereo;
using internal::LinkFrames;
using internal::Rules;
using internal::SparseLayer;
using internal::SphereGroup;
using internal::StopAtFirst;
using internal::TemplateSphere;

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

}  // namespace pickplace::planning::motion
