#include "pipeline/perception.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <cmath>
#include <limits>

#include "pipeline/cloud_thinning.h"

namespace pickplace::pipeline {
namespace {

using Clock = std::chrono::steady_clock;

double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// Crops a cloud to the box of base_link in one pass: points outside become NaN in `cropped`
// (organized clouds keep their grid), and the kept points are appended to `p_base` in base_link
// for the map. Both buffers are reused from frame to frame. Returns the number of finite points
// of the input.
std::size_t Crop(const worldmodel::PointCloud& cloud, const PerceptionParams& p,
                 worldmodel::PointCloud& cropped, std::vector<Eigen::Vector3d>& p_base) {
  cropped = cloud;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::size_t kept = p_base.size();
  p_base.resize(kept + cloud.size());
  const Eigen::Matrix3d R = cloud.X_base_sensor.linear();
  const Eigen::Vector3d t = cloud.X_base_sensor.translation();
  const Eigen::Vector3d& lo = p.crop_min;
  const Eigen::Vector3d& hi = p.crop_max;
  std::size_t finite_in = 0;
  for (auto& q : cropped.points) {
    if (!q.allFinite()) continue;
    ++finite_in;
    const Eigen::Vector3d b = R * q.cast<double>() + t;
    if (b.x() < lo.x() || b.y() < lo.y() || b.z() < lo.z() || b.x() > hi.x() || b.y() > hi.y() ||
        b.z() > hi.z()) {
      q = Eigen::Vector3f(nan, nan, nan);
    } else {
      p_base[kept++] = b;
    }
  }
  p_base.resize(kept);
  return finite_in;
}

// Distance of the nearest finite point from base_link's origin (metres; infinity without one).
double NearestFinite(const worldmodel::PointCloud& cloud) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.points[i].allFinite()) best = std::min(best, cloud.PointInBase(i).norm());
  }
  return best;
}

}  // namespace

Perception::Perception(PerceptionParams params) : params_(std::move(params)) {
  if (!(params_.crop_min.array() < params_.crop_max.array()).all()) {
    throw std::invalid_argument("perception: crop_min must be below crop_max on every axis");
  }
}

PerceptionResult Perception::Update(const SensorFrame& frame) {
  const auto t0 = Clock::now();
  frame.stereo.Validate();
  std::vector<std::string> input_notes;
  // An oversized cloud is thinned first; `thinned_` is reused for both clouds.
  const auto thin = [&](const worldmodel::PointCloud& cloud, std::size_t max_points,
                        const char* what) -> std::pair<const worldmodel::PointCloud*, std::size_t> {
    if (cloud.size() <= max_points) return {&cloud, 1};
    const std::size_t k = ThinCloud(cloud, max_points, thinned_);
    input_notes.push_back(std::string("the ") + what + " cloud has " +
                          std::to_string(cloud.size()) + " points, more than " +
                          std::to_string(max_points) + ": thinned to every " +
                          (k == 2   ? "2nd"
                           : k == 3 ? "3rd"
                                    : std::to_string(k) + "th") +
                          (cloud.organized() ? " row and column (" : " point (") +
                          std::to_string(thinned_.size()) + " points) to bound time and memory");
    return {&thinned_, k};
  };
  if (frame.laser) {
    frame.laser->Validate();
    if (!last_laser_) last_laser_.emplace();
    last_laser_base_.clear();
    const auto laser = thin(*frame.laser, params_.max_laser_points, "laser");
    Crop(*laser.first, params_, *last_laser_, last_laser_base_);
  }
  // One buffer of points in base_link: the kept stereo points, then the last sweep's. The cabinet
  // fit takes all of them, the stereo layer the first part.
  points_base_.clear();
  const auto stereo_in = thin(frame.stereo, params_.max_stereo_points, "stereo");
  const std::size_t stereo_finite = Crop(*stereo_in.first, params_, stereo_, points_base_);
  const std::size_t stereo_kept = points_base_.size();
  points_base_.insert(points_base_.end(), last_laser_base_.begin(), last_laser_base_.end());
  const auto t1 = Clock::now();

  PerceptionResult r{
      worldmodel::WorldModel{{}, {}, {}, worldmodel::CollisionMap(params_.collision_map), {}},
      {},
      {}};
  r.segmentation = segmentation::SegmentScene(stereo_, last_laser_ ? &*last_laser_ : nullptr,
                                              params_.segmenter, previous_objects_, &points_base_);
  r.world.table = r.segmentation.table;
  r.world.cabinet = r.segmentation.cabinet;
  r.world.objects = r.segmentation.objects;
  r.world.notes = r.segmentation.notes;
  r.stereo_thinning = stereo_in.second;
  if (stereo_finite > 0 && stereo_kept == 0) {
    char where[160];
    std::snprintf(where, sizeof where,
                  " (x %.1f..%.1f, y %.1f..%.1f, z %.1f..%.1f m of base_link; the nearest is "
                  "%.1f m from the robot)",
                  params_.crop_min.x(), params_.crop_max.x(), params_.crop_min.y(),
                  params_.crop_max.y(), params_.crop_min.z(), params_.crop_max.z(),
                  NearestFinite(*stereo_in.first));
    r.world.notes.insert(r.world.notes.begin(),
                         "no table in view: all " + std::to_string(stereo_finite) +
                             " stereo points lie outside the workspace" + where +
                             "; is the cloud's VIEWPOINT its sensor pose in base_link (a "
                             "camera-frame cloud belongs to `pickplace segment`)?");
  }
  if (r.world.table) {
    last_table_ = r.world.table;
    last_cabinet_ = r.world.cabinet;
  } else if (last_table_ && params_.keep_unseen_furniture) {
    r.world.table = last_table_;
    r.world.cabinet = last_cabinet_;
    r.world.notes.push_back(std::string("the table") + (last_cabinet_ ? " and cabinet" : "") +
                            " of the last frame that found them are kept");
  }
  r.world.notes.insert(r.world.notes.end(), input_notes.begin(), input_notes.end());
  if (!last_laser_) r.world.notes.push_back("no laser sweep yet: the laser layer is empty");
  const auto t2 = Clock::now();

  auto& map = r.world.collision_map;
  map.SetKnownObjects(worldmodel::KnownObjectsOf(r.world));
  map.SetStereoPoints(points_base_.data(), stereo_kept);
  if (last_laser_) map.SetLaserPoints(last_laser_base_, last_laser_->X_base_sensor.translation());
  const auto t3 = Clock::now();
  previous_objects_ = r.world.objects;
  r.timings = {Ms(t0, t1), Ms(t1, t2), Ms(t2, t3), Ms(t0, t3)};
  return r;
}

bool TuneAllocatorForRepeatedFrames() {
#if defined(__GLIBC__)
  // 256 MB: above any buffer an update allocates, so none is mmapped (and unmapped) per frame;
  // freed memory stays in the heap for the next frame instead of being trimmed.
  const bool mmap_ok = mallopt(M_MMAP_THRESHOLD, 256 << 20) == 1;
  const bool trim_ok = mallopt(M_TRIM_THRESHOLD, 512 << 20) == 1;
  return mmap_ok && trim_ok;
#else
  return false;
#endif
}

}  // namespace pickplace::pipeline
