#pragma once

// Synthetic table-top clouds for the segmentation tests: boxes and cylinders on a table top,
// rendered by the project's stereo simulator (drivers/sim) from a camera looking down at the
// table, with per-point truth.

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "drivers/sim/raycaster.h"
#include "drivers/sim/stereo_camera.h"
#include "worldmodel/scene.h"

namespace pickplace::segmentation::testing {

/// A table top 1.2 m x 0.9 m, top surface at kTableTopZ, centred at (kTableX, 0) in a world whose
/// z is up (the world is base_link too).
inline constexpr double kTableTopZ = 0.75;
inline constexpr double kTableX = 0.9;

struct SyntheticScene {
  std::vector<worldmodel::Solid> solids;  ///< solids[0] is the table top
  Eigen::Isometry3d X_world_camera = Eigen::Isometry3d::Identity();
};

/// A scene with only the table top; the camera 0.6 m above the table, 0.5 m behind its front
/// edge, looking at `target` (default: the table's middle).
inline SyntheticScene TableScene(const Eigen::Vector3d& target = {kTableX, 0.0, kTableTopZ}) {
  SyntheticScene scene;
  worldmodel::Solid top{"table_top", worldmodel::SolidKind::kTable,
                        worldmodel::OrientedBox(Eigen::Isometry3d(Eigen::Translation3d(
                                                    kTableX, 0.0, kTableTopZ - 0.02)),
                                                Eigen::Vector3d(0.6, 0.45, 0.02)),
                        worldmodel::Rgb{170, 130, 90}, false};
  scene.solids.push_back(top);
  const Eigen::Vector3d eye(kTableX - 0.95, 0.05, kTableTopZ + 0.6);
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  scene.X_world_camera.linear().col(0) = x;
  scene.X_world_camera.linear().col(1) = y;
  scene.X_world_camera.linear().col(2) = z;
  scene.X_world_camera.translation() = eye;
  return scene;
}

/// A box standing on the table: centre (x, y) on the table, size, yaw, colour.
inline void AddBox(SyntheticScene& scene, const std::string& id, double x, double y,
                   const Eigen::Vector3d& size, double yaw, worldmodel::Rgb colour,
                   double base_z = kTableTopZ) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(x, y, base_z + 0.5 * size.z());
  scene.solids.push_back({id, worldmodel::SolidKind::kObject,
                          worldmodel::OrientedBox(pose, 0.5 * size), colour, true});
}

/// An upright cylinder standing on the table.
inline void AddCylinder(SyntheticScene& scene, const std::string& id, double x, double y,
                        double radius, double height, worldmodel::Rgb colour) {
  const Eigen::Isometry3d pose(Eigen::Translation3d(x, y, kTableTopZ + 0.5 * height));
  scene.solids.push_back({id, worldmodel::SolidKind::kObject,
                          worldmodel::Cylinder(pose, radius, height), colour, true});
}

/// A cylinder lying on the table with its axis along y.
inline void AddLyingCylinder(SyntheticScene& scene, const std::string& id, double x, double y,
                             double radius, double length, worldmodel::Rgb colour) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(x, y, kTableTopZ + radius);
  scene.solids.push_back({id, worldmodel::SolidKind::kObject,
                          worldmodel::Cylinder(pose, radius, length), colour, true});
}

/// The rendered cloud (organized 640 x 480, camera frame, X_base_sensor = the camera's pose in
/// the world) and, per point, the truth: -1 no point or a stray, 0 the table, k >= 1 the k-th
/// object (solids[k]).
struct RenderedScene {
  worldmodel::PointCloud cloud;
  std::vector<int> truth;
};

inline RenderedScene Render(const SyntheticScene& scene, std::uint64_t seed = 7) {
  const drivers::sim::Raycaster world(scene.solids, /*with_floor=*/false);
  drivers::sim::StereoParams params;
  params.threads = 1;
  const drivers::sim::SimulatedCloud sim = drivers::sim::SimulateStereo(
      world, scene.X_world_camera, scene.X_world_camera, 0, params, seed);
  RenderedScene out;
  out.cloud = sim.cloud;
  out.truth.assign(sim.cloud.size(), -1);
  for (std::size_t i = 0; i < sim.cloud.size(); ++i) {
    if (sim.truth_stray[i] || sim.truth_solid[i] < 0) continue;
    out.truth[i] = sim.truth_solid[i];
  }
  return out;
}

/// The truth as a segment map of the objects (object k -> k, the table and the rest -> 0).
inline std::vector<std::uint32_t> TruthObjects(const RenderedScene& r) {
  std::vector<std::uint32_t> out(r.truth.size(), 0);
  for (std::size_t i = 0; i < r.truth.size(); ++i) {
    if (r.truth[i] >= 1) out[i] = static_cast<std::uint32_t>(r.truth[i]);
  }
  return out;
}

/// The truth's table mask.
inline std::vector<bool> TruthTable(const RenderedScene& r) {
  std::vector<bool> out(r.truth.size(), false);
  for (std::size_t i = 0; i < r.truth.size(); ++i) out[i] = r.truth[i] == 0;
  return out;
}

/// The same cloud without its invalid points, unorganized (height 1), with the truth to match.
inline RenderedScene Unorganized(const RenderedScene& r) {
  RenderedScene out;
  out.cloud.X_base_sensor = r.cloud.X_base_sensor;
  out.cloud.frame_id = r.cloud.frame_id;
  for (std::size_t i = 0; i < r.cloud.size(); ++i) {
    if (!r.cloud.points[i].allFinite()) continue;
    out.cloud.points.push_back(r.cloud.points[i]);
    out.cloud.colours.push_back(r.cloud.colours[i]);
    out.truth.push_back(r.truth[i]);
  }
  out.cloud.width = static_cast<std::uint32_t>(out.cloud.points.size());
  out.cloud.height = 1;
  return out;
}

}  // namespace pickplace::segmentation::testing
