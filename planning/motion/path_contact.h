#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <type_traits>
#include <utility>
#include <vector>

#include "planning/motion/collision_checker.h"
#include "planning/motion/motion_types.h"

namespace pickplace::planning::motion {

/// How densely a path is walked for checking: no point of the arm, the gripper or a held object
/// reaching up to `held_reach_m` beyond the tool frame moves more than `resolution_m` between two
/// visited states (DenseSteps, from MaxPointDisplacementM). `include_start`: the path's first
/// waypoint is visited too, before the first segment's steps.
struct PathResolution {
  double resolution_m = 0.01;
  double held_reach_m = 0.3;
  bool include_start = false;
};

/// One state of a path's dense walk. Segment s joins path[s] and path[s + 1]; its states are the
/// steps k = 1 .. steps at Interpolate(path[s], path[s + 1], k / steps), so the last one is the
/// segment's end and its start is the previous segment's last state. The first waypoint itself
/// (PathResolution::include_start) is segment 0, step 0 of 1.
struct PathStep {
  std::size_t segment = 0;
  int step = 0;
  int steps = 1;
  worldmodel::ArmJoints q{};
};

/// The number of steps of each segment of `path` (path.size() - 1 entries, each at least 1).
std::vector<int> PathStepCounts(const ArmPath& path, const PathResolution& resolution);

/// Walks `path` densely, the discrete check of OMPL's MotionValidator: the first waypoint when
/// resolution.include_start, then each segment's steps in order. `visit` returns false to stop
/// the walk there. True when the walk reached the path's end. Every path the code checks is
/// interpolated here, so that planning, validity, the simulator and the executor's gate check the
/// same states in the same order. Throws std::invalid_argument for a resolution that is not
/// positive.
bool WalkPath(const ArmPath& path, const PathResolution& resolution,
              const std::function<bool(const PathStep&)>& visit);

/// The first state of the walk at which `in_contact(q)` holds; nullopt when the path is free.
std::optional<PathStep> FirstContactStep(
    const ArmPath& path, const PathResolution& resolution,
    const std::function<bool(const worldmodel::ArmJoints&)>& in_contact);

/// The first contact along a path: where it is, and what is hit there.
template <typename Hits>
struct PathContact {
  PathStep at;
  Hits hits;
};

/// The first state of the walk at which `what_is_hit(q)` returns a non-empty container (of
/// contacts, of names, ...), with that container; nullopt when the path is free.
template <typename WhatIsHit>
auto FirstPathContact(const ArmPath& path, const PathResolution& resolution,
                      WhatIsHit&& what_is_hit)
    -> std::optional<
        PathContact<std::decay_t<std::invoke_result_t<WhatIsHit&, const worldmodel::ArmJoints&>>>> {
  using Hits = std::decay_t<std::invoke_result_t<WhatIsHit&, const worldmodel::ArmJoints&>>;
  std::optional<PathContact<Hits>> found;
  WalkPath(path, resolution, [&](const PathStep& at) {
    Hits hits = what_is_hit(at.q);
    if (hits.empty()) return true;
    found = PathContact<Hits>{at, std::move(hits)};
    return false;
  });
  return found;
}

/// The first state of the walk at which `checker` finds a contact under `query` (`like` gives the
/// torso, gripper and held object), with every contact there; nullopt when the path is free.
/// Throws as CollisionChecker::Contacts.
std::optional<PathContact<std::vector<CollisionContact>>> FirstPathContact(
    const CollisionChecker& checker, const RobotState& like, const ArmPath& path,
    const CollisionQuery& query, const PathResolution& resolution);

}  // namespace pickplace::planning::motion
