#pragma once

// Internal to planning/motion: the precomputed structures of the collision checker
// (collision_checker.cc). Not part of the library's interface; tests use them directly.
//
// Everything lives on a lattice of cubic cells of edge `cell_m` anchored at the origin of its
// frame: cell (i, j, k) is the cube [i, i + 1] x [j, j + 1] x [k, k + 1] times cell_m, the same
// convention as worldmodel::CollisionMap's voxel sets (index = floor(coordinate / cell)).

#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "worldmodel/shape.h"

namespace pickplace::planning::motion::internal {

/// Stored distances are whole millimetres rounded down (so a stored value never exceeds the true
/// distance), saturating at kSaturated (meaning "at least kMaxStoredM").
inline constexpr double kQuantumM = 0.001;
inline constexpr std::uint8_t kSaturated = 255;
inline constexpr double kMaxStoredM = kSaturated * kQuantumM;
/// Rounding band: a contact closer than this to touching is reported as a contact, so that
/// floating-point rounding can never turn a touching pair into "free".
inline constexpr double kEpsM = 1e-9;

/// The largest stored value that is <= d_m (metres, d_m >= 0).
std::uint8_t QuantiseDown(double d_m);

/// An integer box of lattice cells: lo ... lo + size - 1 on each axis.
struct CellBox {
  Eigen::Vector3i lo = Eigen::Vector3i::Zero();
  Eigen::Vector3i size = Eigen::Vector3i::Zero();

  bool Contains(const Eigen::Vector3i& c) const {
    return (c.array() >= lo.array()).all() && (c.array() < (lo + size).array()).all();
  }
  /// True when every cell of [a, b] (inclusive) is inside.
  bool ContainsRange(const Eigen::Vector3i& a, const Eigen::Vector3i& b) const {
    return Contains(a) && Contains(b);
  }
  std::size_t Count() const {
    return static_cast<std::size_t>(size.x()) * static_cast<std::size_t>(size.y()) *
           static_cast<std::size_t>(size.z());
  }
  /// Linear index (x fastest) of a cell that Contains.
  std::size_t Linear(const Eigen::Vector3i& c) const {
    return static_cast<std::size_t>(c.x() - lo.x()) +
           static_cast<std::size_t>(size.x()) *
               (static_cast<std::size_t>(c.y() - lo.y()) +
                static_cast<std::size_t>(size.y()) * static_cast<std::size_t>(c.z() - lo.z()));
  }
  /// The box grown by `cells` on every side.
  CellBox Grown(int cells) const {
    return {lo - Eigen::Vector3i::Constant(cells), size + Eigen::Vector3i::Constant(2 * cells)};
  }
};

/// floor(coordinate / cell) as a lattice index; callers keep coordinates within +-2e7 cells.
inline int CellIndex(double coordinate, double cell_m) {
  return static_cast<int>(std::floor(coordinate / cell_m));
}
inline Eigen::Vector3i CellOf(const Eigen::Vector3d& p, double cell_m) {
  return {CellIndex(p.x(), cell_m), CellIndex(p.y(), cell_m), CellIndex(p.z(), cell_m)};
}
inline Eigen::Vector3d CellCentre(const Eigen::Vector3i& c, double cell_m) {
  return (c.cast<double>().array() + 0.5).matrix() * cell_m;
}

/// Distance (metres) from a point to the cube of a lattice cell; 0 inside.
double PointCellDistance(const Eigen::Vector3d& p, const Eigen::Vector3i& c, double cell_m);

/// Occupied cells of a box of the lattice, one bit each (rows along x). Copyable value.
class OccupancyBits {
 public:
  OccupancyBits() = default;
  OccupancyBits(double cell_m, const CellBox& box);

  double cell_m() const { return cell_m_; }
  const CellBox& box() const { return box_; }
  /// Marks a cell; cells outside the box are ignored (returns false for them).
  bool Set(const Eigen::Vector3i& c);
  bool Test(const Eigen::Vector3i& c) const;
  /// True when no cell of row (y, z) is set.
  bool RowEmpty(int y, int z) const;
  /// The bits of row (y, z) (absolute cell indices within the box): x = lo.x() + 64 w + b is
  /// bit b of word w.
  const std::uint64_t* RowBits(int y, int z) const { return Row(y, z); }

  /// Calls f(cell) for every set cell of row (y, z) with x0 <= x <= x1 (clipped to the box), in
  /// increasing x; stops and returns true as soon as f does.
  template <typename F>
  bool AnyInRow(int y, int z, int x0, int x1, F&& f) const;

  /// Calls f(cell) for every set cell whose cube lies within `r_m` (+ kEpsM) of `p` (frame of
  /// the lattice); stops and returns true as soon as f does. Cells outside the box are not seen:
  /// callers check that the sphere's bounds lie inside (SphereInside).
  template <typename F>
  bool AnyWithin(const Eigen::Vector3d& p, double r_m, F&& f) const;

  /// Calls f(cell) for every set cell in the inclusive cell range [a, b] (clipped to the box).
  template <typename F>
  bool AnyInRange(const Eigen::Vector3i& a, const Eigen::Vector3i& b, F&& f) const;

  /// True when the cells a sphere can touch all lie in the box.
  bool SphereInside(const Eigen::Vector3d& p, double r_m) const;

 private:
  const std::uint64_t* Row(int y, int z) const {
    return words_.data() +
           (static_cast<std::size_t>(y - box_.lo.y()) +
            static_cast<std::size_t>(box_.size.y()) * static_cast<std::size_t>(z - box_.lo.z())) *
               static_cast<std::size_t>(words_per_row_);
  }

  double cell_m_ = 1.0;
  CellBox box_;
  int words_per_row_ = 0;
  std::vector<std::uint64_t> words_;
};

/// Squared distances from every cell centre of `bits.box()` to the nearest set cell's cube, in
/// quarter cells squared (so exact integers: the distance is cell_m / 2 * sqrt(value)), or
/// kFarQuarterCells when it exceeds `cap_cells` cells (the value is then a lower bound). Exact
/// Euclidean distance transform: the separable lower-envelope algorithm of Felzenszwalb and
/// Huttenlocher ("Distance transforms of sampled functions", 2012), with each occupied cell
/// contributing two parabolas shifted by half a cell (its near faces) so that the distance is to
/// the cube, not to its centre. Layout x fastest, as CellBox::Linear.
inline constexpr std::uint16_t kFarQuarterCells = 0xffff;
std::vector<std::uint16_t> CubeDistanceTransform(const OccupancyBits& bits, int cap_cells);

/// The same values for the cells of `out` only (a box inside `bits.box()`; every set cell of
/// `bits` still counts), laid out as out.Linear. Each pass runs only on the lines the later
/// passes read: about half the work of the whole box when `out` is the box shrunk by the cap.
/// Throws std::invalid_argument when `out` is not inside `bits.box()`.
std::vector<std::uint16_t> CubeDistanceTransform(const OccupancyBits& bits, int cap_cells,
                                                 const CellBox& out);

/// Distance (metres, 0 inside) from a point to a shape, with the shape's transform precomputed:
/// the same value as max(worldmodel::SignedDistance, 0) up to rounding, several times faster.
class FastShapeDistance {
 public:
  explicit FastShapeDistance(const worldmodel::Shape& shape);
  double operator()(const Eigen::Vector3d& p) const { return std::sqrt(LocalSquared(ToLocal(p))); }
  /// p in the shape's frame, and a displacement of p there.
  Eigen::Vector3d ToLocal(const Eigen::Vector3d& p) const { return R_shape_base_ * (p - centre_); }
  Eigen::Vector3d LocalStep(const Eigen::Vector3d& dp) const { return R_shape_base_ * dp; }
  /// The squared distance of a point given in the shape's frame.
  double LocalSquared(const Eigen::Vector3d& q) const {
    if (box_) {
      return (q.cwiseAbs() - half_).cwiseMax(0.0).squaredNorm();
    }
    const double radial = std::max(std::sqrt(q.x() * q.x() + q.y() * q.y()) - half_.x(), 0.0);
    const double axial = std::max(std::abs(q.z()) - half_.z(), 0.0);
    return radial * radial + axial * axial;
  }
  /// Axis-aligned bounds of the shape (frame of the shape).
  const Eigen::Vector3d& aabb_lo() const { return lo_; }
  const Eigen::Vector3d& aabb_hi() const { return hi_; }

 private:
  bool box_ = true;
  Eigen::Matrix3d R_shape_base_;
  Eigen::Vector3d centre_;
  Eigen::Vector3d half_;  ///< box half extents, or (radius, radius, half height)
  Eigen::Vector3d lo_, hi_;
};

/// sin and cos of an angle (radians) together, within about 2e-16 of std::sin / std::cos for
/// |angle| <= 100 (Cody-Waite reduction by pi/2, then the fdlibm minimax kernels on [-pi/4, pi/4]);
/// larger angles go to std::sin / std::cos. Several times faster than libm's sincos here, which
/// matters in the arm's forward kinematics (seven per collision check).
inline void SinCos(double x, double* s, double* c) {
  if (!(std::abs(x) <= 100.0)) {
    *s = std::sin(x);
    *c = std::cos(x);
    return;
  }
  constexpr double kTwoOverPi = 0.63661977236758134308;
  // pi/2 in two parts: the first with 33 significant bits, so that k * kPio2Hi is exact for
  // |k| < 2^20 (fdlibm's pio2_1 and pio2_1t).
  constexpr double kPio2Hi = 1.57079632673412561417e+00;
  constexpr double kPio2Lo = 6.07710050650619224932e-11;
  const long k = static_cast<long>(x * kTwoOverPi + (x >= 0 ? 0.5 : -0.5));
  const double kd = static_cast<double>(k);
  const double r = (x - kd * kPio2Hi) - kd * kPio2Lo;
  const double z = r * r;
  // fdlibm __kernel_sin / __kernel_cos coefficients.
  const double sin_r =
      r + r * z *
              (-1.66666666666666324348e-01 +
               z * (8.33333333332248946124e-03 +
                    z * (-1.98412698298579493134e-04 +
                         z * (2.75573137070700676789e-06 + z * (-2.50507602534068634195e-08 +
                                                                z * 1.58969099521155010221e-10)))));
  const double cos_r =
      1.0 - 0.5 * z +
      z * z *
          (4.16666666666666019037e-02 +
           z * (-1.38888888888741095749e-03 +
                z * (2.48015872894767294178e-05 +
                     z * (-2.75573143513906633035e-07 +
                          z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11)))));
  switch (k & 3) {
    case 0:
      *s = sin_r;
      *c = cos_r;
      break;
    case 1:
      *s = cos_r;
      *c = -sin_r;
      break;
    case 2:
      *s = -sin_r;
      *c = -cos_r;
      break;
    default:
      *s = -cos_r;
      *c = sin_r;
      break;
  }
}

/// Axis-aligned bounds of a shape.
void ShapeBounds(const worldmodel::Shape& shape, Eigen::Vector3d* lo, Eigen::Vector3d* hi);

/// For every cell of `box` within kMaxStoredM of the shape: cells[Linear * stride + channel] =
/// min(itself, QuantiseDown(distance from the cell centre to the shape)).
void RasteriseShapeDistance(const worldmodel::Shape& shape, double cell_m, const CellBox& box,
                            int stride, int channel, std::uint8_t* cells);

/// A lower-bound distance grid to a union of shapes over their bounds grown by kMaxStoredM: the
/// self-collision structure (the robot's body boxes). Points outside the grid are at least
/// kMaxStoredM from every shape.
class ShapeDistanceGrid {
 public:
  ShapeDistanceGrid() = default;
  ShapeDistanceGrid(const std::vector<worldmodel::Shape>& shapes, double cell_m);

  /// A lower bound of the distance (metres) from p to the union of the shapes.
  double LowerBound(const Eigen::Vector3d& p) const {
    if (cells_.empty()) return kMaxStoredM;
    const Eigen::Vector3i c = CellOf(p, cell_m_);
    if (!box_.Contains(c)) return kMaxStoredM;
    const double e = (p - CellCentre(c, cell_m_)).norm();
    return cells_[box_.Linear(c)] * kQuantumM - e;
  }
  /// True when the bound proves a sphere (p, r) clear of every shape by more than kEpsM; the fast
  /// form of LowerBound(p) >= r + kEpsM (no division, no square root).
  bool ProvesClear(const Eigen::Vector3d& p, double r) const {
    if (cells_.empty()) return r + kEpsM <= kMaxStoredM;
    const Eigen::Vector3d u = (p - origin_) * inv_cell_;
    if (!(u.x() >= 0 && u.y() >= 0 && u.z() >= 0 && u.x() < box_.size.x() &&
          u.y() < box_.size.y() && u.z() < box_.size.z())) {
      return r + kEpsM <= kMaxStoredM;
    }
    const int ix = static_cast<int>(u.x()), iy = static_cast<int>(u.y()),
              iz = static_cast<int>(u.z());
    const double t =
        cells_[static_cast<std::size_t>(ix) +
               static_cast<std::size_t>(box_.size.x()) *
                   (static_cast<std::size_t>(iy) + static_cast<std::size_t>(box_.size.y()) * iz)] *
            kQuantumM -
        r - kEpsM;
    if (t < 0) return false;
    const Eigen::Vector3d v =
        origin_ + (Eigen::Vector3d(ix, iy, iz).array() + 0.5).matrix() * cell_m_;
    return t * t >= (p - v).squaredNorm();
  }
  bool empty() const { return cells_.empty(); }

 private:
  double cell_m_ = 0.01;
  double inv_cell_ = 100.0;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();  ///< corner of box_.lo
  CellBox box_;
  std::vector<std::uint8_t> cells_;
};

// ---- template definitions ----

template <typename F>
bool OccupancyBits::AnyInRow(int y, int z, int x0, int x1, F&& f) const {
  x0 = std::max(x0, box_.lo.x());
  x1 = std::min(x1, box_.lo.x() + box_.size.x() - 1);
  if (x0 > x1 || y < box_.lo.y() || y >= box_.lo.y() + box_.size.y() || z < box_.lo.z() ||
      z >= box_.lo.z() + box_.size.z()) {
    return false;
  }
  const std::uint64_t* row = Row(y, z);
  const int b0 = x0 - box_.lo.x(), b1 = x1 - box_.lo.x();
  for (int w = b0 >> 6; w <= (b1 >> 6); ++w) {
    std::uint64_t word = row[w];
    if (!word) continue;
    const int first = w << 6;
    if (first < b0) word &= ~std::uint64_t{0} << (b0 - first);
    if (first + 63 > b1) word &= ~std::uint64_t{0} >> (63 - (b1 - first));
    while (word) {
      const int bit = __builtin_ctzll(word);
      word &= word - 1;
      if (f(Eigen::Vector3i(box_.lo.x() + first + bit, y, z))) return true;
    }
  }
  return false;
}

template <typename F>
bool OccupancyBits::AnyWithin(const Eigen::Vector3d& p, double r_m, F&& f) const {
  const double r = r_m + kEpsM;
  const double s = cell_m_;
  const int z0 = CellIndex(p.z() - r, s), z1 = CellIndex(p.z() + r, s);
  const int y0 = CellIndex(p.y() - r, s), y1 = CellIndex(p.y() + r, s);
  for (int z = z0; z <= z1; ++z) {
    const double dz = std::max({z * s - p.z(), p.z() - (z + 1) * s, 0.0});
    const double rz2 = r * r - dz * dz;
    if (rz2 < 0) continue;
    for (int y = y0; y <= y1; ++y) {
      const double dy = std::max({y * s - p.y(), p.y() - (y + 1) * s, 0.0});
      const double ry2 = rz2 - dy * dy;
      if (ry2 < 0) continue;
      const double rx = std::sqrt(ry2);
      if (AnyInRow(y, z, CellIndex(p.x() - rx, s), CellIndex(p.x() + rx, s), f)) return true;
    }
  }
  return false;
}

template <typename F>
bool OccupancyBits::AnyInRange(const Eigen::Vector3i& a, const Eigen::Vector3i& b, F&& f) const {
  for (int z = a.z(); z <= b.z(); ++z) {
    for (int y = a.y(); y <= b.y(); ++y) {
      if (AnyInRow(y, z, a.x(), b.x(), f)) return true;
    }
  }
  return false;
}

}  // namespace pickplace::planning::motion::internal
