#include "segmentation/cabinet_builder.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace pickplace::segmentation {
namespace {

using worldmodel::CabinetModel;
using worldmodel::CabinetPart;
using worldmodel::OrientedBox;

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

OrientedBox Part(const Eigen::Isometry3d& X_base_cabinet, const Eigen::Vector3d& centre,
                 const Eigen::Vector3d& size) {
  Eigen::Isometry3d X = X_base_cabinet;
  X.translation() = X_base_cabinet * centre;
  return OrientedBox(X, 0.5 * size);
}

// The frame the cabinet is built in: x into the table, y along the table's front edge to the
// left, z up; origin on the front edge's first end, at the table's height.
struct FrontFrame {
  Eigen::Vector3d along;
  Eigen::Isometry3d X_base_front;
};

FrontFrame MakeFrontFrame(const worldmodel::TableModel& table) {
  // Cabinet axes follow the table's front edge: x into the table, y along the edge to the left.
  Eigen::Vector3d along = table.front_edge[1] - table.front_edge[0];
  along.z() = 0;
  if (along.norm() < 1e-6) throw std::invalid_argument("cabinet: the table's front edge is empty");
  along.normalize();
  const Eigen::Vector3d into(along.y(), -along.x(), 0.0);  // along rotated by -90 degrees
  Eigen::Isometry3d X_base_front = Eigen::Isometry3d::Identity();
  X_base_front.linear().col(0) = into;
  X_base_front.linear().col(1) = along;
  X_base_front.linear().col(2) = Eigen::Vector3d::UnitZ();
  X_base_front.translation() =
      Eigen::Vector3d(table.front_edge[0].x(), table.front_edge[0].y(), table.height_m);
  return {along, X_base_front};
}

// The points in the front frame that any measurement below can use.
std::vector<Eigen::Vector3d> PointsInDepth(const std::vector<Eigen::Vector3d>& points_base,
                                           const Eigen::Isometry3d& X_front_base,
                                           double table_height_m, const CabinetSpecParams& params) {
  const double h = params.height_m;
  const double d = params.depth_m;
  std::vector<Eigen::Vector3d> local;
  local.reserve(points_base.size());
  // Every measurement below looks inside the cabinet's depth, from a fit window below the table to
  // 2 cm above the top: only those points are kept, which makes the passes over them cheap.
  // The frame's z is base_link's, offset by the table height: most points (the floor, the
  // table's far side seen by the laser) are rejected on their height before the transform. The
  // slack keeps the exact test below the only one that decides.
  const double z_lo = table_height_m - params.fit_window_m - 1e-6;
  const double z_hi = table_height_m + h + 0.02 + 1e-6;
  for (const auto& p : points_base) {
    if (!(p.z() >= z_lo && p.z() <= z_hi) || !p.allFinite()) continue;
    const Eigen::Vector3d q = X_front_base * p;
    if (q.x() >= 0.0 && q.x() <= d && q.z() >= -params.fit_window_m && q.z() <= h + 0.02) {
      local.push_back(q);
    }
  }
  return local;
}

// The right wall's inner face by the rightmost point above the table inside the cabinet's depth,
// below the first shelf (the bottom compartment is what the camera looks into); nullopt without
// such a point.
std::optional<double> RightmostInner(const std::vector<Eigen::Vector3d>& local, double left_outer,
                                     const CabinetSpecParams& params) {
  const double t = params.wall_thickness_m;
  const double h = params.height_m;
  const double d = params.depth_m;
  const double first_shelf_bottom =
      params.shelf_heights_m.empty() ? h - t : params.shelf_heights_m.front() - t;
  // Points higher than any movable object stands are the wall's own (an object parked right of
  // the cabinet must not pull the wall to it); without enough of them, every point counts.
  std::vector<double> ys, high_ys;
  for (const auto& p : local) {
    if (p.x() > 0.01 && p.x() < d - 0.01 && p.z() > 0.02 && p.z() < first_shelf_bottom - 0.01 &&
        p.y() < left_outer - t) {
      ys.push_back(p.y());
      if (p.z() > params.wall_evidence_height_m) high_ys.push_back(p.y());
    }
  }
  if (ys.empty()) return std::nullopt;
  const bool wall_seen = static_cast<int>(high_ys.size()) >= params.min_fit_points;
  return Quantile(wall_seen ? high_ys : ys, params.rightmost_quantile);
}

// A wall is measured by the points near its predicted inner face that lie inside a
// compartment: never at the height of a shelf or the top, whose front faces span the whole
// width and would pull the wall towards the middle.
bool InCompartment(const CabinetSpecParams& params, double z) {
  const double t = params.wall_thickness_m;
  const double h = params.height_m;
  if (z < 0.02 || z > h - t - 0.01) return false;
  for (double s : params.shelf_heights_m) {
    if (z > s - t - 0.01 && z < s + 0.01) return false;
  }
  return true;
}

// The inner face is the strongest peak of the points' y within wall_search_m of the
// prediction (a vertical plane seen edge-on), refined by the median within fit_window_m / 2.
double MeasureWallAbove(const std::vector<Eigen::Vector3d>& local, const CabinetSpecParams& params,
                        double predicted, double min_z, int* count) {
  const double d = params.depth_m;
  *count = 0;
  const double bin = 0.005;
  const int bins = static_cast<int>(std::ceil(2 * params.wall_search_m / bin));
  std::vector<int> histogram(bins + 2, 0);
  std::vector<double> wall_ys;
  for (const auto& p : local) {
    const double dy = p.y() - (predicted - params.wall_search_m);
    if (dy >= 0 && dy < 2 * params.wall_search_m && p.x() > 0.02 && p.x() < d - 0.02 &&
        p.z() >= min_z && InCompartment(params, p.z())) {
      ++histogram[1 + static_cast<int>(dy / bin)];
      wall_ys.push_back(p.y());
    }
  }
  int best = -1, best_count = 0;
  for (int i = 1; i <= bins; ++i) {
    const int c = histogram[i - 1] + histogram[i] + histogram[i + 1];
    if (c > best_count) {
      best_count = c;
      best = i;
    }
  }
  if (best < 0) return predicted;
  const double peak = predicted - params.wall_search_m + (best - 0.5) * bin;
  std::vector<double> near;
  for (double y : wall_ys) {
    if (std::abs(y - peak) < 0.5 * params.fit_window_m) near.push_back(y);
  }
  *count = static_cast<int>(near.size());
  if (*count < params.min_fit_points) return predicted;
  return Quantile(near, 0.5);
}

// Measured above the height of any movable object first: an object standing beside a wall
// (a can parked right of the cabinet) shows a face as strong as the wall's edge-on plane, and
// can be the stronger one when the camera looks past the wall at it. Only when too few points
// see the wall that high does every point count.
double MeasureWall(const std::vector<Eigen::Vector3d>& local, const CabinetSpecParams& params,
                   double predicted, int* count) {
  const double high =
      MeasureWallAbove(local, params, predicted, params.wall_evidence_height_m, count);
  if (*count >= params.min_fit_points) return high;
  return MeasureWallAbove(local, params, predicted, 0.0, count);
}

// Horizontal parts: measured by their top surfaces (the 90 % height quantile of the points
// from the window below the predicted top to 1 cm above it, inside the cabinet's footprint
// between the walls). The window reaches little above, so objects standing on a shelf do not
// lift it; the quantile keeps the front face's points from lowering it.
double MeasureTop(const std::vector<Eigen::Vector3d>& local, const CabinetSpecParams& params,
                  double right_inner, double left_inner, double predicted_top, int* count) {
  const double d = params.depth_m;
  std::vector<double> z;
  for (const auto& p : local) {
    if (p.z() > predicted_top - params.fit_window_m && p.z() < predicted_top + 0.01 &&
        p.x() > 0.0 && p.x() < d && p.y() > right_inner + 0.01 && p.y() < left_inner - 0.01) {
      z.push_back(p.z());
    }
  }
  *count = static_cast<int>(z.size());
  if (*count < params.min_fit_points) return predicted_top;
  return Quantile(z, 0.9);
}

}  // namespace

void CabinetSpecParams::Validate() const {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (!positive(height_m) || !positive(depth_m) || !positive(wall_thickness_m) ||
      !std::isfinite(left_wall_inset_m) || !positive(fit_window_m) || !positive(wall_search_m) ||
      min_fit_points < 1 || !(rightmost_quantile >= 0 && rightmost_quantile < 0.5)) {
    throw std::invalid_argument(
        "cabinet spec: height, depth, wall thickness and fit window must be positive, the "
        "quantile in [0, 0.5)");
  }
  for (double s : shelf_heights_m) {
    if (!(s >= wall_thickness_m && s <= height_m - wall_thickness_m)) {
      throw std::invalid_argument("cabinet spec: a shelf height must lie inside the cabinet");
    }
  }
}

std::optional<CabinetModel> BuildCabinet(const worldmodel::TableModel& table,
                                         const std::vector<Eigen::Vector3d>& points_base,
                                         const CabinetSpecParams& params) {
  params.Validate();
  const double t = params.wall_thickness_m;
  const double h = params.height_m;
  const double d = params.depth_m;
  const FrontFrame front = MakeFrontFrame(table);
  const Eigen::Vector3d& along = front.along;
  const Eigen::Isometry3d& X_base_front = front.X_base_front;
  const Eigen::Isometry3d X_front_base = X_base_front.inverse();
  const std::vector<Eigen::Vector3d> local =
      PointsInDepth(points_base, X_front_base, table.height_m, params);
  // The table's left edge in this frame: the table box's extreme along `along`.
  const Eigen::Vector3d table_left_base = table.top.Support(along);
  const double table_left = (X_front_base * table_left_base).y();
  const double left_outer = table_left - params.left_wall_inset_m;

  const std::optional<double> rightmost = RightmostInner(local, left_outer, params);
  if (!rightmost) return std::nullopt;
  double right_inner = *rightmost;

  CabinetModel cab;
  int right_count = 0, left_count = 0;
  right_inner = MeasureWall(local, params, right_inner, &right_count);
  const double left_inner = MeasureWall(local, params, left_outer - t, &left_count);
  const double right_outer = right_inner - t;
  const double left_outer_fit = left_inner + t;
  const double w = left_outer_fit - right_outer;
  if (!(w > 2 * t + 0.02)) return std::nullopt;  // the walls would leave no room between them
  const double y_mid = 0.5 * (left_outer_fit + right_outer);
  const Eigen::Isometry3d X_base_cabinet = X_base_front * Eigen::Translation3d(0.5 * d, y_mid, 0.0);
  cab.X_base_cabinet = X_base_cabinet;
  cab.outer_size = Eigen::Vector3d(d, w, h);
  const auto to_cab = [&](const Eigen::Vector3d& front_frame) -> Eigen::Vector3d {
    return front_frame - Eigen::Vector3d(0.5 * d, y_mid, 0.0);
  };

  const double inner_w = w - 2 * t;
  const double inner_d = params.has_back ? d - t : d;
  const double inner_x = params.has_back ? -0.5 * t : 0.0;
  cab.parts.push_back(
      {"cabinet_left",
       Part(X_base_cabinet, to_cab({0.5 * d, left_outer_fit - 0.5 * t, 0.5 * h}), {d, t, h}),
       left_count >= params.min_fit_points, left_count, worldmodel::PartKind::kCabinetLeft});
  cab.parts.push_back(
      {"cabinet_right",
       Part(X_base_cabinet, to_cab({0.5 * d, right_outer + 0.5 * t, 0.5 * h}), {d, t, h}),
       right_count >= params.min_fit_points, right_count, worldmodel::PartKind::kCabinetRight});
  int top_count = 0;
  const double top = MeasureTop(local, params, right_inner, left_inner, h, &top_count);
  cab.parts.push_back(
      {"cabinet_top",
       Part(X_base_cabinet, Eigen::Vector3d(inner_x, 0, top - 0.5 * t), {inner_d, inner_w, t}),
       top_count >= params.min_fit_points, top_count, worldmodel::PartKind::kCabinetTop});
  for (std::size_t i = 0; i < params.shelf_heights_m.size(); ++i) {
    int count = 0;
    const double s =
        MeasureTop(local, params, right_inner, left_inner, params.shelf_heights_m[i], &count);
    cab.parts.push_back(
        {"cabinet_shelf" + std::to_string(i),
         Part(X_base_cabinet, Eigen::Vector3d(inner_x, 0, s - 0.5 * t), {inner_d, inner_w, t}),
         count >= params.min_fit_points, count, worldmodel::PartKind::kCabinetShelf});
  }
  if (params.has_back) {
    cab.parts.push_back({"cabinet_back",
                         Part(X_base_cabinet, Eigen::Vector3d(0.5 * (d - t), 0, 0.5 * (h - t)),
                              {t, inner_w, h - t}),
                         false, 0, worldmodel::PartKind::kCabinetBack});
  }
  return cab;
}

}  // namespace pickplace::segmentation
