#include "planning/motion/path_contact.h"

#include <stdexcept>

namespace pickplace::planning::motion {

std::vector<int> PathStepCounts(const ArmPath& path, const PathResolution& resolution) {
  std::vector<int> counts;
  for (std::size_t i = 1; i < path.size(); ++i) {
    counts.push_back(
        DenseSteps(path[i - 1], path[i], resolution.resolution_m, resolution.held_reach_m));
  }
  return counts;
}

bool WalkPath(const ArmPath& path, const PathResolution& resolution,
              const std::function<bool(const PathStep&)>& visit) {
  if (!(resolution.resolution_m > 0)) {
    throw std::invalid_argument("path walk: the resolution must be positive");
  }
  PathStep at;
  if (resolution.include_start && !path.empty()) {
    at.q = path[0];
    if (!visit(at)) return false;
  }
  // Each segment's count when the walk reaches it: a walk that stops early computes no more.
  for (std::size_t i = 1; i < path.size(); ++i) {
    const int n =
        DenseSteps(path[i - 1], path[i], resolution.resolution_m, resolution.held_reach_m);
    at.segment = i - 1;
    at.steps = n;
    for (int k = 1; k <= n; ++k) {
      at.step = k;
      at.q = Interpolate(path[i - 1], path[i], static_cast<double>(k) / n);
      if (!visit(at)) return false;
    }
  }
  return true;
}

std::optional<PathStep> FirstContactStep(
    const ArmPath& path, const PathResolution& resolution,
    const std::function<bool(const worldmodel::ArmJoints&)>& in_contact) {
  std::optional<PathStep> found;
  WalkPath(path, resolution, [&](const PathStep& at) {
    if (!in_contact(at.q)) return true;
    found = at;
    return false;
  });
  return found;
}

std::optional<PathContact<std::vector<CollisionContact>>> FirstPathContact(
    const CollisionChecker& checker, const RobotState& like, const ArmPath& path,
    const CollisionQuery& query, const PathResolution& resolution) {
  RobotState s = like;
  return FirstPathContact(path, resolution, [&](const worldmodel::ArmJoints& q) {
    s.q = q;
    return checker.Contacts(s, query);
  });
}

}  // namespace pickplace::planning::motion
