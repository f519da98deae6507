#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "worldmodel/collision_map.h"
#include "worldmodel/colour.h"
#include "worldmodel/part_kind.h"
#include "worldmodel/region.h"
#include "worldmodel/shape.h"

namespace pickplace::worldmodel {

/// What perception knows of the world, in base_link: the planner's input (docs/architecture.md,
/// "The loop").

/// The table: its top surface and where it ends.
struct TableModel {
  double height_m = 0.0;  ///< z of the top surface in base_link
  /// The edge nearest the robot, right end first (smaller y), on the top surface.
  std::array<Eigen::Vector3d, 2> front_edge{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  /// The top as a slab: its upper face is the top surface, its sides the measured extent.
  OrientedBox top{Eigen::Isometry3d::Identity(), Eigen::Vector3d::Zero()};
};

/// One part of the cabinet, and whether points measured it or the world specification assumed it.
struct CabinetPart {
  std::string id;  ///< cabinet_left, cabinet_right, cabinet_top, cabinet_shelf<i>, cabinet_back
  OrientedBox box{Eigen::Isometry3d::Identity(), Eigen::Vector3d::Zero()};
  bool measured = false;
  int supporting_points = 0;         ///< points the fit used (0 when assumed)
  PartKind kind = PartKind::kOther;  ///< which wall, the top, a shelf or the back
};

struct CabinetModel {
  /// Centre of the footprint on the table, +x from the open front to the back.
  Eigen::Isometry3d X_base_cabinet = Eigen::Isometry3d::Identity();
  Eigen::Vector3d outer_size = Eigen::Vector3d::Zero();  ///< depth, width, height
  std::vector<CabinetPart> parts;
};

/// A movable (or not) object perception found.
struct ObjectModel {
  std::string id;  ///< thing0, thing1, ... kept across updates while the object stays put
  OrientedBox box{Eigen::Isometry3d::Identity(), Eigen::Vector3d::Zero()};  ///< gravity aligned
  std::optional<Cylinder> cylinder;                                         ///< when it is round
  Rgb colour;
  std::string support;  ///< "table" or a shelf id
  double top_above_support_m = 0.0;
  std::size_t points = 0;
  bool movable = true;

  /// The cylinder when round, else the box.
  Shape shape() const {
    if (cylinder) return *cylinder;
    return box;
  }
};

/// The world model: table, cabinet, objects and the collision map built from them.
struct WorldModel {
  std::optional<TableModel> table;
  std::optional<CabinetModel> cabinet;
  std::vector<ObjectModel> objects;
  CollisionMap collision_map;
  /// What perception could not find, for people ("no table in view", ...).
  std::vector<std::string> notes;

  const ObjectModel* FindObject(const std::string& id) const {
    for (const auto& o : objects) {
      if (o.id == id) return &o;
    }
    return nullptr;
  }
};

/// The known objects of a world model as the collision map's layer 1: "table", the cabinet
/// parts, and the objects.
std::vector<KnownObject> KnownObjectsOf(const WorldModel& world);

/// The support a region's floor lies on, as ObjectModel::support names it: the cabinet shelf
/// whose top is within 1 cm of the region's lowest corner and under its centre, else "table"
/// (the table, and the cabinet's bottom compartment, which stands on it). Placements into the
/// region may touch that support (the held object's support_surface).
std::string SupportUnder(const WorldModel& world, const Region& region);

}  // namespace pickplace::worldmodel
