#include "drivers/ros/sim_scans.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "drivers/ros/cloud_conversions.h"
#include "drivers/ros/pr2_tf.h"
#include "worldmodel/robot/pr2_model.h"

namespace pickplace::drivers::ros1 {

std::vector<ScanLine> SweepToScanLines(const worldmodel::PointCloud& sweep, double torso_m,
                                       const sim::LaserParams& params, double start_s) {
  if (params.scans < 1 || !(params.step_deg > 0.0) || !(params.fan_deg > 0.0)) {
    throw std::invalid_argument("laser: scans, step and fan must be positive");
  }
  const int beams = static_cast<int>(std::floor(params.fan_deg / params.step_deg + 1e-9)) + 1;
  const double first = -0.5 * params.fan_deg * M_PI / 180.0;
  const double step = params.step_deg * M_PI / 180.0;
  const double tilt_mid = 0.5 * (params.tilt_min + params.tilt_max);
  const double inf = std::numeric_limits<double>::infinity();

  std::vector<ScanLine> lines(params.scans);
  std::vector<Eigen::Isometry3d> X_mount_sweep(params.scans);
  for (int s = 0; s < params.scans; ++s) {
    const double tilt = params.scans == 1 ? tilt_mid
                                          : params.tilt_min + (params.tilt_max - params.tilt_min) *
                                                                  s / (params.scans - 1);
    lines[s].tilt = tilt;
    X_mount_sweep[s] =
        worldmodel::LaserTiltMountPose(torso_m, tilt).inverse() * sweep.X_base_sensor;
    auto& m = lines[s].scan;
    m.header.frame_id = kLaserFrame;
    m.header.stamp = ToRosTime(
        start_s + (params.scans == 1 ? 0.0 : params.sweep_duration_s * s / (params.scans - 1)));
    m.angle_min = static_cast<float>(first);
    m.angle_increment = static_cast<float>(step);
    m.angle_max = static_cast<float>(first + (beams - 1) * step);
    m.time_increment = 0.0f;  // the model casts a scan's beams at one tilt
    m.scan_time = static_cast<float>(params.sweep_duration_s / params.scans);
    m.range_min = static_cast<float>(std::max(0.0, params.min_range_m - 5 * params.range_noise_m));
    m.range_max = static_cast<float>(params.max_range_m + 5 * params.range_noise_m);
    m.ranges.assign(beams, static_cast<float>(inf));
  }
  // The returns come scan by scan; start each search at the previous point's scan.
  int s = 0;
  for (std::size_t i = 0; i < sweep.size(); ++i) {
    const Eigen::Vector3d p = sweep.points[i].cast<double>();
    if (!p.allFinite()) continue;
    int best = -1;
    double best_z = inf;
    for (int k = 0; k < params.scans; ++k) {
      const int c = (s + k) % params.scans;
      const double z = std::abs((X_mount_sweep[c] * p).z());
      if (z < best_z) {
        best_z = z;
        best = c;
      }
      if (z < 1e-4) break;
    }
    const Eigen::Vector3d q = X_mount_sweep[best] * p;
    const double range = q.norm();
    // Float storage of the sweep: about 1e-6 relative; a scan plane misses by far more.
    if (best_z > 1e-5 * std::max(1.0, range) + 1e-5) {
      throw std::invalid_argument("laser sweep point " + std::to_string(i) +
                                  " lies in no scan plane (" + std::to_string(best_z) +
                                  " m off): not a simulated sweep with these parameters");
    }
    s = best;
    const int b = static_cast<int>(std::lround((std::atan2(q.y(), q.x()) - first) / step));
    if (b < 0 || b >= beams) {
      throw std::invalid_argument("laser sweep point " + std::to_string(i) +
                                  " lies outside the scanner's fan");
    }
    lines[best].scan.ranges[b] = static_cast<float>(range);
  }
  return lines;
}

}  // namespace pickplace::drivers::ros1
