#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "planning/motion/collision_checker.h"
#include "planning/motion/motion_types.h"
#include "worldmodel/collision_map.h"
#include "worldmodel/region.h"

namespace pickplace::planning::motion {

/// What a motion's swept volume overlaps: known objects (layer 1, fixed or movable) and regions,
/// each named once, in the order the motion first reaches them.
struct SweptOverlaps {
  std::vector<std::string> objects;
  std::vector<std::string> regions;
};

/// Trajectory validity for the planner's ClearX(motion) fluents (docs/architecture.md, "Motion"):
/// which known objects and regions a motion sweeps through. The swept volume is sampled densely (no
/// point of the robot moves more than `resolution_m` between samples) with the padded collision
/// spheres and the held object, so it is conservative. Results are cached per motion and world
/// revision; Reset(revision) clears the cache when a primitive changes the world.
class TrajectoryValidity {
 public:
  TrajectoryValidity(const worldmodel::CollisionMap& map, std::uint64_t world_revision,
                     worldmodel::RobotCollisionParams robot = {}, double resolution_m = 0.01);
  TrajectoryValidity(const TrajectoryValidity&) = delete;
  TrajectoryValidity& operator=(const TrajectoryValidity&) = delete;

  /// The overlaps of the motion along `path` with the torso, gripper and held object of `like`,
  /// against the map's known objects and `regions` (in base_link).
  const SweptOverlaps& Overlaps(const RobotState& like, const ArmPath& path,
                                const std::vector<worldmodel::Region>& regions);

  /// A new world revision: the cache is cleared (the map must outlive this object; pass the new
  /// one by constructing anew when the map itself changes).
  void Reset(std::uint64_t world_revision);

  std::uint64_t revision() const { return revision_; }
  std::size_t cache_hits() const { return hits_; }
  std::size_t cache_misses() const { return misses_; }

 private:
  const worldmodel::CollisionMap& map_;
  std::uint64_t revision_;
  worldmodel::RobotCollisionParams robot_;
  double resolution_m_;
  std::unordered_map<std::uint64_t, SweptOverlaps> cache_;
  std::size_t hits_ = 0, misses_ = 0;
};

}  // namespace pickplace::planning::motion
