#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "worldmodel/colour.h"
#include "worldmodel/part_kind.h"
#include "worldmodel/region.h"
#include "worldmodel/shape.h"

namespace pickplace::worldmodel {

/// A scene: the true world a simulated robot stands in, and the input format of scene files
/// (datasets/scenes/*.yaml, see docs/scene_format.md). All poses are in the scene's `world` frame:
/// z up, the floor at z = 0.

/// The table: a top slab on four legs.
struct TableSpec {
  /// Pose of the centre of the top slab in world.
  Eigen::Isometry3d X_world_table = Eigen::Isometry3d::Identity();
  /// Size of the top slab (x depth, y width, z thickness), metres.
  Eigen::Vector3d size = {0.8, 1.2, 0.03};
  /// Side of the square legs, metres; legs reach from the floor to the slab.
  double leg_width_m = 0.05;
  Rgb colour = {150, 110, 70};

  /// Height of the top surface above the floor.
  double TopHeight() const;
};

/// A cabinet standing on the table, open at the front (its -x side), as in the original world
/// specification: left and right walls, a top, shelves, and optionally a back.
struct CabinetSpec {
  /// Pose in world of the centre of the cabinet's footprint (on the surface it stands on);
  /// +x points from the open front to the back, +z up, +y to the cabinet's left as seen by a
  /// robot facing it.
  Eigen::Isometry3d X_world_cabinet = Eigen::Isometry3d::Identity();
  /// Outer size (x depth, y width, z height), metres.
  Eigen::Vector3d outer_size = {0.33, 0.6, 0.5};
  double wall_thickness_m = 0.03;
  /// Height of each shelf's top surface above the cabinet's bottom, metres.
  std::vector<double> shelf_heights_m = {0.27};
  bool has_back = false;
  Rgb colour = {200, 190, 170};
};

/// One solid object of the scene (movable or not: the soup can, a book).
struct SceneObject {
  std::string id;    ///< unique, e.g. "thing0"
  std::string name;  ///< for people, e.g. "soup can"
  Shape shape;       ///< in world
  Rgb colour;
  bool movable = true;
};

/// The robot's state in the scene.
struct RobotSpec {
  /// Pose of base_footprint in world (the floor under the robot's centre).
  Eigen::Isometry3d X_world_footprint = Eigen::Isometry3d::Identity();
  double torso_m = 0.0;               ///< torso_lift_joint
  double head_pan = 0.0;              ///< head_pan_joint, radians
  double head_tilt = 0.0;             ///< head_tilt_joint, radians, positive looks down
  std::array<double, 7> right_arm{};  ///< r_shoulder_pan ... r_wrist_roll, radians
  std::array<double, 7> left_arm{};   ///< l_shoulder_pan ... l_wrist_roll, radians
  double right_gripper_m = 0.0;       ///< gripper opening, metres
};

struct Scene {
  std::string name;
  TableSpec table;
  std::optional<CabinetSpec> cabinet;
  std::vector<SceneObject> objects;
  std::vector<Region> regions;
  RobotSpec robot;

  /// The object with this id, or nullptr.
  const SceneObject* FindObject(const std::string& id) const;
  /// The region with this name, or nullptr.
  const Region* FindRegion(const std::string& name) const;
};

/// What a solid is part of.
enum class SolidKind { kFloor, kTable, kCabinet, kObject };

/// A solid of the scene with its identity, the unit the sensors and the overlap checks work on.
struct Solid {
  std::string id;  ///< "table_top", "table_leg0", "cabinet_left", "cabinet_shelf0", object ids
  SolidKind kind;
  Shape shape;  ///< in world
  Rgb colour;
  bool movable = false;
  PartKind part = PartKind::kOther;  ///< which part of the table, the cabinet, or an object
};

/// The table as solids: "table_top", "table_leg0".."table_leg3".
std::vector<Solid> TableSolids(const TableSpec& table);

/// The cabinet as solids: "cabinet_left", "cabinet_right", "cabinet_top", "cabinet_shelf<i>",
/// and "cabinet_back" when it has one. Throws std::invalid_argument when the walls do not fit
/// (a size not larger than two wall thicknesses, a shelf outside the cabinet).
std::vector<Solid> CabinetSolids(const CabinetSpec& cabinet);

/// Every solid of the scene (table, cabinet, objects), in that order; no floor.
std::vector<Solid> SceneSolids(const Scene& scene);

/// Pose of base_link in world (base_footprint raised by 0.051 m).
Eigen::Isometry3d BaseLinkPose(const RobotSpec& robot);

}  // namespace pickplace::worldmodel
