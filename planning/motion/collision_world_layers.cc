#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "planning/motion/collision_checker_impl.h"

// The world's layers: the grids, occupancy bits and sparse cells built from the collision map
// once per checker, and a query's exceptions resolved against the known objects.

namespace pickplace::planning::motion {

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

}  // namespace pickplace::planning::motion
