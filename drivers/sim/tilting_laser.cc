#include "drivers/sim/tilting_laser.h"

#include <cmath>
#include <stdexcept>

#include "drivers/sim/hash_noise.h"
#include "worldmodel/robot/pr2_model.h"

namespace pickplace::drivers::sim {

SimulatedCloud SimulateLaserSweep(const Raycaster& world, const Eigen::Isometry3d& X_world_base,
                                  double torso_m, const LaserParams& params, std::uint64_t seed) {
  if (params.scans < 1 || !(params.step_deg > 0.0) || !(params.fan_deg > 0.0)) {
    throw std::invalid_argument("laser: scans, step and fan must be positive");
  }
  const int beams = static_cast<int>(std::floor(params.fan_deg / params.step_deg + 1e-9)) + 1;
  const double first = -0.5 * params.fan_deg * M_PI / 180.0;
  const double step = params.step_deg * M_PI / 180.0;
  const double tilt_mid = 0.5 * (params.tilt_min + params.tilt_max);
  const Eigen::Isometry3d X_base_mid = worldmodel::LaserTiltMountPose(torso_m, tilt_mid);
  const Eigen::Isometry3d X_mid_base = X_base_mid.inverse();

  SimulatedCloud out;
  out.cloud.X_base_sensor = X_base_mid;
  out.cloud.frame_id = "laser_tilt_mount_link";
  out.cloud.stamp_s = 0.5 * params.sweep_duration_s;
  for (int s = 0; s < params.scans; ++s) {
    const double tilt = params.scans == 1 ? tilt_mid
                                          : params.tilt_min + (params.tilt_max - params.tilt_min) *
                                                                  s / (params.scans - 1);
    const Eigen::Isometry3d X_base_mount = worldmodel::LaserTiltMountPose(torso_m, tilt);
    const Eigen::Isometry3d X_world_mount = X_world_base * X_base_mount;
    const Eigen::Vector3d origin = X_world_mount.translation();
    for (int b = 0; b < beams; ++b) {
      HashNoise rng(seed, static_cast<std::uint64_t>(s) * beams + b);
      const double a = first + b * step;
      const Eigen::Vector3d dir_mount(std::cos(a), std::sin(a), 0.0);
      const Eigen::Vector3d dir = X_world_mount.linear() * dir_mount;
      const auto hit = world.Cast(origin, dir, params.max_range_m, params.min_range_m);
      if (!hit) continue;
      if (std::abs(hit->normal.dot(dir)) < params.drop_cos) continue;
      const double range = hit->range_m + params.range_noise_m * rng.Gaussian();
      const Eigen::Vector3d p_base = X_base_mount * (range * dir_mount);
      out.cloud.points.push_back((X_mid_base * p_base).cast<float>());
      out.truth_solid.push_back(hit->solid);
      out.truth_stray.push_back(0);
      out.noise_sigma_m.push_back(static_cast<float>(params.range_noise_m));
    }
  }
  out.cloud.width = static_cast<std::uint32_t>(out.cloud.points.size());
  out.cloud.height = 1;
  return out;
}

}  // namespace pickplace::drivers::sim
