#include "pipeline/perception.h"

#include <chrono>
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <cmath>
#include <limits>

namespace pickplace::pipeline {
namespace {

using Clock = std::chrono::steady_clock;

double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// A cloud cropped to the box of base_link, in one pass: points outside become NaN (organized
// clouds keep their grid), and the kept points are also returned in base_link for the map.
struct Cropped {
  worldmodel::PointCloud cloud;
  std::vector<Eigen::Vector3d> p_base;
  std::size_t finite_in = 0;
};

Cropped Crop(const worldmodel::PointCloud& cloud, const PerceptionParams& p) {
  Cropped out{cloud, {}, 0};
  const float nan = std::numeric_limits<float>::quiet_NaN();
  out.p_base.reserve(cloud.size());
  const Eigen::Isometry3d& X = cloud.X_base_sensor;
  for (auto& q : out.cloud.points) {
    if (!q.allFinite()) continue;
    ++out.finite_in;
    const Eigen::Vector3d b = X * q.cast<double>();
    if ((b.array() < p.crop_min.array()).any() || (b.array() > p.crop_max.array()).any()) {
      q = Eigen::Vector3f(nan, nan, nan);
    } else {
      out.p_base.push_back(b);
    }
  }
  return out;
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
  if (frame.laser) {
    frame.laser->Validate();
    Cropped laser = Crop(*frame.laser, params_);
    last_laser_ = std::move(laser.cloud);
    last_laser_base_ = std::move(laser.p_base);
  }
  Cropped stereo = Crop(frame.stereo, params_);
  const auto t1 = Clock::now();

  PerceptionResult r{
      worldmodel::WorldModel{{}, {}, {}, worldmodel::CollisionMap(params_.collision_map), {}},
      {},
      {}};
  // The cabinet fit takes the stereo and laser points in base_link, which the crop has already.
  std::vector<Eigen::Vector3d> points_base = stereo.p_base;
  points_base.insert(points_base.end(), last_laser_base_.begin(), last_laser_base_.end());
  r.segmentation = segmentation::SegmentScene(stereo.cloud, last_laser_ ? &*last_laser_ : nullptr,
                                              params_.segmenter, previous_objects_, &points_base);
  r.world.table = r.segmentation.table;
  r.world.cabinet = r.segmentation.cabinet;
  r.world.objects = r.segmentation.objects;
  r.world.notes = r.segmentation.notes;
  if (stereo.finite_in > 0 && stereo.p_base.empty()) {
    r.world.notes.insert(r.world.notes.begin(),
                         "all " + std::to_string(stereo.finite_in) +
                             " stereo points lie outside the crop box in base_link: is the "
                             "cloud's VIEWPOINT its sensor pose in base_link (a camera-frame "
                             "cloud belongs to `pickplace segment`)?");
  }
  if (!last_laser_) r.world.notes.push_back("no laser sweep yet: the laser layer is empty");
  const auto t2 = Clock::now();

  auto& map = r.world.collision_map;
  map.SetKnownObjects(worldmodel::KnownObjectsOf(r.world));
  map.SetStereoPoints(stereo.p_base);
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
