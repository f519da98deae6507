#include "worldmodel/world_from_scene.h"

#include <cmath>
#include <limits>

#include "worldmodel/shape.h"

namespace pickplace::worldmodel {

WorldModel WorldModelFromScene(const Scene& scene, const CollisionMapParams& params) {
  WorldModel world{{}, {}, {}, CollisionMap(params), {}};
  const Eigen::Isometry3d X_base_world = BaseLinkPose(scene.robot).inverse();
  std::vector<std::pair<std::string, double>> supports;  // id, top surface height
  for (const Solid& s : TableSolids(scene.table)) {
    if (s.part != PartKind::kTableTop) continue;
    const OrientedBox top = BoundingBox(TransformShape(s.shape, X_base_world));
    TableModel table;
    table.top = top;
    table.height_m = top.center().z() + top.half_extents().z();
    // The front edge: the top face's edge nearest the robot, right end (smaller y) first.
    const Eigen::Matrix3d R = top.pose().linear();
    Eigen::Vector3d best_dir = Eigen::Vector3d::Zero();
    double best = std::numeric_limits<double>::infinity();
    for (int axis = 0; axis < 2; ++axis) {
      for (double sign : {-1.0, 1.0}) {
        const Eigen::Vector3d d = sign * R.col(axis);
        const Eigen::Vector3d mid = top.center() + d * top.half_extents()[axis];
        if (mid.head<2>().norm() < best) {
          best = mid.head<2>().norm();
          best_dir = d;
        }
      }
    }
    const int axis = std::abs(best_dir.dot(R.col(0))) > 0.5 ? 0 : 1;
    const Eigen::Vector3d side = R.col(1 - axis) * top.half_extents()[1 - axis];
    const Eigen::Vector3d mid = top.center() + best_dir * top.half_extents()[axis] +
                                Eigen::Vector3d(0, 0, top.half_extents().z());
    Eigen::Vector3d a = mid - side, b = mid + side;
    if (a.y() > b.y()) std::swap(a, b);
    table.front_edge = {a, b};
    world.table = table;
    supports.push_back({"table", table.height_m});
  }
  if (scene.cabinet) {
    CabinetModel cabinet;
    cabinet.X_base_cabinet = X_base_world * scene.cabinet->X_world_cabinet;
    cabinet.outer_size = scene.cabinet->outer_size;
    for (const Solid& s : CabinetSolids(*scene.cabinet)) {
      const OrientedBox box = BoundingBox(TransformShape(s.shape, X_base_world));
      cabinet.parts.push_back({s.id, box, true, 0, s.part});
      if (s.part == PartKind::kCabinetShelf) {
        supports.push_back({s.id, box.center().z() + box.half_extents().z()});
      }
    }
    world.cabinet = cabinet;
  }
  for (const SceneObject& so : scene.objects) {
    ObjectModel o;
    o.id = so.id;
    const Shape shape = TransformShape(so.shape, X_base_world);
    o.box = BoundingBox(shape);
    if (const auto* c = std::get_if<Cylinder>(&shape)) o.cylinder = *c;
    o.colour = so.colour;
    o.movable = so.movable;
    // Its support: the highest surface at or below its bottom.
    const double bottom = o.box.center().z() - o.box.half_extents().z();
    double support_z = -std::numeric_limits<double>::infinity();
    for (const auto& [id, z] : supports) {
      if (z <= bottom + 0.005 && z > support_z) {
        support_z = z;
        o.support = id;
      }
    }
    o.top_above_support_m =
        std::isfinite(support_z) ? bottom + 2 * o.box.half_extents().z() - support_z : 0.0;
    world.objects.push_back(o);
  }
  world.collision_map.SetKnownObjects(KnownObjectsOf(world));
  return world;
}

std::vector<Region> RegionsInBase(const Scene& scene) {
  const Eigen::Isometry3d X_base_world = BaseLinkPose(scene.robot).inverse();
  std::vector<Region> out = scene.regions;
  for (auto& r : out) r.box = OrientedBox(X_base_world * r.box.pose(), r.box.half_extents());
  return out;
}

}  // namespace pickplace::worldmodel
