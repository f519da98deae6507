#include "worldmodel/collision_map.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <optional>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

#include <octomap/OcTree.h>

#include "worldmodel/overlap.h"

namespace pickplace::worldmodel {
namespace {

// Voxel indices packed into one key: 21 bits per axis, offset to be non-negative, which covers
// +-10 km at 1 cm.
constexpr std::int64_t kOffset = 1 << 20;

std::uint64_t Pack(std::int64_t x, std::int64_t y, std::int64_t z) {
  return (static_cast<std::uint64_t>(x + kOffset) << 42) |
         (static_cast<std::uint64_t>(y + kOffset) << 21) | static_cast<std::uint64_t>(z + kOffset);
}

Eigen::Vector3i Unpack(std::uint64_t k) {
  const std::int64_t mask = (1 << 21) - 1;
  return {static_cast<int>(((k >> 42) & mask) - kOffset),
          static_cast<int>(((k >> 21) & mask) - kOffset), static_cast<int>((k & mask) - kOffset)};
}

// Finite and within the packed range (a NaN fails every comparison).
inline bool InRange(const Eigen::Vector3d& p, double voxel) {
  const double limit = 0.9 * kOffset * voxel;
  return std::abs(p.x()) < limit && std::abs(p.y()) < limit && std::abs(p.z()) < limit;
}

// std::floor of a finite value well inside the int64 range, without a libm call.
inline std::int64_t FloorToInt(double q) {
  const auto i = static_cast<std::int64_t>(q);
  return q < static_cast<double>(i) ? i - 1 : i;
}

/// A sparse set of occupied cubes on a regular grid.
class VoxelSet {
 public:
  explicit VoxelSet(double voxel) : voxel_(voxel) {}
  double voxel() const { return voxel_; }
  std::int64_t Index(double c) const { return FloorToInt(c / voxel_); }
  void Insert(const Eigen::Vector3d& p) {
    keys_.insert(Pack(Index(p.x()), Index(p.y()), Index(p.z())));
  }
  void InsertKey(std::uint64_t key) { keys_.insert(key); }
  void Reserve(std::size_t n) { keys_.reserve(n); }
  bool ContainsCell(std::int64_t x, std::int64_t y, std::int64_t z) const {
    return keys_.count(Pack(x, y, z)) > 0;
  }
  bool ContainsPoint(const Eigen::Vector3d& p) const {
    return InRange(p, voxel_) && ContainsCell(Index(p.x()), Index(p.y()), Index(p.z()));
  }
  Eigen::Vector3d Centre(const Eigen::Vector3i& i) const {
    return (i.cast<double>().array() + 0.5).matrix() * voxel_;
  }
  std::size_t size() const { return keys_.size(); }
  const std::unordered_set<std::uint64_t>& keys() const { return keys_; }
  void clear() { keys_.clear(); }

  /// Calls f(centre) for every occupied cube whose index lies in the box [lo, hi] (inclusive
  /// corners in metres); stops early when f returns true, and returns whether it did.
  template <typename F>
  bool AnyIn(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, F&& f) const {
    if (keys_.empty() || !InRange(lo, voxel_) || !InRange(hi, voxel_)) return false;
    const std::int64_t x0 = Index(lo.x()), x1 = Index(hi.x());
    const std::int64_t y0 = Index(lo.y()), y1 = Index(hi.y());
    const std::int64_t z0 = Index(lo.z()), z1 = Index(hi.z());
    const double cells = double(x1 - x0 + 1) * double(y1 - y0 + 1) * double(z1 - z0 + 1);
    if (cells > static_cast<double>(keys_.size())) {
      // A large query region: scan the occupied cells instead of the region.
      for (const auto k : keys_) {
        const Eigen::Vector3i i = Unpack(k);
        if (i.x() >= x0 && i.x() <= x1 && i.y() >= y0 && i.y() <= y1 && i.z() >= z0 &&
            i.z() <= z1 && f(Centre(i))) {
          return true;
        }
      }
      return false;
    }
    for (std::int64_t x = x0; x <= x1; ++x) {
      for (std::int64_t y = y0; y <= y1; ++y) {
        for (std::int64_t z = z0; z <= z1; ++z) {
          if (ContainsCell(x, y, z) &&
              f(Centre(Eigen::Vector3i(static_cast<int>(x), static_cast<int>(y),
                                       static_cast<int>(z))))) {
            return true;
          }
        }
      }
    }
    return false;
  }

 private:
  double voxel_;
  std::unordered_set<std::uint64_t> keys_;
};

// The box of grid indices that a set of points occupies, for dense per-cell bookkeeping where it
// is small enough (a hash lookup per point costs several times a dense one).
class IndexBox {
 public:
  /// Over the points for which `use` is true, on a grid of `cell` metres.
  template <typename Use>
  IndexBox(const Eigen::Vector3d* p, std::size_t count, double cell, Use&& use) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    for (std::size_t n = 0; n < count; ++n) {
      if (!use(p[n])) continue;
      lo = lo.cwiseMin(p[n]);
      hi = hi.cwiseMax(p[n]);
    }
    if (!(lo.array() <= hi.array()).all()) return;
    for (int d = 0; d < 3; ++d) {
      // One cell of slack on each side: a point's own index may round to a neighbour of the
      // bounds' index.
      lo_[d] = static_cast<std::int64_t>(std::floor(lo[d] / cell)) - 1;
      dims_[d] = static_cast<std::int64_t>(std::floor(hi[d] / cell)) + 2 - lo_[d];
    }
    empty_ = false;
  }
  bool empty() const { return empty_; }
  double cells() const { return double(dims_[0]) * double(dims_[1]) * double(dims_[2]); }
  /// The dense index of a cell inside the box, or -1 outside it.
  std::int64_t Of(std::int64_t x, std::int64_t y, std::int64_t z) const {
    x -= lo_[0];
    y -= lo_[1];
    z -= lo_[2];
    if (x < 0 || y < 0 || z < 0 || x >= dims_[0] || y >= dims_[1] || z >= dims_[2]) return -1;
    return (x * dims_[1] + y) * dims_[2] + z;
  }

 private:
  bool empty_ = true;
  std::int64_t lo_[3] = {0, 0, 0};
  std::int64_t dims_[3] = {0, 0, 0};
};

// The returns of one sweep binned by their direction from the sweep's origin (azimuth and
// elevation bins of `bin_rad`), so that the rays through a cell can be found: the free-space
// evidence of an OctoMap built with ray casting, for the few cells that need it.
class RayImage {
 public:
  template <typename Use>
  RayImage(const std::vector<Eigen::Vector3d>& p, const Eigen::Vector3d& origin, double bin_rad,
           Use&& use)
      : origin_(origin), bin_(bin_rad) {
    n_az_ = static_cast<int>(std::ceil(2.0 * M_PI / bin_rad));
    n_el_ = static_cast<int>(std::ceil(M_PI / bin_rad));
    std::vector<std::uint32_t> bin_of;
    std::vector<Ray> rays;
    bin_of.reserve(p.size());
    rays.reserve(p.size());
    for (const auto& q : p) {
      if (!use(q)) continue;
      const Eigen::Vector3d v = q - origin;
      const double r = v.norm();
      if (!(r > 1e-6)) continue;
      const Eigen::Vector3d u = v / r;
      rays.push_back({u, u.cwiseInverse(), r});
      bin_of.push_back(static_cast<std::uint32_t>(
          Bin(AzBin(std::atan2(u.y(), u.x())), ElBin(std::asin(std::clamp(u.z(), -1.0, 1.0))))));
    }
    // Counting sort by bin: the rays of bin b are rays_[start_[b] .. start_[b + 1]).
    start_.assign(static_cast<std::size_t>(n_az_) * n_el_ + 1, 0);
    for (const auto b : bin_of) ++start_[b + 1];
    for (std::size_t b = 1; b < start_.size(); ++b) start_[b] += start_[b - 1];
    rays_.resize(rays.size());
    std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < rays.size(); ++i) rays_[fill[bin_of[i]]++] = rays[i];
  }

  /// Over the rays through the cube of half edge `h` at `c`: `hits` end inside it, `through`
  /// end more than `margin` beyond where they leave it.
  void Count(const Eigen::Vector3d& c, double h, double margin, int* hits, int* through) const {
    *hits = *through = 0;
    const Eigen::Vector3d v = c - origin_;
    const double d = v.norm();
    const double reach = h * std::sqrt(3.0);
    const double reach2 = 3.0 * h * h * (1.0 + 1e-6);
    if (d <= 2.0 * reach) return;  // too near the origin for bins to bound it
    const double alpha = std::asin(reach / d);
    const double el = std::asin(std::clamp(v.z() / d, -1.0, 1.0));
    const double az = std::atan2(v.y(), v.x());
    const int e0 = ElBin(el - alpha), e1 = ElBin(el + alpha);
    const double cos_el = std::cos(std::min(std::abs(el) + alpha, 0.5 * M_PI));
    const double half_az = cos_el > 1e-3 ? alpha / cos_el : M_PI;
    const int span =
        half_az >= M_PI ? n_az_ : static_cast<int>(std::ceil(2.0 * half_az / bin_)) + 1;
    const int a0 = span >= n_az_ ? 0 : AzBin(az - half_az);
    const Eigen::Vector3d lo = c - Eigen::Vector3d::Constant(h) - origin_;
    const Eigen::Vector3d hi = c + Eigen::Vector3d::Constant(h) - origin_;
    for (int e = e0; e <= e1; ++e) {
      for (int k = 0; k < std::min(span, n_az_); ++k) {
        const int b = Bin((a0 + k) % n_az_, e);
        for (std::uint32_t n = start_[b]; n < start_[b + 1]; ++n) {
          const Ray& ray = rays_[n];
          // Most rays of the window miss the cube's bounding sphere: a cheap test first.
          const double along = v.dot(ray.u);
          if (v.squaredNorm() - along * along > reach2) continue;
          double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
          bool meets = true;
          for (int axis = 0; axis < 3 && meets; ++axis) {
            const double u = ray.u[axis];
            if (std::abs(u) < 1e-12) {
              meets = lo[axis] <= 0.0 && 0.0 <= hi[axis];
              continue;
            }
            const double inv = ray.inv_u[axis];
            double ta = lo[axis] * inv, tb = hi[axis] * inv;
            if (ta > tb) std::swap(ta, tb);
            t0 = std::max(t0, ta);
            t1 = std::min(t1, tb);
            meets = t0 <= t1;
          }
          if (!meets) continue;
          if (ray.r >= t0 && ray.r <= t1) {
            ++*hits;
          } else if (ray.r > t1 + margin) {
            ++*through;
          }
        }
      }
    }
  }

 private:
  struct Ray {
    Eigen::Vector3d u, inv_u;  // direction (unit) and its inverse (infinite where 0)
    double r;                  // range
  };
  int AzBin(double az) const {
    int b = static_cast<int>(std::floor((az + M_PI) / bin_));
    b %= n_az_;
    return b < 0 ? b + n_az_ : b;
  }
  int ElBin(double el) const {
    return std::clamp(static_cast<int>(std::floor((el + 0.5 * M_PI) / bin_)), 0, n_el_ - 1);
  }
  int Bin(int a, int e) const { return e * n_az_ + a; }

  Eigen::Vector3d origin_;
  double bin_;
  int n_az_ = 1, n_el_ = 1;
  std::vector<Ray> rays_;  // sorted by bin
  std::vector<std::uint32_t> start_;
};

// Dense bookkeeping is used up to this many cells (one byte each for the stereo layer).
constexpr double kMaxDenseCells = 16.0 * (1 << 20);

// Axis-aligned bounds of each known object grown by a margin: a cheap first test before the
// signed distance.
std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> GrownBounds(
    const std::vector<KnownObject>& known, double margin) {
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> bounds;
  for (const auto& k : known) {
    const OrientedBox b = BoundingBox(k.shape);
    const Eigen::Vector3d e =
        b.pose().linear().cwiseAbs() * b.half_extents() + Eigen::Vector3d::Constant(margin);
    bounds.emplace_back(b.center() - e, b.center() + e);
  }
  return bounds;
}

/// A dense bit grid over the bounding box of a voxel set's cells, for the many neighbourhood
/// queries of the laser layer (a hash lookup per neighbour cell costs ten times more).
class DenseVoxelBits {
 public:
  explicit DenseVoxelBits(const VoxelSet& set) : voxel_(set.voxel()) {
    if (set.size() == 0) return;
    lo_ = Eigen::Vector3i::Constant(std::numeric_limits<int>::max());
    Eigen::Vector3i hi = Eigen::Vector3i::Constant(std::numeric_limits<int>::min());
    for (const auto k : set.keys()) {
      const Eigen::Vector3i i = Unpack(k);
      lo_ = lo_.cwiseMin(i);
      hi = hi.cwiseMax(i);
    }
    dims_ = hi - lo_ + Eigen::Vector3i::Ones();
    bits_.assign((static_cast<std::size_t>(dims_.x()) * dims_.y() * dims_.z() + 63) / 64, 0);
    for (const auto k : set.keys()) {
      const std::size_t b = Bit(Unpack(k) - lo_);
      bits_[b / 64] |= std::uint64_t{1} << (b % 64);
    }
  }

  /// True when a cell's centre lies within `reach` of c in every axis (the max-norm).
  bool AnyWithin(const Eigen::Vector3d& c, double reach) const {
    if (bits_.empty()) return false;
    Eigen::Vector3i a, b;
    for (int d = 0; d < 3; ++d) {
      a[d] = std::max(lo_[d], static_cast<int>(FloorToInt((c[d] - reach) / voxel_)));
      b[d] = std::min(lo_[d] + dims_[d] - 1, static_cast<int>(FloorToInt((c[d] + reach) / voxel_)));
      if (a[d] > b[d]) return false;
    }
    for (int x = a.x(); x <= b.x(); ++x) {
      for (int y = a.y(); y <= b.y(); ++y) {
        // The cells along z are consecutive bits: skip the run when none is set.
        const std::size_t first = Bit(Eigen::Vector3i(x, y, a.z()) - lo_);
        const std::size_t last = first + static_cast<std::size_t>(b.z() - a.z());
        if (!AnyBit(first, last)) continue;
        for (int z = a.z(); z <= b.z(); ++z) {
          const Eigen::Vector3i i(x, y, z);
          const std::size_t bit = first + static_cast<std::size_t>(z - a.z());
          if (!((bits_[bit / 64] >> (bit % 64)) & 1)) continue;
          const Eigen::Vector3d centre = (i.cast<double>().array() + 0.5).matrix() * voxel_;
          if (((centre - c).cwiseAbs().array() <= reach).all()) return true;
        }
      }
    }
    return false;
  }

 private:
  // Whether any bit in [first, last] is set.
  bool AnyBit(std::size_t first, std::size_t last) const {
    for (std::size_t w = first / 64; w <= last / 64; ++w) {
      std::uint64_t word = bits_[w];
      if (w == first / 64) word &= ~std::uint64_t{0} << (first % 64);
      if (w == last / 64 && last % 64 != 63) word &= (std::uint64_t{1} << (last % 64 + 1)) - 1;
      if (word) return true;
    }
    return false;
  }
  std::size_t Bit(const Eigen::Vector3i& r) const {
    return (static_cast<std::size_t>(r.x()) * dims_.y() + r.y()) * dims_.z() + r.z();
  }
  double voxel_;
  Eigen::Vector3i lo_ = Eigen::Vector3i::Zero();
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<std::uint64_t> bits_;
};

double PointCubeDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& centre, double half) {
  return ((p - centre).cwiseAbs().array() - half).max(0.0).matrix().norm();
}

OrientedBox Cube(const Eigen::Vector3d& centre, double edge) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = centre;
  return OrientedBox(X, Eigen::Vector3d::Constant(0.5 * edge));
}

}  // namespace

const char* CollisionLayerName(CollisionLayer layer) {
  switch (layer) {
    case CollisionLayer::kKnownObjects:
      return "known objects";
    case CollisionLayer::kStereoPoints:
      return "stereo points";
    case CollisionLayer::kLaserPoints:
      return "laser points";
  }
  return "unknown";
}

struct CollisionMap::Impl {
  explicit Impl(const CollisionMapParams& p)
      : stereo(p.stereo_voxel_m), laser(p.laser_resolution_m), octree(p.laser_resolution_m) {}
  VoxelSet stereo;
  VoxelSet laser;  // the occupied laser cells, for constant-time lookups
  // The OctoMap of layer 3 is only an export format (queries use `laser`): its leaves are kept as
  // keys and the tree is built when it is first written, which saves inserting every cell and
  // updating the inner nodes on each update (about 7 % of a perception update).
  std::vector<octomap::OcTreeKey> laser_keys;
  bool octree_built = true;
  octomap::OcTree octree;

  void BuildOctree() {
    if (octree_built) return;
    octree.clear();
    for (const auto& key : laser_keys) {
      octree.setNodeValue(key, octree.getClampingThresMaxLog(), /*lazy_eval=*/true);
    }
    octree.updateInnerOccupancy();
    octree.prune();
    octree_built = true;
  }
};

CollisionMap::CollisionMap(CollisionMapParams params) : params_(params) {
  if (!(params_.stereo_voxel_m > 0) || !(params_.laser_resolution_m > 0) ||
      !(params_.known_object_margin_m >= 0) || !(params_.laser_known_margin_m >= 0) ||
      !(params_.laser_max_range_m > 0) || params_.laser_free_min_rays < 0 ||
      !(params_.laser_free_ratio >= 0) || !(params_.laser_free_margin_m >= 0) ||
      !(params_.laser_free_max_range_m >= 0)) {
    throw std::invalid_argument(
        "collision map: voxel sizes and laser range must be positive, the margins, the free-space "
        "rays and ratio non-negative");
  }
  impl_ = std::make_unique<Impl>(params_);
}

CollisionMap::~CollisionMap() = default;
CollisionMap::CollisionMap(CollisionMap&&) noexcept = default;
CollisionMap& CollisionMap::operator=(CollisionMap&&) noexcept = default;

void CollisionMap::SetKnownObjects(std::vector<KnownObject> objects) {
  known_ = std::move(objects);
}

const KnownObject* CollisionMap::FindKnownObject(const std::string& id) const {
  for (const auto& k : known_) {
    if (k.id == id) return &k;
  }
  return nullptr;
}

void CollisionMap::SetStereoPoints(const std::vector<Eigen::Vector3d>& p_base) {
  SetStereoPoints(p_base.data(), p_base.size());
}

void CollisionMap::SetStereoPoints(const Eigen::Vector3d* p_base, std::size_t count) {
  VoxelSet& stereo = impl_->stereo;
  stereo.clear();
  const double margin = params_.known_object_margin_m;
  const double voxel = params_.stereo_voxel_m;
  // Every point of a voxel lies within half its diagonal of the centre, and signed distances
  // are 1-Lipschitz: a voxel whose centre is farther than margin + half diagonal from every known
  // object holds no point of one, and a voxel whose centre is nearer than margin - half diagonal
  // to one holds nothing else. Only the voxels in between test their points one by one, and a
  // voxel is inserted (and its other points skipped) at its first point of no object. The
  // allowance covers rounding in the index and the distances.
  const double half_diagonal = 0.5 * std::sqrt(3.0) * voxel + 1e-9;
  const auto point_bounds = GrownBounds(known_, margin);
  const auto voxel_bounds = GrownBounds(known_, margin + half_diagonal);
  const auto inside = [](const std::pair<Eigen::Vector3d, Eigen::Vector3d>& b,
                         const Eigen::Vector3d& p) {
    return (p.array() >= b.first.array()).all() && (p.array() <= b.second.array()).all();
  };
  const auto point_known = [&](const Eigen::Vector3d& p) {
    for (std::size_t i = 0; i < known_.size(); ++i) {
      if (inside(point_bounds[i], p) && SignedDistance(known_[i].shape, p) <= margin) return true;
    }
    return false;
  };
  enum State : std::uint8_t { kFree, kKnown, kMixed, kInserted };
  const auto classify = [&](const Eigen::Vector3d& centre) -> std::uint8_t {
    std::uint8_t state = kFree;
    for (std::size_t i = 0; i < known_.size(); ++i) {
      if (!inside(voxel_bounds[i], centre)) continue;
      const double d = SignedDistance(known_[i].shape, centre);
      if (d + half_diagonal <= margin) return kKnown;
      if (d - half_diagonal <= margin) state = kMixed;
    }
    return state;
  };
  // Per voxel state: a dense array over the points' box when it is small enough, else a hash map.
  const IndexBox box(p_base, count, voxel,
                     [&](const Eigen::Vector3d& p) { return InRange(p, voxel); });
  const bool dense = !box.empty() && box.cells() <= kMaxDenseCells;
  constexpr std::uint8_t kUnseen = 0xff;
  std::vector<std::uint8_t> dense_state(dense ? static_cast<std::size_t>(box.cells()) : 0, kUnseen);
  std::unordered_map<std::uint64_t, std::uint8_t> sparse_state;
  // A stereo frame has about ten points per occupied voxel.
  stereo.Reserve(count / 8);
  // Neighbouring points of an organized cloud mostly share a voxel: remember the last one.
  std::uint64_t last_key = 0;
  std::uint8_t* last = nullptr;
  for (std::size_t n = 0; n < count; ++n) {
    const Eigen::Vector3d& p = p_base[n];
    if (!InRange(p, voxel)) continue;
    const std::int64_t ix = stereo.Index(p.x()), iy = stereo.Index(p.y()), iz = stereo.Index(p.z());
    const std::uint64_t key = Pack(ix, iy, iz);
    if (!last || key != last_key) {
      std::int64_t at = dense ? box.Of(ix, iy, iz) : -1;
      last = at >= 0 ? &dense_state[static_cast<std::size_t>(at)]
                     : &sparse_state.try_emplace(key, kUnseen).first->second;
      if (*last == kUnseen) {
        *last = classify(stereo.Centre(
            Eigen::Vector3i(static_cast<int>(ix), static_cast<int>(iy), static_cast<int>(iz))));
      }
      last_key = key;
    }
    std::uint8_t& state = *last;
    if (state == kKnown || state == kInserted) continue;
    if (state == kMixed && point_known(p)) continue;
    stereo.InsertKey(key);
    state = kInserted;
  }
}

void CollisionMap::SetLaserPoints(const std::vector<Eigen::Vector3d>& p_base,
                                  const Eigen::Vector3d& sensor_origin_base) {
  if (!sensor_origin_base.allFinite()) {
    throw std::invalid_argument("collision map: the laser origin is not finite");
  }
  auto& tree = impl_->octree;
  tree.clear();
  impl_->laser.clear();
  impl_->laser_keys.clear();
  impl_->octree_built = false;
  // Each update rebuilds layer 3 from one sweep, so the returns are inserted as occupied cells
  // without carving free space along their rays: carving only matters for a map that persists
  // across sweeps, and it costs about 100 ms per sweep here. A sweep has about ten returns per
  // cell, so the cells are found first and each is tested once.
  const double range2 = params_.laser_max_range_m * params_.laser_max_range_m;
  std::vector<octomap::OcTreeKey> cells;
  const auto use = [&](const Eigen::Vector3d& p) {
    return InRange(p, params_.laser_resolution_m) &&
           (p - sensor_origin_base).squaredNorm() <= range2;
  };
  // Cells seen: a dense bit per cell of the points' box when it is small enough, else a hash set.
  // OctoMap keys are the cell index plus a constant (2^15), so the box is in those units.
  const double res = params_.laser_resolution_m;
  const IndexBox box(p_base.data(), p_base.size(), res, use);
  const bool dense = !box.empty() && box.cells() <= 8 * kMaxDenseCells;
  std::vector<std::uint64_t> seen_bits(dense ? static_cast<std::size_t>(box.cells()) / 64 + 1 : 0);
  std::unordered_set<std::uint64_t> seen;
  for (const auto& p : p_base) {
    if (!use(p)) continue;
    octomap::OcTreeKey key;
    if (!tree.coordToKeyChecked(p.x(), p.y(), p.z(), key)) continue;
    const std::int64_t at = dense
                                ? box.Of(std::int64_t{key[0]} - 32768, std::int64_t{key[1]} - 32768,
                                         std::int64_t{key[2]} - 32768)
                                : -1;
    bool fresh;
    if (at >= 0) {
      std::uint64_t& word = seen_bits[static_cast<std::size_t>(at) / 64];
      const std::uint64_t bit = std::uint64_t{1} << (at % 64);
      fresh = !(word & bit);
      word |= bit;
    } else {
      const std::uint64_t packed =
          (std::uint64_t{key[0]} << 32) | (std::uint64_t{key[1]} << 16) | std::uint64_t{key[2]};
      fresh = seen.insert(packed).second;
    }
    if (fresh) cells.push_back(key);
  }

  impl_->laser.Reserve(cells.size());
  const double half = 0.5 * params_.laser_resolution_m;
  // The stereo layer covers a cell when a stereo voxel lies in it or touches it: the two sensors
  // disagree by about a centimetre, and OctoMap bins in float, so a surface both see may fall into
  // neighbouring cells of the two grids. Touching counts: the two grids' centres are often exactly
  // `reach` apart, so the comparison gets a rounding allowance.
  const double reach = half + params_.stereo_voxel_m + 1e-9;
  const DenseVoxelBits stereo_bits(impl_->stereo);
  const auto bounds = GrownBounds(known_, params_.laser_known_margin_m);
  // Rays are binned at a quarter of a cell's angle at 1 m: a cell's window is then a few bins.
  std::optional<RayImage> rays;
  const double free_range2 = params_.laser_free_max_range_m * params_.laser_free_max_range_m;
  for (const auto& key : cells) {
    const Eigen::Vector3d c(tree.keyToCoord(key[0]), tree.keyToCoord(key[1]),
                            tree.keyToCoord(key[2]));
    bool covered = stereo_bits.AnyWithin(c, reach);
    for (std::size_t k = 0; !covered && k < known_.size(); ++k) {
      const auto& [lo, hi] = bounds[k];
      if ((c.array() < lo.array()).any() || (c.array() > hi.array()).any()) continue;
      covered = SignedDistance(known_[k].shape, c) <= params_.laser_known_margin_m;
    }
    if (!covered && params_.laser_free_min_rays > 0 &&
        (c - sensor_origin_base).squaredNorm() <= free_range2) {
      if (!rays) rays.emplace(p_base, sensor_origin_base, 0.5 * res, use);
      int hits = 0, through = 0;
      rays->Count(c, half, params_.laser_free_margin_m, &hits, &through);
      covered =
          through >= params_.laser_free_min_rays && through >= params_.laser_free_ratio * hits;
    }
    if (!covered) {
      impl_->laser.Insert(c);
      impl_->laser_keys.push_back(key);
    }
  }
}

std::size_t CollisionMap::stereo_voxel_count() const { return impl_->stereo.size(); }
std::size_t CollisionMap::laser_cell_count() const { return impl_->laser.size(); }

std::vector<Eigen::Vector3d> CollisionMap::StereoVoxelCentres() const {
  std::vector<Eigen::Vector3d> out;
  for (const auto k : impl_->stereo.keys()) out.push_back(impl_->stereo.Centre(Unpack(k)));
  return out;
}

std::vector<Eigen::Vector3d> CollisionMap::LaserCellCentres() const {
  std::vector<Eigen::Vector3d> out;
  for (const auto k : impl_->laser.keys()) out.push_back(impl_->laser.Centre(Unpack(k)));
  return out;
}

namespace {

// True when a layer-2/3 cell is excused by the support-surface rule.
bool NearSupport(const std::vector<KnownObject>& known, const CollisionExceptions& except,
                 const Eigen::Vector3d& cell_centre) {
  for (const auto* id : {&except.support_surface, &except.noise_surface}) {
    if (!*id) continue;
    for (const auto& k : known) {
      if (k.id == **id && SignedDistance(k.shape, cell_centre) <= except.support_band_m)
        return true;
    }
  }
  return false;
}

bool Ignored(const KnownObject& k, const CollisionExceptions& except) {
  return except.ignore_objects.count(k.id) > 0 ||
         (except.support_surface && *except.support_surface == k.id);
}

}  // namespace

std::optional<CollisionHit> CollisionMap::CheckPoint(const Eigen::Vector3d& p,
                                                     const CollisionExceptions& except) const {
  if (!p.allFinite()) throw std::invalid_argument("collision map: query point is not finite");
  for (const auto& k : known_) {
    if (!Ignored(k, except) && Contains(k.shape, p)) {
      return CollisionHit{CollisionLayer::kKnownObjects, k.id};
    }
  }
  const auto cell_hit = [&](const VoxelSet& set) {
    if (!set.ContainsPoint(p)) return false;
    const Eigen::Vector3i i(static_cast<int>(set.Index(p.x())), static_cast<int>(set.Index(p.y())),
                            static_cast<int>(set.Index(p.z())));
    return !NearSupport(known_, except, set.Centre(i));
  };
  if (!except.ignore_stereo_points && cell_hit(impl_->stereo)) {
    return CollisionHit{CollisionLayer::kStereoPoints, ""};
  }
  if (!except.ignore_laser_points && cell_hit(impl_->laser)) {
    return CollisionHit{CollisionLayer::kLaserPoints, ""};
  }
  return std::nullopt;
}

std::optional<CollisionHit> CollisionMap::CheckSphere(const Eigen::Vector3d& c, double r,
                                                      const CollisionExceptions& except) const {
  if (!c.allFinite() || !(r >= 0)) {
    throw std::invalid_argument("collision map: sphere needs a finite centre and radius >= 0");
  }
  for (const auto& k : known_) {
    if (!Ignored(k, except) && SignedDistance(k.shape, c) <= r) {
      return CollisionHit{CollisionLayer::kKnownObjects, k.id};
    }
  }
  const auto any = [&](const VoxelSet& set) {
    const double half = 0.5 * set.voxel();
    const Eigen::Vector3d reach = Eigen::Vector3d::Constant(r);
    return set.AnyIn(c - reach, c + reach, [&](const Eigen::Vector3d& v) {
      return PointCubeDistance(c, v, half) <= r && !NearSupport(known_, except, v);
    });
  };
  if (!except.ignore_stereo_points && any(impl_->stereo)) {
    return CollisionHit{CollisionLayer::kStereoPoints, ""};
  }
  if (!except.ignore_laser_points && any(impl_->laser)) {
    return CollisionHit{CollisionLayer::kLaserPoints, ""};
  }
  return std::nullopt;
}

std::optional<CollisionHit> CollisionMap::CheckBox(const OrientedBox& box,
                                                   const CollisionExceptions& except) const {
  for (const auto& k : known_) {
    if (!Ignored(k, except) && Overlaps(Shape(box), k.shape)) {
      return CollisionHit{CollisionLayer::kKnownObjects, k.id};
    }
  }
  // Axis-aligned bounds of the box.
  const Eigen::Vector3d extent = box.pose().linear().cwiseAbs() * box.half_extents();
  const auto any = [&](const VoxelSet& set) {
    return set.AnyIn(box.center() - extent, box.center() + extent, [&](const Eigen::Vector3d& v) {
      return Overlaps(box, Cube(v, set.voxel())) && !NearSupport(known_, except, v);
    });
  };
  if (!except.ignore_stereo_points && any(impl_->stereo)) {
    return CollisionHit{CollisionLayer::kStereoPoints, ""};
  }
  if (!except.ignore_laser_points && any(impl_->laser)) {
    return CollisionHit{CollisionLayer::kLaserPoints, ""};
  }
  return std::nullopt;
}

std::vector<std::string> CollisionMap::OverlappingObjects(const Shape& shape,
                                                          double tolerance_m) const {
  std::vector<std::string> ids;
  for (const auto& k : known_) {
    if (Overlaps(shape, k.shape, tolerance_m)) ids.push_back(k.id);
  }
  return ids;
}

void CollisionMap::WriteLaserOctree(const std::string& path) const {
  // Open the stream here: OctoMap's path overload prints its own error line on failure. Debian's
  // liboctomap is built with its debug messages on ("Writing N nodes ... done." on stderr), which
  // would break our one-line error and quiet modes, so stderr is muted while it writes.
  std::ofstream out(path, std::ios::binary);
  bool ok = static_cast<bool>(out);
  if (ok) {
    std::fflush(stderr);
    const int saved = ::dup(STDERR_FILENO);
    const int null = ::open("/dev/null", O_WRONLY);
    if (saved >= 0 && null >= 0) ::dup2(null, STDERR_FILENO);
    impl_->BuildOctree();
    ok = impl_->octree.writeBinaryConst(out) && out.flush();
    std::fflush(stderr);
    if (saved >= 0) {
      ::dup2(saved, STDERR_FILENO);
      ::close(saved);
    }
    if (null >= 0) ::close(null);
  }
  if (!ok) {
    throw std::runtime_error(path + ": cannot write OctoMap file");
  }
}

std::vector<CollisionMap::DumpPoint> CollisionMap::DumpPoints(double spacing_m) const {
  std::vector<DumpPoint> out;
  for (const auto& k : known_) {
    for (const auto& p : SampleShapeSurface(k.shape, spacing_m)) {
      out.push_back({p, CollisionLayer::kKnownObjects});
    }
  }
  for (const auto& p : StereoVoxelCentres()) out.push_back({p, CollisionLayer::kStereoPoints});
  for (const auto& p : LaserCellCentres()) out.push_back({p, CollisionLayer::kLaserPoints});
  return out;
}

std::vector<Eigen::Vector3d> SampleShapeSurface(const Shape& shape, double spacing_m) {
  if (!(spacing_m > 0)) throw std::invalid_argument("SampleShapeSurface: spacing must be positive");
  std::vector<Eigen::Vector3d> out;
  if (const auto* box = std::get_if<OrientedBox>(&shape)) {
    const Eigen::Vector3d h = box->half_extents();
    for (int axis = 0; axis < 3; ++axis) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const int nu = std::max(1, static_cast<int>(std::ceil(2 * h[u] / spacing_m)));
      const int nv = std::max(1, static_cast<int>(std::ceil(2 * h[v] / spacing_m)));
      for (double side : {-1.0, 1.0}) {
        for (int i = 0; i <= nu; ++i) {
          for (int j = 0; j <= nv; ++j) {
            Eigen::Vector3d p;
            p[axis] = side * h[axis];
            p[u] = -h[u] + 2 * h[u] * i / nu;
            p[v] = -h[v] + 2 * h[v] * j / nv;
            out.push_back(box->pose() * p);
          }
        }
      }
    }
    return out;
  }
  const auto& cyl = std::get<Cylinder>(shape);
  const double r = cyl.radius(), hh = 0.5 * cyl.height();
  const int around = std::max(6, static_cast<int>(std::ceil(2 * M_PI * r / spacing_m)));
  const int along = std::max(1, static_cast<int>(std::ceil(2 * hh / spacing_m)));
  for (int i = 0; i < around; ++i) {
    const double a = 2 * M_PI * i / around;
    for (int j = 0; j <= along; ++j) {
      out.push_back(cyl.pose() *
                    Eigen::Vector3d(r * std::cos(a), r * std::sin(a), -hh + 2 * hh * j / along));
    }
  }
  const int rings = std::max(1, static_cast<int>(std::ceil(r / spacing_m)));
  for (double z : {-hh, hh}) {
    out.push_back(cyl.pose() * Eigen::Vector3d(0, 0, z));
    for (int k = 1; k <= rings; ++k) {
      const double rk = r * k / rings;
      const int n = std::max(6, static_cast<int>(std::ceil(2 * M_PI * rk / spacing_m)));
      for (int i = 0; i < n; ++i) {
        const double a = 2 * M_PI * i / n;
        out.push_back(cyl.pose() * Eigen::Vector3d(rk * std::cos(a), rk * std::sin(a), z));
      }
    }
  }
  return out;
}

}  // namespace pickplace::worldmodel
