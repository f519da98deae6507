#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "worldmodel/collision_map.h"
#include "worldmodel/robot/pr2_arm.h"
#include "worldmodel/robot/pr2_model.h"
#include "worldmodel/shape.h"

namespace pickplace::planning::motion {

/// An object held in the right gripper, rigidly attached: its shape in r_gripper_tool_frame.
struct HeldObject {
  std::string id;
  worldmodel::Shape shape_tool;
};

/// What the collision checker needs of the robot: torso, right arm, gripper and what it holds.
struct RobotState {
  double torso_m = 0.0;
  worldmodel::ArmJoints q{};
  double gripper_opening_m = 0.09;
  std::optional<HeldObject> held;
};

/// Which rules apply to a query (docs/architecture.md, "The three-layer collision map"): one set
/// for the arm and gripper (e.g. the fingers may touch the object being grasped), one for the held
/// object (it may touch the support surface it is set on and ignore stray stereo points). The held
/// object's id is always ignored in layer 1, for the held object and for the arm alike: the map's
/// copy of the object in the hand is the object itself.
struct CollisionQuery {
  worldmodel::CollisionExceptions arm;
  worldmodel::CollisionExceptions held;
  bool check_self = true;  ///< arm and held object against the robot's body
};

/// CollisionContact::hit.object_id of a self-collision (the robot's body boxes).
inline constexpr const char* kRobotBodyId = "robot_body";

/// One collision: which part of the robot touches what.
struct CollisionContact {
  enum class Part { kArm, kHeldObject };
  Part part = Part::kArm;
  int link = -1;  ///< worldmodel::ArmLink or kGripperFingerLink for the arm; -1 for the object
  /// The world part: a layer of the map (with the object's id for layer 1), or the robot's body.
  bool self = false;
  worldmodel::CollisionHit hit{worldmodel::CollisionLayer::kKnownObjects, ""};
};

/// Parameters of the checker's precomputed structures; printed in reports.
struct CollisionCheckerParams {
  /// Sphere padding of the arm and body model. The gripper opening of each query comes from
  /// RobotState::gripper_opening_m; `robot.gripper_opening_m` is the opening precomputed for speed
  /// (other openings are exact too, a little slower the first time).
  worldmodel::RobotCollisionParams robot;
  /// Torso range (metres) whose arm reach the precomputed distance grid covers; spheres outside
  /// the grid are checked exactly (slower, same answers).
  double torso_min_m = worldmodel::kTorsoMin;
  double torso_max_m = worldmodel::kTorsoMax;
  /// Grid extent beyond the arm's reach (room for a held object), metres.
  double grid_margin_m = 0.10;
};

/// What the checker precomputed, for reports and benchmarks.
struct CollisionCheckerStats {
  double cell_m = 0.0;  ///< grid cell edge (the map's stereo voxel)
  Eigen::Vector3d grid_min_base = Eigen::Vector3d::Zero();  ///< grid bounds in base_link
  Eigen::Vector3d grid_max_base = Eigen::Vector3d::Zero();
  std::size_t grid_cells = 0;
  std::size_t bytes = 0;        ///< memory of the precomputed structures
  double build_ms = 0.0;        ///< construction time
  bool fast_kinematics = true;  ///< the checker's own arm kinematics matched worldmodel's
  bool fast_spheres = true;     ///< arm spheres from a verified per-link template (else per query)
  bool fast_body = true;        ///< body boxes from a verified torso-affine model (else per query)
};

/// Checks robot configurations against a world model's three-layer collision map and the robot's
/// own body. Conservative: a state the exact geometry finds in collision is never reported free
/// (the benchmark compares with FCL on the same shapes). Built once per world revision; holds a
/// reference to nothing (copies what it needs). Non-copyable, movable; const queries are safe to
/// call from several threads.
///
/// How (planning/README.md, "Collision checking"): at construction, conservative distance grids
/// over the arm's reach at the map's stereo voxel size (1 cm) for the fixed known objects, the
/// stereo voxels, the laser cells and the movable objects; a sphere whose lower-bound clearance
/// covers its radius is free, otherwise the layers it may touch are tested exactly (sphere against
/// the objects' signed distance, against the occupied cubes, with every exception). The
/// constructor throws std::invalid_argument for invalid parameters; queries throw it for
/// non-finite joint values.
class CollisionChecker {
 public:
  explicit CollisionChecker(const worldmodel::CollisionMap& map,
                            CollisionCheckerParams params = {});
  ~CollisionChecker();
  CollisionChecker(CollisionChecker&&) noexcept;
  CollisionChecker& operator=(CollisionChecker&&) noexcept;
  CollisionChecker(const CollisionChecker&) = delete;
  CollisionChecker& operator=(const CollisionChecker&) = delete;

  /// True when the state collides with anything the query does not except. The fast path. Throws
  /// std::invalid_argument for a non-finite torso, joint value or gripper opening.
  bool InCollision(const RobotState& state, const CollisionQuery& query = {}) const;

  /// Every collision of the state (one per robot part and world part), for reports and for the
  /// tiered motion suggestion (which movable objects a motion runs through). Throws as
  /// InCollision.
  std::vector<CollisionContact> Contacts(const RobotState& state,
                                         const CollisionQuery& query = {}) const;

  /// World-only query (no self-collision, no held object) for spheres in base_link: true when a
  /// sphere touches anything `except` does not except. Throws std::invalid_argument for a
  /// non-finite centre or a negative radius.
  bool SpheresInCollision(const std::vector<worldmodel::RobotSphere>& spheres,
                          const worldmodel::CollisionExceptions& except = {}) const;

  /// Every world part one sphere (base_link, metres) touches: each known object by id, the stereo
  /// and the laser layer once each; exact. Throws std::invalid_argument as SpheresInCollision.
  std::vector<worldmodel::CollisionHit> SphereContacts(
      const Eigen::Vector3d& centre_base, double radius_m,
      const worldmodel::CollisionExceptions& except = {}) const;

  const CollisionCheckerParams& params() const { return params_; }
  CollisionCheckerStats stats() const;

 private:
  struct Impl;
  CollisionCheckerParams params_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pickplace::planning::motion
