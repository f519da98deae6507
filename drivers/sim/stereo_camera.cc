#include "drivers/sim/stereo_camera.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>

#include "drivers/sim/hash_noise.h"

namespace pickplace::drivers::sim {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

std::uint8_t Shade(std::uint8_t base, double shading, double noise) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(base * shading + noise), 0L, 255L));
}

}  // namespace

SimulatedCloud SimulateStereo(const Raycaster& world, const Eigen::Isometry3d& X_world_optical,
                              const Eigen::Isometry3d& X_base_optical, int table_solid,
                              const StereoParams& params, std::uint64_t seed) {
  const auto& K = params.intrinsics;
  const std::size_t n = static_cast<std::size_t>(K.width) * K.height;
  SimulatedCloud out;
  out.cloud.width = K.width;
  out.cloud.height = K.height;
  out.cloud.points.assign(n, Eigen::Vector3f(kNaN, kNaN, kNaN));
  out.cloud.colours.assign(n, worldmodel::Rgb{0, 0, 0});
  out.cloud.X_base_sensor = X_base_optical;
  out.cloud.frame_id = "narrow_stereo_optical_frame";
  out.truth_solid.assign(n, kNoReturn);
  out.truth_stray.assign(n, 0);
  out.noise_sigma_m.assign(n, 0.0f);

  const Eigen::Vector3d origin = X_world_optical.translation();
  const Eigen::Matrix3d R = X_world_optical.linear();
  const Eigen::Vector3d right_origin =
      X_world_optical * worldmodel::NarrowStereoRightCameraOffset();
  const double fb = K.focal_px * K.baseline_m;
  const auto& solids = world.solids();

  auto render_rows = [&](int row_begin, int row_end) {
    for (int v = row_begin; v < row_end; ++v) {
      for (int u = 0; u < K.width; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * K.width + u;
        HashNoise rng(seed, i);
        const Eigen::Vector3d ray_optical((u - K.cx) / K.focal_px, (v - K.cy) / K.focal_px, 1.0);
        const Eigen::Vector3d dir = (R * ray_optical).normalized();
        const auto hit =
            world.Cast(origin, dir, params.max_range_m * ray_optical.norm(), params.min_range_m);
        if (!hit) continue;
        const double cos_incidence = std::abs(hit->normal.dot(dir));
        if (cos_incidence < params.keep_cos) {
          const double keep =
              (cos_incidence - params.drop_cos) / (params.keep_cos - params.drop_cos);
          if (rng.Uniform() >= keep) continue;
        }
        const Eigen::Vector3d p_world = origin + hit->range_m * dir;
        const double depth = hit->range_m / ray_optical.norm();
        if (params.require_right_camera) {
          // The right camera must see the point inside its image and unoccluded.
          const double u_right = u - fb / depth;
          if (u_right < 0.0) continue;
          if (world.SegmentBlocked(right_origin, p_world, 2e-3)) continue;
        }
        const double sigma = depth * depth * params.disparity_noise_px / fb;
        double noisy_depth = depth + sigma * rng.Gaussian();
        bool stray = false;
        if (hit->solid == table_solid && hit->normal.z() > 0.9 &&
            rng.Uniform() < params.stray_fraction) {
          // A false match floating above the table top, on the same pixel's ray.
          const double h = rng.Uniform(params.stray_min_height_m, params.stray_max_height_m);
          const double dt = h / std::max(1e-6, -dir.z());
          noisy_depth = (hit->range_m - dt) / ray_optical.norm();
          stray = true;
        }
        out.cloud.points[i] = (ray_optical * noisy_depth).cast<float>();
        out.truth_solid[i] = hit->solid;
        out.truth_stray[i] = stray ? 1 : 0;
        out.noise_sigma_m[i] = static_cast<float>(sigma * ray_optical.norm());
        const worldmodel::Rgb base =
            hit->solid >= 0 ? solids[hit->solid].colour : worldmodel::Rgb{110, 110, 115};
        const double shading = 0.55 + 0.45 * cos_incidence;
        out.cloud.colours[i] = {Shade(base.r, shading, params.colour_noise * rng.Gaussian()),
                                Shade(base.g, shading, params.colour_noise * rng.Gaussian()),
                                Shade(base.b, shading, params.colour_noise * rng.Gaussian())};
      }
    }
  };

  const int threads = std::clamp(params.threads, 1, 16);
  if (threads == 1) {
    render_rows(0, K.height);
  } else {
    std::vector<std::thread> pool;
    const int rows_per = (K.height + threads - 1) / threads;
    for (int t = 0; t < threads; ++t) {
      const int b = t * rows_per;
      const int e = std::min(K.height, b + rows_per);
      if (b < e) pool.emplace_back(render_rows, b, e);
    }
    for (auto& th : pool) th.join();
  }
  return out;
}

}  // namespace pickplace::drivers::sim
