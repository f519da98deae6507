#pragma once

#include <any>
#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Geometry>

#include "planning/hpn/operator.h"
#include "planning/hpn/world.h"
#include "planning/motion/collision_checker.h"
#include "planning/motion/pick_place.h"
#include "planning/motion/trajectory_validity.h"
#include "worldmodel/region.h"
#include "worldmodel/world_model.h"

namespace pickplace::planning::pickplace {

/// Primitive names and the suggestor whose binding carries each primitive's motion: the contract
/// between the domain and any executor (simulated or the PR2).
///   ScanPrimitive  args {}                 a laser sweep and a stereo frame
///   LookPrimitive  args {object}           point the head at the object, a new stereo frame
///   PickPrimitive  args {object}           run binding kPickMotionSuggestor (motion::ArmMotion:
///                                          move, approach, close the gripper, lift)
///   PlacePrimitive args {object, region}   run binding kPlaceMotionSuggestor (motion::ArmMotion:
///                                          move, approach, open the gripper, retreat)
inline constexpr char kScanPrimitive[] = "ScanPrimitive";
inline constexpr char kLookPrimitive[] = "LookPrimitive";
inline constexpr char kPickPrimitive[] = "PickPrimitive";
inline constexpr char kPlacePrimitive[] = "PlacePrimitive";
inline constexpr char kPickMotionSuggestor[] = "SuggestPickMotion";
inline constexpr char kPlaceMotionSuggestor[] = "SuggestPlaceMotion";
/// The other suggestors' names: SuggestGrasps binds a motion::Grasp (Pick), SuggestParkingSpace a
/// worldmodel::Region (Remove; Ungrasp, whose PlacePrimitive has args {object, kUngraspRegion}: the
/// spot is that binding's region, its name the binding's label).
inline constexpr char kGraspSuggestor[] = "SuggestGrasps";
inline constexpr char kParkingSuggestor[] = "SuggestParkingSpace";
inline constexpr char kUngraspRegion[] = "parking";

/// What the robot knows of itself: the arm (torso, joints, gripper, held object) and the head.
struct RobotKnowledge {
  motion::RobotState arm;
  double head_pan = 0.0;
  double head_tilt = 0.0;
  /// Where the held object stood before it was picked (its pose in base_link), when the executor
  /// knows it: Ungrasp offers to put it back there before any parking space.
  std::optional<Eigen::Isometry3d> X_base_picked_from;
};

/// What the robot knows it has seen, for the knowledge fluents of docs/architecture.md, "The
/// planner and the domain".
struct Knowledge {
  bool scanned = false;                   ///< ScannedTable
  std::set<std::string> looked_at;        ///< LookedAt(X): confirmed by a look since it last moved
  std::optional<std::string> looking_at;  ///< LookingAt(X)
};

/// The knowledge after a primitive ran (successfully or not): a scan sets ScannedTable; a look at
/// X sets LookedAt(X) and LookingAt(X); a place of X clears LookedAt(X) and every LookingAt; a
/// failed pick or place clears LookedAt of the object (it may have moved).
Knowledge AfterPrimitive(const Knowledge& before, const hpn::Primitive& primitive, bool success);

/// The pickplace domain's world state for the HPN engine: the perceived world model, the regions
/// (in base_link), the robot's own state and its knowledge, with a revision number that changes
/// whenever a primitive ran. Owns a motion planner and trajectory-validity cache for this
/// revision, built on first use (they are expensive and a world revision is read many times).
/// The motion parameters (DomainParams::motion) are shared by every revision, not copied into
/// each: null means the defaults.
class PickPlaceWorld : public hpn::World {
 public:
  PickPlaceWorld(worldmodel::WorldModel model, std::vector<worldmodel::Region> regions,
                 RobotKnowledge robot, Knowledge knowledge, std::uint64_t revision,
                 std::shared_ptr<const motion::PickPlaceParams> motion_params = nullptr);
  ~PickPlaceWorld() override;
  PickPlaceWorld(const PickPlaceWorld&) = delete;
  PickPlaceWorld& operator=(const PickPlaceWorld&) = delete;

  const worldmodel::WorldModel& model() const { return model_; }
  const std::vector<worldmodel::Region>& regions() const { return regions_; }
  /// The region by name, or nullptr.
  const worldmodel::Region* FindRegion(const std::string& name) const;
  const RobotKnowledge& robot() const { return robot_; }
  const Knowledge& knowledge() const { return knowledge_; }
  std::uint64_t revision() const { return revision_; }
  const motion::PickPlaceParams& motion_params() const { return *motion_params_; }

  /// The motion planner for this revision (built on first call).
  const motion::PickPlacePlanner& planner() const;
  /// The swept-volume cache for this revision (built on first call).
  motion::TrajectoryValidity& validity() const;

  /// Swept-volume overlap checks of this revision: computed, and answered from the cache.
  std::size_t swept_overlaps_computed() const;
  std::size_t swept_overlaps_cached() const;

  /// True once planner() has been built for this revision.
  bool planner_built() const { return planner_ != nullptr; }

  /// The domain's per-revision memo of suggestor results (motions, parking spaces) by a key that
  /// spells what they depend on; nullptr when absent. The engine caches candidate streams per
  /// goal; this lets streams for different goals with the same inputs share one motion.
  const std::any* FindSuggestion(const std::string& key) const;
  /// Stores a memo entry (replacing any with the same key).
  void StoreSuggestion(const std::string& key, std::any value) const;

  /// "revision 3: thing0, thing1; holding nothing".
  std::string Describe() const override;

 private:
  worldmodel::WorldModel model_;
  std::vector<worldmodel::Region> regions_;
  RobotKnowledge robot_;
  Knowledge knowledge_;
  std::uint64_t revision_;
  std::shared_ptr<const motion::PickPlaceParams> motion_params_;
  mutable std::unique_ptr<motion::PickPlacePlanner> planner_;
  mutable std::unique_ptr<motion::TrajectoryValidity> validity_;
  mutable std::unordered_map<std::string, std::any> suggestions_;
};

}  // namespace pickplace::planning::pickplace
