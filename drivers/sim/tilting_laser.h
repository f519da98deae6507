#pragma once

#include <cstdint>

#include <Eigen/Geometry>

#include "drivers/sim/raycaster.h"
#include "drivers/sim/simulated_cloud.h"

namespace pickplace::drivers::sim {

/// The tilting-laser model: a Hokuyo UTM-30LX-class scanner on the PR2's laser_tilt_mount_link,
/// swept about the mount's y axis.
struct LaserParams {
  double fan_deg = 270.0;   ///< field of view of one scan, centred on the mount's +x
  double step_deg = 0.25;   ///< angle between beams
  double tilt_min = -0.35;  ///< sweep from this tilt (radians, positive looks down) ...
  double tilt_max = 1.05;   ///< ... to this one
  int scans = 100;          ///< scans per sweep
  double sweep_duration_s = 1.0;
  double range_noise_m = 0.01;  ///< one standard deviation
  double min_range_m = 0.1;
  double max_range_m = 30.0;
  /// Beams meeting a surface with |cos(incidence)| below this return nothing.
  double drop_cos = 0.03;
};

/// One assembled sweep: an unorganized cloud of the returns, expressed in the laser mount's
/// frame at mid-sweep (frame_id "laser_tilt_mount_link"); its X_base_sensor is that frame's pose
/// in base_link. `X_world_base` places base_link in the raycaster's world.
SimulatedCloud SimulateLaserSweep(const Raycaster& world, const Eigen::Isometry3d& X_world_base,
                                  double torso_m, const LaserParams& params, std::uint64_t seed);

}  // namespace pickplace::drivers::sim
