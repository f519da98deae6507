#include "planning/motion/straight_line.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "planning/motion/arm_planner.h"

namespace pickplace::planning::motion {

const char* LineStopName(LineStop stop) {
  switch (stop) {
    case LineStop::kNone:
      return "went the whole way";
    case LineStop::kNoIk:
      return "no IK";
    case LineStop::kIkJump:
      return "an IK branch switch";
    case LineStop::kCollision:
      return "a collision";
    case LineStop::kCollisionBetweenSteps:
      return "a collision between steps";
  }
  return "unknown";
}

Eigen::Vector3d ApproachDirection() { return Eigen::Vector3d(0.8, 0.0, -0.6); }
Eigen::Vector3d RetreatDirection() { return Eigen::Vector3d(-0.8, 0.0, 0.6); }

StraightLineResult PlanStraightLine(const RightArmIk& ik, const CollisionChecker& checker,
                                    const RobotState& from, const Eigen::Vector3d& direction_base,
                                    const CollisionQuery& query, const StraightLineParams& params) {
  if (!direction_base.allFinite() || direction_base.norm() < 1e-9) {
    throw std::invalid_argument("straight line: the direction must be finite and non-zero");
  }
  if (!(params.step_m > 0) || !(params.desired_length_m >= params.min_length_m) ||
      !(params.min_length_m >= 0) || !(params.max_joint_jump_rad > 0)) {
    throw std::invalid_argument(
        "straight line: step and jump limit must be positive, 0 <= min length <= desired length");
  }
  const Eigen::Vector3d dir = direction_base.normalized();
  const Eigen::Isometry3d X_start = worldmodel::RightArmToolPose(from.torso_m, from.q);
  StraightLineResult r;
  r.path.push_back(from.q);
  RobotState s = from;
  if (checker.InCollision(s, query)) {
    r.status = MotionStatus::kStartInCollision;
    return r;
  }
  const int steps = static_cast<int>(std::ceil(params.desired_length_m / params.step_m - 1e-9));
  for (int k = 1; k <= steps; ++k) {
    const double length = std::min(params.desired_length_m, k * params.step_m);
    Eigen::Isometry3d X = X_start;
    X.translation() += length * dir;
    const auto q = ik.SolveNearest(from.torso_m, X, r.path.back());
    if (!q) {
      r.stopped_by = LineStop::kNoIk;
      break;
    }
    bool jump = false;
    for (int j = 0; j < 7; ++j)
      jump |= std::abs((*q)[j] - r.path.back()[j]) > params.max_joint_jump_rad;
    if (jump) {
      r.stopped_by = LineStop::kIkJump;
      r.blocked_at = *q;
      break;
    }
    s.q = *q;
    if (checker.InCollision(s, query)) {
      r.stopped_by = LineStop::kCollision;
      r.blocked_at = *q;
      break;
    }
    if (!PathIsValid(checker, from, {r.path.back(), *q}, query, params.check_resolution_m)) {
      r.stopped_by = LineStop::kCollisionBetweenSteps;
      r.blocked_at = *q;
      break;
    }
    r.path.push_back(*q);
    r.achieved_length_m = length;
  }
  r.fraction = params.desired_length_m > 0 ? r.achieved_length_m / params.desired_length_m : 1.0;
  r.status = r.achieved_length_m + 1e-9 >= params.min_length_m ? MotionStatus::kSolved
                                                               : MotionStatus::kTooShort;
  return r;
}

StraightLineResult PlanApproach(const RightArmIk& ik, const CollisionChecker& checker,
                                const RobotState& at, const Eigen::Vector3d& direction_base,
                                const CollisionQuery& query, const StraightLineParams& params) {
  StraightLineResult r = PlanStraightLine(ik, checker, at, -direction_base, query, params);
  std::reverse(r.path.begin(), r.path.end());
  return r;
}

}  // namespace pickplace::planning::motion
