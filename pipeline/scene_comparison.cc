#include "pipeline/scene_comparison.h"

#include <cmath>

namespace pickplace::pipeline {
namespace {

// Largest difference between the boxes' extents along the true box's three axes (both directions),
// which is the distance between corresponding faces for boxes of one orientation.
double FaceError(const worldmodel::OrientedBox& estimate, const worldmodel::OrientedBox& truth) {
  double worst = 0;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d axis = truth.pose().linear().col(k);
    for (double sign : {-1.0, 1.0}) {
      const double e = (sign * axis).dot(estimate.Support(sign * axis));
      const double t = (sign * axis).dot(truth.Support(sign * axis));
      worst = std::max(worst, std::abs(e - t));
    }
  }
  return worst;
}

}  // namespace

SceneComparison CompareWithScene(const worldmodel::WorldModel& world,
                                 const worldmodel::Scene& scene) {
  SceneComparison c;
  const Eigen::Isometry3d X_base_world = worldmodel::BaseLinkPose(scene.robot).inverse();
  if (world.table) {
    const double true_top = (X_base_world * Eigen::Vector3d(0, 0, scene.table.TopHeight())).z();
    c.table_height_error = std::abs(world.table->height_m - true_top);
    // The true front edge: the table top's face nearest the robot.
    const worldmodel::OrientedBox top = std::get<worldmodel::OrientedBox>(
        worldmodel::TransformShape(worldmodel::TableSolids(scene.table)[0].shape, X_base_world));
    const Eigen::Vector3d towards_robot = -Eigen::Vector3d::UnitX();
    const double true_front = top.Support(towards_robot).x();
    const Eigen::Vector3d mid = 0.5 * (world.table->front_edge[0] + world.table->front_edge[1]);
    c.front_edge_error = std::abs(mid.x() - true_front);
  }
  if (world.cabinet && scene.cabinet) {
    for (const auto& truth : worldmodel::CabinetSolids(*scene.cabinet)) {
      for (const auto& part : world.cabinet->parts) {
        if (part.id != truth.id) continue;
        const auto true_box = std::get<worldmodel::OrientedBox>(
            worldmodel::TransformShape(truth.shape, X_base_world));
        c.cabinet_parts.push_back({part.id, FaceError(part.box, true_box)});
      }
    }
  }
  for (const auto& o : scene.objects) {
    if (!o.movable) continue;
    SceneComparison::Object r;
    r.true_id = o.id;
    const Eigen::Vector3d centre = X_base_world * worldmodel::PoseOf(o.shape).translation();
    double best = 0.1;
    for (const auto& f : world.objects) {
      const Eigen::Vector3d fc = worldmodel::PoseOf(f.shape()).translation();
      if ((fc - centre).norm() < best) {
        best = (fc - centre).norm();
        r.found_id = f.id;
        r.centre_error = best;
        r.same_shape =
            f.cylinder.has_value() == std::holds_alternative<worldmodel::Cylinder>(o.shape);
      }
    }
    c.objects.push_back(r);
  }
  return c;
}

}  // namespace pickplace::pipeline
