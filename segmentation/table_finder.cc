#include "segmentation/table_finder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "segmentation/geometry_2d.h"
#include "segmentation/union_find.h"

namespace pickplace::segmentation {
namespace {

// RANSAC runs at least this many hypotheses, whatever the inlier ratio.
constexpr int kMinIterations = 20;

// A plane through the samples' mean with the direction of least variance as normal.
std::optional<Plane> FitPlane(const SurfaceSamples& s, const std::vector<std::uint32_t>& idx) {
  if (idx.size() < 3) return std::nullopt;
  // One pass, about a pivot near the data (keeps the sums well conditioned).
  const Eigen::Vector3d pivot = s.position[idx.front()].cast<double>();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum2 = Eigen::Matrix3d::Zero();
  for (std::uint32_t i : idx) {
    const Eigen::Vector3d d = s.position[i].cast<double>() - pivot;
    sum += d;
    sum2.noalias() += d * d.transpose();
  }
  const double n = static_cast<double>(idx.size());
  const Eigen::Vector3d mean = sum / n;
  const Eigen::Matrix3d cov = sum2 / n - mean * mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  if (eig.info() != Eigen::Success) return std::nullopt;
  Plane plane;
  plane.normal = eig.eigenvectors().col(0).normalized();
  plane.offset = -plane.normal.dot(mean + pivot);
  return plane;
}

// Turns the plane's normal towards up, or towards the sensor at the origin.
void Orient(Plane& plane, const std::optional<Eigen::Vector3d>& up) {
  const bool flip = up ? plane.normal.dot(*up) < 0.0 : plane.offset < 0.0;
  if (flip) {
    plane.normal = -plane.normal;
    plane.offset = -plane.offset;
  }
}

// The samples with a normal that may lie on the table (with `up`: facing up closely enough);
// valid_count gets the number of valid samples.
std::vector<std::uint32_t> PlaneCandidates(const SurfaceSamples& s,
                                           const std::optional<Eigen::Vector3d>& up,
                                           double cos_prefilter, std::size_t& valid_count) {
  valid_count = 0;
  std::vector<std::uint32_t> candidates;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!s.valid[i]) continue;
    ++valid_count;
    if (!s.normal[i].allFinite()) continue;
    if (up && s.normal[i].cast<double>().dot(*up) < cos_prefilter) continue;
    candidates.push_back(static_cast<std::uint32_t>(i));
  }
  return candidates;
}

// A sample lies on a plane when it is near it and its normal agrees (float: RANSAC scores every
// hypothesis on the whole subsample).
bool Inlier(const Eigen::Vector3f& position, const Eigen::Vector3f& normal, float tol,
            const Eigen::Vector4f& plane, float cos_limit) {
  if (std::abs(plane.head<3>().dot(position) + plane.w()) > tol) return false;
  return std::abs(normal.dot(plane.head<3>())) >= cos_limit;
}

// The per-sample distance tolerances of the candidates (0 elsewhere).
struct InlierTest {
  const SurfaceSamples& s;
  std::vector<float> tolerance;

  bool operator()(std::uint32_t i, const Eigen::Vector4f& plane, float cos_limit) const {
    return Inlier(s.position[i], s.normal[i], tolerance[i], plane, cos_limit);
  }
};

Eigen::Vector4f AsFloat(const Plane& p) {
  return Eigen::Vector4f(static_cast<float>(p.normal.x()), static_cast<float>(p.normal.y()),
                         static_cast<float>(p.normal.z()), static_cast<float>(p.offset));
}

// Adaptive termination (Hartley & Zisserman, Multiple View Geometry, 4.7.1): stop once a
// better plane is unlikely to exist, with 99.99 % confidence.
double IterationsNeeded(double inlier_ratio) {
  const double w3 = std::pow(std::clamp(inlier_ratio, 1e-3, 0.999), 3.0);
  return std::log(1e-4) / std::log(1.0 - w3);
}

// RANSAC on a random subsample of the candidates: the plane through three samples that most
// subsample samples lie on; nullopt when no hypothesis qualifies.
std::optional<Plane> RansacPlane(const SurfaceSamples& s,
                                 const std::vector<std::uint32_t>& candidates,
                                 const InlierTest& is_inlier, const TableFinderParams& params,
                                 const std::optional<Eigen::Vector3d>& up, double cos_tilt,
                                 float cos_normal_f) {
  // Deterministic random numbers: mt19937's sequence is fixed by the standard (the library's
  // distributions are not, so we reduce by modulo; the bias is negligible here).
  std::mt19937 rng(params.seed);
  const auto pick = [&](std::size_t n) { return static_cast<std::size_t>(rng() % n); };
  std::vector<std::uint32_t> subsample;
  const std::size_t m = std::min<std::size_t>(params.ransac_subsample, candidates.size());
  if (m == candidates.size()) {
    subsample = candidates;
  } else {
    subsample.reserve(m);
    for (std::size_t i = 0; i < m; ++i) subsample.push_back(candidates[pick(candidates.size())]);
  }
  // The subsample's data side by side: every hypothesis is scored on all of it.
  std::vector<Eigen::Vector3f> sub_position, sub_normal;
  std::vector<float> sub_tolerance;
  sub_position.reserve(subsample.size());
  sub_normal.reserve(subsample.size());
  sub_tolerance.reserve(subsample.size());
  for (std::uint32_t i : subsample) {
    sub_position.push_back(s.position[i]);
    sub_normal.push_back(s.normal[i]);
    sub_tolerance.push_back(is_inlier.tolerance[i]);
  }

  std::optional<Plane> best;
  std::size_t best_score = 0;
  for (int it = 0; it < params.ransac_iterations; ++it) {
    const std::uint32_t a = subsample[pick(subsample.size())];
    const std::uint32_t b = subsample[pick(subsample.size())];
    const std::uint32_t c = subsample[pick(subsample.size())];
    const Eigen::Vector3d pa = s.position[a].cast<double>();
    const Eigen::Vector3d n =
        (s.position[b].cast<double>() - pa).cross(s.position[c].cast<double>() - pa);
    if (n.norm() < 1e-8) continue;
    Plane plane;
    plane.normal = n.normalized();
    plane.offset = -plane.normal.dot(pa);
    Orient(plane, up);
    if (up && plane.normal.dot(*up) < cos_tilt) continue;
    const Eigen::Vector4f pf = AsFloat(plane);
    if (!is_inlier(a, pf, cos_normal_f) || !is_inlier(b, pf, cos_normal_f) ||
        !is_inlier(c, pf, cos_normal_f)) {
      continue;
    }
    std::size_t score = 0;
    for (std::size_t j = 0; j < sub_position.size(); ++j) {
      score += Inlier(sub_position[j], sub_normal[j], sub_tolerance[j], pf, cos_normal_f) ? 1 : 0;
    }
    if (score > best_score) {
      best_score = score;
      best = plane;
    }
    if (it + 1 >= kMinIterations &&
        it + 1 >= IterationsNeeded(static_cast<double>(best_score) / subsample.size())) {
      break;
    }
  }
  return best;
}

// Least-squares refits of `plane` on all inliers among the candidates; returns the inliers of
// the final plane.
std::vector<std::uint32_t> RefinePlane(const SurfaceSamples& s,
                                       const std::vector<std::uint32_t>& candidates,
                                       const InlierTest& is_inlier, const TableFinderParams& params,
                                       const std::optional<Eigen::Vector3d>& up, double cos_tilt,
                                       float cos_normal_f, Plane& plane) {
  std::vector<std::uint32_t> inliers;
  for (int it = 0; it <= params.refinement_iterations; ++it) {
    inliers.clear();
    const Eigen::Vector4f pf = AsFloat(plane);
    for (std::uint32_t i : candidates) {
      if (is_inlier(i, pf, cos_normal_f)) inliers.push_back(i);
    }
    if (it == params.refinement_iterations) break;
    const std::optional<Plane> refit = FitPlane(s, inliers);
    if (!refit) break;
    Plane next = *refit;
    Orient(next, up ? up : std::optional<Eigen::Vector3d>(plane.normal));
    if (up && next.normal.dot(*up) < cos_tilt) break;
    plane = next;
  }
  if (!up) Orient(plane, std::nullopt);
  return inliers;
}

// The table: the large connected pieces of inliers, into table.is_table and table_samples.
// False when they are too few.
bool SelectTablePieces(const SurfaceSamples& s, const std::vector<std::uint32_t>& inliers,
                       const TableFinderParams& params, std::size_t valid_count,
                       TableSamples& table) {
  std::vector<std::uint8_t> inlier_mask(s.size(), 0);
  for (std::uint32_t i : inliers) inlier_mask[i] = 1;
  UnionFind pieces(s.size());
  for (const auto& e : s.edges) {
    if (inlier_mask[e[0]] && inlier_mask[e[1]]) pieces.Unite(e[0], e[1]);
  }
  std::vector<std::uint32_t> piece_size(s.size(), 0);
  std::uint32_t largest = 0;
  for (std::uint32_t i : inliers) largest = std::max(largest, ++piece_size[pieces.Find(i)]);
  table.is_table.assign(s.size(), 0);
  for (std::uint32_t i : inliers) {
    if (piece_size[pieces.Find(i)] >= params.min_piece_fraction * largest) {
      table.is_table[i] = 1;
      ++table.table_samples;
    }
  }
  return !(table.table_samples < static_cast<std::size_t>(params.min_samples) ||
           table.table_samples < params.min_sample_fraction * valid_count);
}

// The table's plane, in-plane axes, centroid and hull; false when the hull is too small.
bool MeasureExtent(const SurfaceSamples& s, const Plane& plane, const TableFinderParams& params,
                   TableSamples& table) {
  table.plane_sensor = plane;
  // In-plane axes: the sensor's x axis projected on the plane (any other axis if parallel).
  Eigen::Vector3d u = Eigen::Vector3d::UnitX() - plane.normal.x() * plane.normal;
  if (u.norm() < 1e-3) u = Eigen::Vector3d::UnitY() - plane.normal.y() * plane.normal;
  table.axis_u = u.normalized();
  table.axis_v = plane.normal.cross(table.axis_u);
  std::vector<Eigen::Vector2d> uv;
  uv.reserve(table.table_samples);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  // The hull of a region is the hull of its boundary: on a grid, only samples with a neighbour
  // outside the table need projecting.
  const auto on_boundary = [&](std::size_t i) {
    if (!s.organized) return true;
    const int W = s.grid_width, H = s.grid_height;
    const int r = static_cast<int>(i) / W, c = static_cast<int>(i) % W;
    return r == 0 || c == 0 || r == H - 1 || c == W - 1 || !table.is_table[i - 1] ||
           !table.is_table[i + 1] || !table.is_table[i - W] || !table.is_table[i + W];
  };
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!table.is_table[i]) continue;
    const Eigen::Vector3d p = s.position[i].cast<double>();
    if (on_boundary(i)) uv.push_back(table.Project(p));
    centroid += p;
  }
  centroid /= static_cast<double>(table.table_samples);
  table.centroid_sensor = centroid - plane.SignedDistance(centroid) * plane.normal;
  table.hull_uv = ConvexHull2d(std::move(uv));
  return !(table.hull_uv.size() < 3 || PolygonArea(table.hull_uv) < params.min_area_m2);
}

}  // namespace

Plane Plane::TransformedBy(const Eigen::Isometry3d& X_G_F) const {
  Plane out;
  out.normal = X_G_F.linear() * normal;
  // A point of the plane: -offset * normal.
  const Eigen::Vector3d p_G = X_G_F * (-offset * normal);
  out.offset = -out.normal.dot(p_G);
  return out;
}

std::string TableStatusName(TableStatus status) {
  switch (status) {
    case TableStatus::kFound:
      return "found";
    case TableStatus::kNoValidPoints:
      return "no valid points";
    case TableStatus::kNoPlane:
      return "no plane";
  }
  return "unknown";
}

void TableFinderParams::Validate() const {
  const auto bad = [](const std::string& what) {
    throw std::invalid_argument("TableFinderParams: " + what);
  };
  if (up && (!up->allFinite() || up->norm() < 1e-9)) bad("up must be finite and non-zero");
  if (!(max_tilt_rad >= 0.0 && max_tilt_rad <= M_PI / 2)) bad("max_tilt_rad must be in [0, pi/2]");
  if (!(max_normal_angle_rad > 0.0 && max_normal_angle_rad <= M_PI / 2)) {
    bad("max_normal_angle_rad must be in (0, pi/2]");
  }
  if (!(inlier_distance_m >= 0.0 && std::isfinite(inlier_distance_m)) ||
      !(inlier_sigmas >= 0.0 && std::isfinite(inlier_sigmas)) ||
      inlier_distance_m + inlier_sigmas <= 0.0 || !(label_distance_factor >= 1.0) ||
      !std::isfinite(label_distance_factor)) {
    bad("inlier_distance_m and inlier_sigmas must be >= 0, not both 0, and "
        "label_distance_factor >= 1");
  }
  if (ransac_iterations < 1 || ransac_subsample < 3 || refinement_iterations < 0) {
    bad("ransac_iterations >= 1, ransac_subsample >= 3, refinement_iterations >= 0 required");
  }
  if (min_samples < 3 || !(min_sample_fraction >= 0.0 && min_sample_fraction <= 1.0) ||
      !(min_area_m2 >= 0.0) || !(min_piece_fraction >= 0.0 && min_piece_fraction <= 1.0) ||
      !(label_hull_margin_m >= 0.0)) {
    bad("min_samples >= 3, the fractions in [0, 1], min_area_m2 and label_hull_margin_m >= 0 "
        "required");
  }
}

std::optional<TableSamples> FindTableInSamples(const SurfaceSamples& s,
                                               const TableFinderParams& params,
                                               const NoiseModel& noise,
                                               const std::optional<Eigen::Vector3d>& up_sensor) {
  params.Validate();
  std::optional<Eigen::Vector3d> up;
  if (up_sensor) up = up_sensor->normalized();
  const double cos_normal = std::cos(params.max_normal_angle_rad);
  const double cos_tilt = std::cos(params.max_tilt_rad);
  const double cos_prefilter =
      std::cos(std::min(M_PI / 2, params.max_tilt_rad + params.max_normal_angle_rad));

  std::size_t valid_count = 0;
  const std::vector<std::uint32_t> candidates = PlaneCandidates(s, up, cos_prefilter, valid_count);
  if (candidates.size() < static_cast<std::size_t>(std::max(params.min_samples, 3))) {
    return std::nullopt;
  }

  InlierTest is_inlier{s, std::vector<float>(s.size(), 0.0f)};
  for (std::uint32_t i : candidates) {
    is_inlier.tolerance[i] = static_cast<float>(params.InlierDistance(s.range[i], noise));
  }
  const float cos_normal_f = static_cast<float>(cos_normal);
  const std::optional<Plane> best =
      RansacPlane(s, candidates, is_inlier, params, up, cos_tilt, cos_normal_f);
  if (!best) return std::nullopt;

  Plane plane = *best;
  const std::vector<std::uint32_t> inliers =
      RefinePlane(s, candidates, is_inlier, params, up, cos_tilt, cos_normal_f, plane);

  TableSamples table;
  if (!SelectTablePieces(s, inliers, params, valid_count, table)) return std::nullopt;
  if (!MeasureExtent(s, plane, params, table)) return std::nullopt;
  return table;
}

Table MakeTable(const TableSamples& found, const Eigen::Isometry3d& X_work_sensor) {
  Table t;
  const Plane& ps = found.plane_sensor;
  t.plane = ps.TransformedBy(X_work_sensor);
  t.up = t.plane.normal;
  t.height_m = -t.plane.offset;
  const auto to_3d = [&](const Eigen::Vector2d& q) {
    return Eigen::Vector3d(q.x() * found.axis_u + q.y() * found.axis_v - ps.offset * ps.normal);
  };
  t.hull.reserve(found.hull_uv.size());
  for (const auto& q : found.hull_uv) t.hull.push_back(X_work_sensor * to_3d(q));
  t.area_m2 = PolygonArea(found.hull_uv);
  // The sensor sits at the origin of the sensor frame; its projection on the plane is (0, 0).
  const std::size_t n = found.hull_uv.size();
  std::size_t front = 0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    const double d =
        DistanceToSegment(Eigen::Vector2d::Zero(), found.hull_uv[i], found.hull_uv[(i + 1) % n]);
    if (d < best) {
      best = d;
      front = i;
    }
  }
  t.front_edge = {t.hull[front], t.hull[(front + 1) % n]};
  t.centroid = X_work_sensor * found.centroid_sensor;

  Eigen::Vector3d x = t.front_edge[1] - t.front_edge[0];
  x -= x.dot(t.up) * t.up;
  if (x.norm() < 1e-9) x = X_work_sensor.linear() * found.axis_u;
  x.normalize();
  Eigen::Vector3d y = t.up.cross(x);
  const Eigen::Vector3d sensor = X_work_sensor.translation();
  if (y.dot(t.centroid - sensor) < 0.0) {
    x = -x;
    y = -y;
  }
  t.X_F_table.linear().col(0) = x;
  t.X_F_table.linear().col(1) = y;
  t.X_F_table.linear().col(2) = t.up;
  t.X_F_table.translation() = t.centroid;
  return t;
}

TableResult FindTable(const worldmodel::PointCloud& cloud, const TableFinderParams& params,
                      const SamplingParams& sampling, WorkFrame frame) {
  const auto start = std::chrono::steady_clock::now();
  params.Validate();
  const SurfaceSamples samples = SampleSurface(cloud, sampling);
  TableResult result;
  const auto finish = [&]() {
    result.elapsed_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return result;
  };
  if (std::none_of(samples.valid.begin(), samples.valid.end(), [](std::uint8_t v) { return v; })) {
    result.status = TableStatus::kNoValidPoints;
    return finish();
  }
  const Eigen::Isometry3d X_work_sensor =
      frame == WorkFrame::kBase ? cloud.X_base_sensor : Eigen::Isometry3d::Identity();
  std::optional<Eigen::Vector3d> up_sensor;
  if (params.up) up_sensor = X_work_sensor.linear().transpose() * params.up->normalized();
  const std::optional<TableSamples> found =
      FindTableInSamples(samples, params, sampling.noise, up_sensor);
  if (!found) {
    result.status = TableStatus::kNoPlane;
    return finish();
  }
  result.status = TableStatus::kFound;
  result.table = MakeTable(*found, X_work_sensor);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (samples.sample_of_point[i] < 0) continue;
    const Eigen::Vector3d p = cloud.points[i].cast<double>();
    const double tolerance =
        params.label_distance_factor * params.InlierDistance(p.norm(), sampling.noise);
    if (std::abs(found->plane_sensor.SignedDistance(p)) > tolerance) continue;
    if (!InConvexPolygon(found->hull_uv, found->Project(p), params.label_hull_margin_m)) continue;
    result.inliers.push_back(static_cast<std::uint32_t>(i));
  }
  return finish();
}

}  // namespace pickplace::segmentation
