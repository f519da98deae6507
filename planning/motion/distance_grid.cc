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
  constexpr std::uint32_t kFar = std::numeric_limits<std::uint32_t>::max();
  const CellBox& box = bits.box();
  const int nx = box.size.x(), ny = box.size.y(), nz = box.size.z();
  // Partial sums above the cap can be dropped: every candidate through them ends above the cap,
  // where the result is only "far" (a lower bound) anyway.
  const std::uint32_t cap = std::min<std::uint32_t>(
      4u * static_cast<std::uint32_t>(cap_cells) * static_cast<std::uint32_t>(cap_cells),
      kFarQuarterCells - 1);
  std::vector<std::uint16_t> d(box.Count(), kFarQuarterCells);
  const int n_max = std::max({nx, ny, nz});
  std::vector<std::uint32_t> in(n_max), out(n_max);
  std::vector<int> v(n_max);
  std::vector<double> zs(n_max + 1);
  const std::size_t sy = static_cast<std::size_t>(nx);
  const std::size_t sz = sy * static_cast<std::size_t>(ny);
  // One pass along an axis: n cells, `stride` apart, starting at `first`.
  const auto pass = [&](std::size_t first, std::size_t stride, int n) {
    bool any = false;
    for (int i = 0; i < n; ++i) {
      const std::uint16_t value = d[first + i * stride];
      in[i] = value == kFarQuarterCells ? kFar : value;
      any = any || value != kFarQuarterCells;
    }
    if (!any) return;
    Transform1D(in.data(), n, cap, out.data(), v.data(), zs.data());
    for (int i = 0; i < n; ++i) {
      d[first + i * stride] =
          out[i] == kFar ? kFarQuarterCells : static_cast<std::uint16_t>(out[i]);
    }
  };
  // Pass 1, along x, from the bits.
  for (int z = 0; z < nz; ++z) {
    for (int y = 0; y < ny; ++y) {
      if (bits.RowEmpty(box.lo.y() + y, box.lo.z() + z)) continue;
      const std::size_t first = y * sy + z * sz;
      for (int x = 0; x < nx; ++x) {
        d[first + x] = bits.Test(box.lo + Eigen::Vector3i(x, y, z)) ? 0 : kFarQuarterCells;
      }
      pass(first, 1, nx);
    }
  }
  // Pass 2, along y; pass 3, along z (x innermost, so that neighbouring columns share lines).
  for (int z = 0; z < nz; ++z) {
    for (int x = 0; x < nx; ++x) pass(x + z * sz, sy, ny);
  }
  for (int y = 0; y < ny; ++y) {
    for (int x = 0; x < nx; ++x) pass(x + y * sy, sz, nz);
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
  for (int z = a.z(); z <= b.z(); ++z) {
    for (int y = a.y(); y <= b.y(); ++y) {
      for (int x = a.x(); x <= b.x(); ++x) {
        const Eigen::Vector3i c(x, y, z);
        // FastShapeDistance equals worldmodel::SignedDistance (clamped at 0) to about 1e-15 m
        // (tests/planning/motion/distance_grid_test.cc); QuantiseDown's 1e-7 m guard covers that.
        std::uint8_t& slot = cells[box.Linear(c) * stride + channel];
        slot = std::min(slot, QuantiseDown(distance(CellCentre(c, cell_m))));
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
