#pragma once

#include <cstdint>

#include <Eigen/Geometry>

#include "drivers/sim/raycaster.h"
#include "drivers/sim/simulated_cloud.h"
#include "worldmodel/robot/pr2_model.h"

namespace pickplace::drivers::sim {

/// The narrow-stereo model. Defaults follow the PR2's textured narrow stereo: 640 x 480,
/// 772.5 px focal length, 9 cm baseline.
struct StereoParams {
  worldmodel::NarrowStereoIntrinsics intrinsics;
  /// Disparity noise (pixels, one standard deviation); depth noise is z^2 / (f b) times this.
  double disparity_noise_px = 0.15;
  double min_range_m = 0.3;
  double max_range_m = 3.0;
  /// Grazing-angle holes: a surface seen with |cos(incidence)| >= keep_cos always matches,
  /// below drop_cos never, linearly in between.
  double keep_cos = 0.35;
  double drop_cos = 0.10;
  /// Both cameras must see a point for stereo to match it (occlusion shadows at depth edges).
  bool require_right_camera = true;
  /// Fraction of table-top pixels that give a stray point floating above the table, and the
  /// height range (metres) of those points above the table top.
  double stray_fraction = 0.004;
  double stray_min_height_m = 0.005;
  double stray_max_height_m = 0.025;
  /// Colour: Lambertian shading from a light at the camera plus Gaussian noise (8-bit levels).
  double colour_noise = 4.0;
  /// Worker threads (the output does not depend on it).
  int threads = 2;
};

/// One organized narrow-stereo frame (XYZRGB, NaN where stereo matched nothing) in the left
/// optical frame. `X_world_optical` places the camera in the raycaster's world; the cloud's
/// X_base_sensor is set to `X_base_optical` and frame_id to "narrow_stereo_optical_frame".
/// `table_solid` is the index of the table top among the raycaster's solids (-1: no strays).
SimulatedCloud SimulateStereo(const Raycaster& world, const Eigen::Isometry3d& X_world_optical,
                              const Eigen::Isometry3d& X_base_optical, int table_solid,
                              const StereoParams& params, std::uint64_t seed);

}  // namespace pickplace::drivers::sim
