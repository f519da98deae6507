#include "worldmodel/scene.h"

#include <cmath>
#include <stdexcept>

#include "worldmodel/robot/pr2_model.h"

namespace pickplace::worldmodel {
namespace {

Eigen::Isometry3d Offset(const Eigen::Isometry3d& X_world_parent, const Eigen::Vector3d& p_parent) {
  Eigen::Isometry3d X = X_world_parent;
  X.translation() = X_world_parent * p_parent;
  return X;
}

bool IsLevel(const Eigen::Isometry3d& X) { return X.linear().col(2).z() > 1.0 - 1e-9; }

Solid Part(const std::string& id, SolidKind kind, PartKind part,
           const Eigen::Isometry3d& X_world_part, const Eigen::Vector3d& size, Rgb colour) {
  return Solid{id, kind, OrientedBox(X_world_part, 0.5 * size), colour, false, part};
}

}  // namespace

double TableSpec::TopHeight() const { return X_world_table.translation().z() + 0.5 * size.z(); }

std::vector<Solid> TableSolids(const TableSpec& table) {
  if (!IsLevel(table.X_world_table)) {
    throw std::invalid_argument("table: the top must be level (its z axis vertical)");
  }
  const double slab_bottom = table.X_world_table.translation().z() - 0.5 * table.size.z();
  if (slab_bottom <= 0.0) {
    throw std::invalid_argument("table: the top's underside must be above the floor");
  }
  const double lw = table.leg_width_m;
  if (!(lw > 0.0) || lw > table.size.x() || lw > table.size.y()) {
    throw std::invalid_argument("table: leg width must be positive and fit under the top");
  }
  std::vector<Solid> solids;
  solids.push_back(Part("table_top", SolidKind::kTable, PartKind::kTableTop, table.X_world_table,
                        table.size, table.colour));
  const double ax = 0.5 * (table.size.x() - lw);
  const double ay = 0.5 * (table.size.y() - lw);
  const double leg_centre_z = -0.5 * table.size.z() - 0.5 * slab_bottom;
  const double signs[4][2] = {{1, 1}, {1, -1}, {-1, 1}, {-1, -1}};
  for (int i = 0; i < 4; ++i) {
    solids.push_back(
        Part("table_leg" + std::to_string(i), SolidKind::kTable, PartKind::kTableLeg,
             Offset(table.X_world_table, {signs[i][0] * ax, signs[i][1] * ay, leg_centre_z}),
             {lw, lw, slab_bottom}, table.colour));
  }
  return solids;
}

std::vector<Solid> CabinetSolids(const CabinetSpec& cabinet) {
  const double d = cabinet.outer_size.x();
  const double w = cabinet.outer_size.y();
  const double h = cabinet.outer_size.z();
  const double t = cabinet.wall_thickness_m;
  if (!(t > 0.0)) throw std::invalid_argument("cabinet: wall thickness must be positive");
  if (!(w > 2 * t) || !(h > 2 * t) || !(d > (cabinet.has_back ? 2 * t : t))) {
    throw std::invalid_argument(
        "cabinet: outer size must exceed two wall thicknesses in width and height, and the "
        "depth must exceed the walls it holds");
  }
  const Eigen::Isometry3d& X = cabinet.X_world_cabinet;
  const double inner_w = w - 2 * t;
  // With a back, the top and shelves stop at the back panel.
  const double inner_d = cabinet.has_back ? d - t : d;
  const double inner_x = cabinet.has_back ? -0.5 * t : 0.0;
  std::vector<Solid> solids;
  const Rgb c = cabinet.colour;
  solids.push_back(Part("cabinet_left", SolidKind::kCabinet, PartKind::kCabinetLeft,
                        Offset(X, {0, 0.5 * (w - t), h / 2}), {d, t, h}, c));
  solids.push_back(Part("cabinet_right", SolidKind::kCabinet, PartKind::kCabinetRight,
                        Offset(X, {0, -0.5 * (w - t), h / 2}), {d, t, h}, c));
  solids.push_back(Part("cabinet_top", SolidKind::kCabinet, PartKind::kCabinetTop,
                        Offset(X, {inner_x, 0, h - t / 2}), {inner_d, inner_w, t}, c));
  for (std::size_t i = 0; i < cabinet.shelf_heights_m.size(); ++i) {
    const double s = cabinet.shelf_heights_m[i];
    if (!(s >= t) || !(s <= h - t)) {
      throw std::invalid_argument("cabinet: shelf " + std::to_string(i) + " at " +
                                  std::to_string(s) +
                                  " m must lie between one wall thickness and the top");
    }
    solids.push_back(Part("cabinet_shelf" + std::to_string(i), SolidKind::kCabinet,
                          PartKind::kCabinetShelf, Offset(X, {inner_x, 0, s - t / 2}),
                          {inner_d, inner_w, t}, c));
  }
  if (cabinet.has_back) {
    solids.push_back(Part("cabinet_back", SolidKind::kCabinet, PartKind::kCabinetBack,
                          Offset(X, {0.5 * (d - t), 0, 0.5 * (h - t)}), {t, inner_w, h - t}, c));
  }
  return solids;
}

std::vector<Solid> SceneSolids(const Scene& scene) {
  std::vector<Solid> solids = TableSolids(scene.table);
  if (scene.cabinet) {
    for (auto& s : CabinetSolids(*scene.cabinet)) solids.push_back(std::move(s));
  }
  for (const auto& o : scene.objects) {
    solids.push_back(
        Solid{o.id, SolidKind::kObject, o.shape, o.colour, o.movable, PartKind::kObject});
  }
  return solids;
}

Eigen::Isometry3d BaseLinkPose(const RobotSpec& robot) {
  Eigen::Isometry3d X = robot.X_world_footprint;
  X.translation() += X.linear() * Eigen::Vector3d(0, 0, kFootprintToBaseLinkZ);
  return X;
}

const SceneObject* Scene::FindObject(const std::string& id) const {
  for (const auto& o : objects) {
    if (o.id == id) return &o;
  }
  return nullptr;
}

const Region* Scene::FindRegion(const std::string& region_name) const {
  for (const auto& r : regions) {
    if (r.name == region_name) return &r;
  }
  return nullptr;
}

}  // namespace pickplace::worldmodel
