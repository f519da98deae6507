#include "planning/motion/distance_grid.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace pickplace::planning::motion::internal {

std::uint8_t QuantiseDown(double d_m) {
  // The 1e-7 m guard keeps a distance computed with rounding error on the low side of its true
  // value before it is rounded down to whole millimetres.
  const double q = std::floor((d_m - 1e-7) / kQuantumM);
  if (!(q > 0)) return 0;
  if (q >= kSaturated) return kSaturated;
  return static_cast<std::uint8_t>(q);
}

double PointCellDistance(const Eigen::Vector3d& p, const Eigen::Vector3i& c, double cell_m) {
  const Eigen::Vector3d lo = c.cast<double>() * cell_m;
  const Eigen::Vector3d hi = lo + Eigen::Vector3d::Constant(cell_m);
  return (lo - p).cwiseMax(p - hi).cwiseMax(0.0).norm();
}

OccupancyBits::OccupancyBits(double cell_m, const CellBox& box) : cell_m_(cell_m), box_(box) {
  if (!(cell_m > 0) || (box.size.array() <= 0).any()) {
    throw std::invalid_argument("OccupancyBits: the cell edge and box size must be positive");
  }
  words_per_row_ = (box.size.x() + 63) / 64;
  words_.assign(static_cast<std::size_t>(words_per_row_) * box.size.y() * box.size.z(), 0);
}

bool OccupancyBits::Set(const Eigen::Vector3i& c) {
  if (!box_.Contains(c)) return false;
  const int b = c.x() - box_.lo.x();
  auto* row = const_cast<std::uint64_t*>(Row(c.y(), c.z()));
  row[b >> 6] |= std::uint64_t{1} << (b & 63);
  return true;
}

bool OccupancyBits::Test(const Eigen::Vector3i& c) const {
  if (!box_.Contains(c)) return false;
  const int b = c.x() - box_.lo.x();
  return (Row(c.y(), c.z())[b >> 6] >> (b & 63)) & 1;
}

bool OccupancyBits::RowEmpty(int y, int z) const {
  const std::uint64_t* row = Row(y, z);
  for (int w = 0; w < words_per_row_; ++w) {
    if (row[w]) return false;
  }
  return true;
}

bool OccupancyBits::SphereInside(const Eigen::Vector3d& p, double r_m) const {
  const double r = r_m + kEpsM;
  return box_.ContainsRange(CellOf(p - Eigen::Vector3d::Constant(r), cell_m_),
                            CellOf(p + Eigen::Vector3d::Constant(r), cell_m_));
}

namespace {

// One row of the transform in doubled coordinates: source j is a parabola (Y - 2j)^2 + g[j]
// (quarter cells squared), evaluated at the cell's two faces Y = 2x -+ 1; the cell itself
// contributes g[x] (distance 0 along this axis). `g` holds kFar for "no source"; values above
// `cap` come out as kFar. Scratch `v`, `zs` of size n and n + 1.
void Transform1D(const std::uint32_t* g, int n, std::uint32_t cap, std::uint32_t* out, int* v,
                 double* zs) {
  constexpr std::uint32_t kFar = std::numeric_limits<std::uint32_t>::max();
  int k = -1;
  const auto value = [&](int j) {
    const double J = 2.0 * j;
    return static_cast<double>(g[j]) + J * J;
  };
  for (int q = 0; q < n; ++q) {
    if (g[q] == kFar) continue;
    if (k < 0) {
      k = 0;
      v[0] = q;
      zs[0] = -std::numeric_limits<double>::infinity();
      zs[1] = std::numeric_limits<double>::infinity();
      continue;
    }
    const double fq = value(q);
    double s;
    for (;;) {
      const int p = v[k];
      s = (fq - value(p)) / (2.0 * (2.0 * q - 2.0 * p));
      // zs[0] is -infinity, so k never drops below 0.
      if (s <= zs[k]) {
        --k;
      } else {
        break;
      }
    }
    ++k;
    v[k] = q;
    zs[k] = s;
    zs[k + 1] = std::numeric_limits<double>::infinity();
  }
  if (k < 0) {
    std::fill(out, out + n, kFar);
    return;
  }
  int e = 0;
  const auto envelope = [&](double Y) {
    while (zs[e + 1] < Y) ++e;
    const double d = Y - 2.0 * v[e];
    return d * d + static_cast<double>(g[v[e]]);
  };
  for (int x = 0; x < n; ++x) {
    // Y = 2x - 1 then 2x + 1: increasing, as the envelope walk needs.
    const double left = envelope(2.0 * x - 1.0);
    const double right = envelope(2.0 * x + 1.0);
    double best = std::min(left, right);
    if (g[x] != kFar) best = std::min(best, static_cast<double>(g[x]));
    out[x] = best > cap ? kFar : static_cast<std::uint32_t>(best);
  }
}

}  // namespace

std::vector<std::uint16_t> CubeDistanceTransform(const OccupancyBits& bits, int cap_cells) {
  return CubeDistanceTransform(bits, cap_cells, bits.box());
}

std::vector<std::uint16_t> CubeDistanceTransform(const OccupancyBits& bits, int cap_cells,
                                                 const CellBox& out) {
  constexpr std::uint32_t kFar = std::numeric_limits<std::uint32_t>::max();
  constexpr int kNone = std::numeric_limits<int>::max();
  const CellBox& box = bits.box();
  if ((out.size.array() <= 0).any() || !box.Contains(out.lo) ||
      !box.Contains(out.lo + out.size - Eigen::Vector3i::Ones())) {
    throw std::invalid_argument("CubeDistanceTransform: the output box must lie in the bits' box");
  }
  std::vector<std::uint16_t> d(out.Count(), kFarQuarterCells);
  // Partial sums above the cap can be dropped: every candidate through them ends above the cap,
  // where the result is only "far" (a lower bound) anyway.
  const std::uint32_t cap = std::min<std::uint32_t>(
      4u * static_cast<std::uint32_t>(cap_cells) * static_cast<std::uint32_t>(cap_cells),
      kFarQuarterCells - 1);
  // Box-relative coordinates from here on. The set cells' bounds: a cell cap_cells + 1 or more
  // cells beyond them along an axis is farther than the cap from every cube ((2 (cap + 1) - 1)^2
  // > 4 cap^2), so each pass runs only within the bounds grown by that much (`w`), and only on
  // the lines the later passes read.
  const int ex = box.size.x(), ey = box.size.y(), ez = box.size.z();
  Eigen::Vector3i set_lo = Eigen::Vector3i::Constant(kNone), set_hi = -set_lo;
  for (int z = 0; z < ez; ++z) {
    for (int y = 0; y < ey; ++y) {
      if (bits.RowEmpty(box.lo.y() + y, box.lo.z() + z)) continue;
      const std::uint64_t* row = bits.RowBits(box.lo.y() + y, box.lo.z() + z);
      int first = kNone, last = -1;
      for (int w = 0; w < (ex + 63) / 64; ++w) {
        if (!row[w]) continue;
        first = std::min(first, 64 * w + __builtin_ctzll(row[w]));
        last = 64 * w + 63 - __builtin_clzll(row[w]);
      }
      set_lo = set_lo.cwiseMin(Eigen::Vector3i(first, y, z));
      set_hi = set_hi.cwiseMax(Eigen::Vector3i(last, y, z));
    }
  }
  if (set_lo.x() == kNone) return d;
  const Eigen::Vector3i grow = Eigen::Vector3i::Constant(cap_cells + 1);
  const Eigen::Vector3i w_lo = (set_lo - grow).cwiseMax(0);
  const Eigen::Vector3i w_hi = (set_hi + grow + Eigen::Vector3i::Ones()).cwiseMin(box.size);
  const Eigen::Vector3i off = out.lo - box.lo;
  // What the result needs: [o_lo, o_hi), the part of out within w.
  const Eigen::Vector3i o_lo = off.cwiseMax(w_lo);
  const Eigen::Vector3i o_hi = (off + out.size).cwiseMin(w_hi);
  if ((o_lo.array() >= o_hi.array()).any()) return d;
  const int nx = o_hi.x() - o_lo.x();  // pass 1 writes, passes 2 and 3 run on these x
  const int ny = w_hi.y() - w_lo.y(), nz = w_hi.z() - w_lo.z();

  // The stage between passes: x over [o_lo.x, o_hi.x), y and z over w (pass 2's lines run over
  // every y of w, pass 3's over every z).
  const std::size_t sy = static_cast<std::size_t>(nx);
  const std::size_t sz = sy * static_cast<std::size_t>(ny);
  std::vector<std::uint16_t> stage(sz * static_cast<std::size_t>(nz), kFarQuarterCells);
  const int n_max = std::max({ex, ey, ez});
  std::vector<std::uint32_t> in(n_max), res(n_max);
  std::vector<int> v(n_max);
  std::vector<double> zs(n_max + 1);
  std::vector<int> nearest(ex);
  // Pass 1, along x, from the bits: the distance to the nearest set cell of the row.
  for (int z = w_lo.z(); z < w_hi.z(); ++z) {
    for (int y = w_lo.y(); y < w_hi.y(); ++y) {
      if (bits.RowEmpty(box.lo.y() + y, box.lo.z() + z)) continue;
      const std::uint64_t* row = bits.RowBits(box.lo.y() + y, box.lo.z() + z);
      // nearest[x]: |x - the nearest set cell|, from a left and a right sweep over w.
      int last = kNone;
      for (int x = w_lo.x(); x < w_hi.x(); ++x) {
        if ((row[x >> 6] >> (x & 63)) & 1) last = x;
        nearest[x] = last == kNone ? kNone : x - last;
      }
      last = kNone;
      for (int x = w_hi.x() - 1; x >= w_lo.x(); --x) {
        if ((row[x >> 6] >> (x & 63)) & 1) last = x;
        if (last != kNone) nearest[x] = std::min(nearest[x], last - x);
      }
      std::uint16_t* dst = stage.data() + (y - w_lo.y()) * sy + (z - w_lo.z()) * sz;
      for (int x = 0; x < nx; ++x) {
        const int delta = nearest[x + o_lo.x()];
        if (delta == kNone) continue;
        const std::uint32_t q = delta == 0 ? 0u
                                           : static_cast<std::uint32_t>(2 * delta - 1) *
                                                 static_cast<std::uint32_t>(2 * delta - 1);
        if (q <= cap) dst[x] = static_cast<std::uint16_t>(q);
      }
    }
  }
  // One pass along a line: n values `stride` apart from `src`; results [from, from + count) of
  // the line written `out_stride` apart from `dst` (which may be within the line: the line is
  // read first). A line that is all far has only far results: nothing is written.
  const auto pass = [&](const std::uint16_t* src, std::size_t stride, int n, int from, int count,
                        std::uint16_t* dst, std::size_t out_stride) {
    bool any = false;
    for (int i = 0; i < n; ++i) {
      const std::uint16_t value = src[i * stride];
      in[i] = value == kFarQuarterCells ? kFar : value;
      any = any || value != kFarQuarterCells;
    }
    if (!any) return;
    Transform1D(in.data(), n, cap, res.data(), v.data(), zs.data());
    for (int i = 0; i < count; ++i) {
      const std::uint32_t r = res[from + i];
      dst[i * out_stride] = r == kFar ? kFarQuarterCells : static_cast<std::uint16_t>(r);
    }
  };
  // Pass 2, along y, for every z of w, in place: the y of the result.
  const int y_from = o_lo.y() - w_lo.y(), y_count = o_hi.y() - o_lo.y();
  for (int z = 0; z < nz; ++z) {
    for (int x = 0; x < nx; ++x) {
      std::uint16_t* first = stage.data() + x + z * sz;
      pass(first, sy, ny, y_from, y_count, first + y_from * sy, sy);
    }
  }
  // Pass 3, along z, for the y of the result (x innermost, so that neighbouring lines share
  // cache lines): the z of the result, into d (out's layout).
  const int z_from = o_lo.z() - w_lo.z(), z_count = o_hi.z() - o_lo.z();
  const std::size_t dy = static_cast<std::size_t>(out.size.x());
  const std::size_t dz = dy * static_cast<std::size_t>(out.size.y());
  for (int y = 0; y < y_count; ++y) {
    for (int x = 0; x < nx; ++x) {
      std::uint16_t* dst = d.data() + (o_lo.x() - off.x() + x) + (o_lo.y() - off.y() + y) * dy +
                           (o_lo.z() - off.z()) * dz;
      pass(stage.data() + x + (y_from + y) * sy, sz, nz, z_from, z_count, dst, dz);
    }
  }
  return d;
}

FastShapeDistance::FastShapeDistance(const worldmodel::Shape& shape) {
  const Eigen::Isometry3d& X = worldmodel::PoseOf(shape);
  R_shape_base_ = X.linear().transpose();
  centre_ = X.translation();
  if (const auto* b = std::get_if<worldmodel::OrientedBox>(&shape)) {
    box_ = true;
    half_ = b->half_extents();
  } else {
    const auto& c = std::get<worldmodel::Cylinder>(shape);
    box_ = false;
    half_ = Eigen::Vector3d(c.radius(), c.radius(), 0.5 * c.height());
  }
  ShapeBounds(shape, &lo_, &hi_);
}

void ShapeBounds(const worldmodel::Shape& shape, Eigen::Vector3d* lo, Eigen::Vector3d* hi) {
  const worldmodel::OrientedBox b = worldmodel::BoundingBox(shape);
  const Eigen::Vector3d e = b.pose().linear().cwiseAbs() * b.half_extents();
  *lo = b.center() - e;
  *hi = b.center() + e;
}

void RasteriseShapeDistance(const worldmodel::Shape& shape, double cell_m, const CellBox& box,
                            int stride, int channel, std::uint8_t* cells) {
  Eigen::Vector3d lo, hi;
  ShapeBounds(shape, &lo, &hi);
  const Eigen::Vector3d reach = Eigen::Vector3d::Constant(kMaxStoredM + cell_m);
  const Eigen::Vector3i a = CellOf(lo - reach, cell_m).cwiseMax(box.lo);
  const Eigen::Vector3i b =
      CellOf(hi + reach, cell_m).cwiseMin(box.lo + box.size - Eigen::Vector3i::Ones());
  const FastShapeDistance distance(shape);
  // Along a row the point moves by one cell in x: in the shape's frame by a fixed step (the
  // sum drifts by about 1e-16 m per cell). Beyond the stored range the slot keeps its value.
  const Eigen::Vector3d step = distance.LocalStep(Eigen::Vector3d(cell_m, 0, 0));
  const double far = kMaxStoredM + 1e-7;
  const double far_sq = far * far;
  for (int z = a.z(); z <= b.z(); ++z) {
    for (int y = a.y(); y <= b.y(); ++y) {
      const Eigen::Vector3i first(a.x(), y, z);
      Eigen::Vector3d q = distance.ToLocal(CellCentre(first, cell_m));
      std::uint8_t* slot = cells + box.Linear(first) * stride + channel;
      for (int x = a.x(); x <= b.x(); ++x, q += step, slot += stride) {
        // FastShapeDistance equals worldmodel::SignedDistance (clamped at 0) to about 1e-15 m
        // (tests/planning/motion/distance_grid_test.cc); QuantiseDown's 1e-7 m guard covers that.
        const double d2 = distance.LocalSquared(q);
        if (d2 >= far_sq) continue;
        *slot = std::min(*slot, QuantiseDown(std::sqrt(d2)));
      }
    }
  }
}

ShapeDistanceGrid::ShapeDistanceGrid(const std::vector<worldmodel::Shape>& shapes, double cell_m)
    : cell_m_(cell_m) {
  if (shapes.empty()) return;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const auto& s : shapes) {
    Eigen::Vector3d a, b;
    ShapeBounds(s, &a, &b);
    lo = lo.cwiseMin(a);
    hi = hi.cwiseMax(b);
  }
  const Eigen::Vector3d reach = Eigen::Vector3d::Constant(kMaxStoredM + cell_m);
  box_.lo = CellOf(lo - reach, cell_m);
  box_.size = CellOf(hi + reach, cell_m) - box_.lo + Eigen::Vector3i::Ones();
  inv_cell_ = 1.0 / cell_m;
  origin_ = box_.lo.cast<double>() * cell_m;
  cells_.assign(box_.Count(), kSaturated);
  for (const auto& s : shapes) RasteriseShapeDistance(s, cell_m, box_, 1, 0, cells_.data());
}

}  // namespace pickplace::planning::motion::internal
