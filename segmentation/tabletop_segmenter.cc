#include "segmentation/tabletop_segmenter.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "segmentation/geometry_2d.h"

namespace pickplace::segmentation {
namespace {

using Clock = std::chrono::steady_clock;

double Ms(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

Eigen::Isometry3d WorkFromSensor(const worldmodel::PointCloud& cloud, WorkFrame frame) {
  return frame == WorkFrame::kBase ? cloud.X_base_sensor : Eigen::Isometry3d::Identity();
}

// A known table (work frame) in terms of the samples (sensor frame).
TableSamples TableInSamples(const SurfaceSamples& s, const Table& table,
                            const Eigen::Isometry3d& X_work_sensor,
                            const SegmentationParams& params) {
  if (table.hull.size() < 3 || !table.up.allFinite() || std::abs(table.up.norm() - 1.0) > 1e-6) {
    throw std::invalid_argument(
        "SegmentOnTable: the table needs a unit up vector and a hull of at least 3 vertices");
  }
  const Eigen::Isometry3d X_sensor_work = X_work_sensor.inverse();
  TableSamples t;
  t.plane_sensor = table.plane.TransformedBy(X_sensor_work);
  const Eigen::Vector3d& n = t.plane_sensor.normal;
  Eigen::Vector3d u = Eigen::Vector3d::UnitX() - n.x() * n;
  if (u.norm() < 1e-3) u = Eigen::Vector3d::UnitY() - n.y() * n;
  t.axis_u = u.normalized();
  t.axis_v = n.cross(t.axis_u);
  std::vector<Eigen::Vector2d> uv;
  for (const auto& p : table.hull) uv.push_back(t.Project(X_sensor_work * p));
  t.hull_uv = ConvexHull2d(uv);
  t.centroid_sensor = X_sensor_work * table.centroid;
  t.is_table.assign(s.size(), 0);
  const double cos_normal = std::cos(params.table.max_normal_angle_rad);
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!s.valid[i] || !s.normal[i].allFinite()) continue;
    const Eigen::Vector3d p = s.position[i].cast<double>();
    if (std::abs(t.plane_sensor.SignedDistance(p)) >
        params.table.InlierDistance(s.range[i], params.sampling.noise)) {
      continue;
    }
    if (std::abs(s.normal[i].cast<double>().dot(n)) < cos_normal) continue;
    if (!InConvexPolygon(t.hull_uv, t.Project(p))) continue;
    t.is_table[i] = 1;
    ++t.table_samples;
  }
  return t;
}

// Per-point labels from per-sample ids (objects, or parts).
std::vector<std::uint32_t> LabelPoints(const worldmodel::PointCloud& cloud, const SurfaceSamples& s,
                                       const TableSamples& found,
                                       const std::vector<std::int32_t>& object_of_sample,
                                       const SegmentationParams& params) {
  // Per-point labels: a point takes its sample's object when it lies near that sample (a block
  // straddling an edge may hold background points too), else the object of the nearest nearby
  // sample, else the table when it lies within the (wider) labelling band of the plane, inside
  // the hull.
  const Plane& plane = found.plane_sensor;
  std::vector<std::uint32_t> labels(cloud.size(), kUnassignedLabel);
  const NoiseModel& noise = params.sampling.noise;
  // Per sample (the points of a block are within millimetres of each other): the tolerances,
  // and whether the sample lies inside the table's hull (-1: not yet known).
  std::vector<float> tolerance_of(s.size()), jump_of(s.size());
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (!s.valid[k]) continue;
    tolerance_of[k] = static_cast<float>(params.table.InlierDistance(s.range[k], noise));
    jump_of[k] = static_cast<float>(s.MaxJump(s.range[k], noise));
  }
  std::vector<std::int8_t> in_hull(s.size(), -1);
  const Eigen::Vector3f normal_f = plane.normal.cast<float>();
  const float offset_f = static_cast<float>(plane.offset);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const std::int32_t k = s.sample_of_point[i];
    if (k < 0 || !s.valid[k]) continue;
    const Eigen::Vector3f& p = cloud.points[i];
    const float h = normal_f.dot(p) + offset_f;
    const float tolerance = tolerance_of[k];
    const float band = static_cast<float>(params.table.label_distance_factor) * tolerance;
    if (h < -band) continue;
    const float jump = jump_of[k];
    std::int32_t object = -1;
    if (object_of_sample[k] >= 0 && (s.position[k] - p).norm() <= jump) {
      object = object_of_sample[k];
    } else if (s.organized && h > tolerance) {
      const int W = s.grid_width, H = s.grid_height;
      const int r = k / W, c = k % W;
      float best = jump;
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          const int rr = r + dr, cc = c + dc;
          if (rr < 0 || cc < 0 || rr >= H || cc >= W) continue;
          const std::size_t j = static_cast<std::size_t>(rr) * W + cc;
          if (object_of_sample[j] < 0) continue;
          const float d = (s.position[j] - p).norm();
          if (d <= best) {
            best = d;
            object = object_of_sample[j];
          }
        }
      }
    }
    if (object >= 0) {
      labels[i] = kFirstObjectLabel + static_cast<std::uint32_t>(object);
    } else if (h <= band) {
      if (in_hull[k] < 0) {
        // The table's own samples made the hull.
        in_hull[k] = found.is_table[k] ||
                     InConvexPolygon(found.hull_uv, found.Project(s.position[k].cast<double>()),
                                     params.table.label_hull_margin_m);
      }
      if (in_hull[k]) labels[i] = kTableLabel;
    }
  }
  return labels;
}

// Labels every input point, builds the objects and fits their shapes.
void Finish(const worldmodel::PointCloud& cloud, const SurfaceSamples& s, const TableSamples& found,
            const Table& table, const Eigen::Isometry3d& X_work_sensor,
            const SegmentationParams& params, SegmentationResult& result, Clock::time_point t0) {
  const Clock::time_point t_objects = Clock::now();
  result.diagnostics =
      SegmentObjectsInSamples(s, found, params.table, params.objects, params.sampling.noise);
  const std::vector<std::int32_t>& object_of_sample = result.diagnostics.object_of_sample;
  const Clock::time_point t_labels = Clock::now();
  result.timings.objects_ms = Ms(t_objects, t_labels);

  result.labels = LabelPoints(cloud, s, found, object_of_sample, params);
  if (params.objects.report_parts && !result.diagnostics.part_of_sample.empty()) {
    result.part_labels = LabelPoints(cloud, s, found, result.diagnostics.part_of_sample, params);
  }
  const Clock::time_point t_shapes = Clock::now();
  result.timings.labels_ms = Ms(t_labels, t_shapes);

  // Objects and their shapes (fitted to the samples, which carry normals).
  const std::size_t count = result.diagnostics.count;
  result.objects.resize(count);
  std::vector<Eigen::Vector3d> colour_sum(count, Eigen::Vector3d::Zero());
  std::vector<Eigen::Vector3d> point_sum(count, Eigen::Vector3d::Zero());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const std::uint32_t l = result.labels[i];
    if (l < kFirstObjectLabel) continue;
    const std::size_t o = l - kFirstObjectLabel;
    result.objects[o].indices.push_back(static_cast<std::uint32_t>(i));
    point_sum[o] += cloud.points[i].cast<double>();
    if (cloud.has_colours()) {
      colour_sum[o] += Eigen::Vector3d(cloud.colours[i].r, cloud.colours[i].g, cloud.colours[i].b);
    }
  }
  std::vector<std::vector<Eigen::Vector3d>> positions(count), normals(count);
  for (std::size_t k = 0; k < s.size(); ++k) {
    const std::int32_t o = object_of_sample[k];
    if (o < 0) continue;
    positions[o].push_back(X_work_sensor * s.position[k].cast<double>());
    normals[o].push_back(X_work_sensor.linear() * s.normal[k].cast<double>());
  }
  for (std::size_t o = 0; o < count; ++o) {
    SegmentedObject& object = result.objects[o];
    object.label = kFirstObjectLabel + static_cast<std::uint32_t>(o);
    const double n = std::max<std::size_t>(object.indices.size(), 1);
    object.centroid = X_work_sensor * (point_sum[o] / n);
    const Eigen::Vector3d c = colour_sum[o] / n;
    if (cloud.has_colours()) {
      object.mean_colour = worldmodel::Rgb{static_cast<std::uint8_t>(std::lround(c.x())),
                                           static_cast<std::uint8_t>(std::lround(c.y())),
                                           static_cast<std::uint8_t>(std::lround(c.z()))};
    }
    object.shape = FitObjectShape(positions[o], normals[o], table, params.shapes);
    object.top_height_m = 2.0 * object.shape.box.half_extents().z();
  }
  const Clock::time_point t_end = Clock::now();
  result.timings.shapes_ms = Ms(t_shapes, t_end);
  result.timings.total_ms = Ms(t0, t_end);
}

// The parameters for a cloud: coarser sampling for an oversized organized cloud (see
// SegmentationParams::max_organized_points), with a note saying so.
SegmentationParams ForCloudSize(const worldmodel::PointCloud& cloud,
                                const SegmentationParams& params, std::vector<std::string>& notes) {
  const std::size_t max = params.max_organized_points;
  if (!cloud.organized() || max == 0 || cloud.size() <= max) return params;
  int k = static_cast<int>(std::ceil(std::sqrt(double(cloud.size()) / double(max))));
  k = std::max(1, std::min(k, 64 / std::max(1, params.sampling.grid_stride)));
  if (k == 1) return params;
  SegmentationParams p = params;
  p.sampling.grid_stride *= k;
  const int k2 = k * k;
  p.objects.convexity.min_segment_points *= k2;
  p.objects.filter.min_points *= k2;
  p.objects.appendages.max_points *= k2;
  notes.push_back("the cloud has " + std::to_string(cloud.size()) + " points, more than " +
                  std::to_string(max) + ": sampled every " +
                  std::to_string(p.sampling.grid_stride) + " x " +
                  std::to_string(p.sampling.grid_stride) + " pixels (" + std::to_string(k) +
                  " times coarser) to bound time and memory; every point is still labelled");
  return p;
}

}  // namespace

void SegmentationParams::Validate() const {
  table.Validate();
  objects.Validate();
  shapes.Validate();
  if (sampling.grid_stride < 1 || !(sampling.voxel_size_m > 0.0)) {
    throw std::invalid_argument("SegmentationParams: grid_stride >= 1 and voxel_size_m > 0");
  }
}

std::string SegmentationStatusName(SegmentationStatus status) {
  switch (status) {
    case SegmentationStatus::kOk:
      return "ok";
    case SegmentationStatus::kNoValidPoints:
      return "no valid points";
    case SegmentationStatus::kNoTable:
      return "no table";
  }
  return "unknown";
}

SegmentationResult Segment(const worldmodel::PointCloud& cloud,
                           const SegmentationParams& requested) {
  const Clock::time_point t0 = Clock::now();
  requested.Validate();
  SegmentationResult result;
  const SegmentationParams params = ForCloudSize(cloud, requested, result.notes);
  const SurfaceSamples samples = SampleSurface(cloud, params.sampling);
  const Clock::time_point t_table = Clock::now();
  result.timings.sampling_ms = Ms(t0, t_table);
  result.labels.assign(cloud.size(), kUnassignedLabel);
  if (std::none_of(samples.valid.begin(), samples.valid.end(), [](std::uint8_t v) { return v; })) {
    result.status = SegmentationStatus::kNoValidPoints;
    result.timings.total_ms = Ms(t0, Clock::now());
    return result;
  }
  const Eigen::Isometry3d X_work_sensor = WorkFromSensor(cloud, params.frame);
  std::optional<Eigen::Vector3d> up_sensor;
  if (params.table.up)
    up_sensor = X_work_sensor.linear().transpose() * params.table.up->normalized();
  const std::optional<TableSamples> found =
      FindTableInSamples(samples, params.table, params.sampling.noise, up_sensor);
  result.timings.table_ms = Ms(t_table, Clock::now());
  if (!found) {
    result.status = SegmentationStatus::kNoTable;
    result.timings.total_ms = Ms(t0, Clock::now());
    return result;
  }
  result.status = SegmentationStatus::kOk;
  result.table = MakeTable(*found, X_work_sensor);
  Finish(cloud, samples, *found, *result.table, X_work_sensor, params, result, t0);
  return result;
}

SegmentationResult SegmentOnTable(const worldmodel::PointCloud& cloud, const Table& table,
                                  const SegmentationParams& requested) {
  const Clock::time_point t0 = Clock::now();
  requested.Validate();
  std::vector<std::string> notes;
  const SegmentationParams params = ForCloudSize(cloud, requested, notes);
  const SurfaceSamples samples = SampleSurface(cloud, params.sampling);
  const double sampling_ms = Ms(t0, Clock::now());
  SegmentationResult result = SegmentOnTable(cloud, samples, table, params);
  result.notes = std::move(notes);
  result.timings.sampling_ms = sampling_ms;
  result.timings.total_ms += sampling_ms;
  return result;
}

SegmentationResult SegmentOnTable(const worldmodel::PointCloud& cloud,
                                  const SurfaceSamples& samples, const Table& table,
                                  const SegmentationParams& params) {
  const Clock::time_point t0 = Clock::now();
  params.Validate();
  if (samples.sample_of_point.size() != cloud.size()) {
    throw std::invalid_argument("SegmentOnTable: the samples were not taken from this cloud");
  }
  SegmentationResult result;
  const Clock::time_point t_table = Clock::now();
  result.labels.assign(cloud.size(), kUnassignedLabel);
  const Eigen::Isometry3d X_work_sensor = WorkFromSensor(cloud, params.frame);
  const TableSamples found = TableInSamples(samples, table, X_work_sensor, params);
  result.timings.table_ms = Ms(t_table, Clock::now());
  if (std::none_of(samples.valid.begin(), samples.valid.end(), [](std::uint8_t v) { return v; })) {
    result.status = SegmentationStatus::kNoValidPoints;
    result.timings.total_ms = Ms(t0, Clock::now());
    return result;
  }
  result.status = SegmentationStatus::kOk;
  result.table = table;
  Finish(cloud, samples, found, table, X_work_sensor, params, result, t0);
  return result;
}

}  // namespace pickplace::segmentation
