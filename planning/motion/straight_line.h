#pragma once

#include <optional>

#include <Eigen/Core>

#include "planning/motion/collision_checker.h"
#include "planning/motion/ik.h"
#include "planning/motion/motion_types.h"

namespace pickplace::planning::motion {

/// The approach direction of docs/architecture.md, "Motion", in base_link: forward and down, 0.8x -
/// 0.6z.
Eigen::Vector3d ApproachDirection();
/// Lift and retreat: back and up, -0.8x + 0.6z.
Eigen::Vector3d RetreatDirection();

/// Parameters of a straight Cartesian line of the tool frame; printed in reports.
struct StraightLineParams {
  double desired_length_m = 0.20;  ///< ideally this long
  double min_length_m = 0.05;      ///< shorter is a failure (kTooShort)
  double step_m = 0.01;            ///< IK every step along the line
  /// No joint may change by more than this between steps: a jump means the IK switched branch
  /// and the arm would swing between the samples.
  double max_joint_jump_rad = 0.25;
  /// Dense collision checks between steps (see MoveParams::check_resolution_m).
  double check_resolution_m = 0.01;
};

/// Why a straight line stopped short of its desired length.
enum class LineStop {
  kNone,                   ///< it went the whole way
  kNoIk,                   ///< a step had no IK solution
  kIkJump,                 ///< a step's nearest solution jumped (the IK switched branch)
  kCollision,              ///< a step's configuration collides
  kCollisionBetweenSteps,  ///< the path between two steps collides
};

/// "went the whole way", "no IK", "an IK branch switch", "a collision", "a collision between
/// steps".
const char* LineStopName(LineStop stop);

/// A straight line of the tool frame.
struct StraightLineResult {
  MotionStatus status = MotionStatus::kTooShort;
  ArmPath path;  ///< in execution order
  double achieved_length_m = 0.0;
  double fraction = 0.0;  ///< achieved / desired, reported, never silently truncated
  /// Why the line stopped short of desired_length_m.
  LineStop stopped_by = LineStop::kNone;
  /// The configuration of the first step that failed, when it had one (a jump or a collision).
  std::optional<worldmodel::ArmJoints> blocked_at;
};

/// Moves the tool frame from the configuration `from` (the torso, gripper and held object of
/// `from` stay) along `direction_base` (any length; normalised) for up to desired_length_m, in
/// steps, each solved by IK nearest to the previous step, stopping at the first step that has no
/// IK, jumps, or collides under `query`. The path starts at from.q. Used forwards for lift and
/// retreat. Throws std::invalid_argument for a zero or non-finite direction.
StraightLineResult PlanStraightLine(const RightArmIk& ik, const CollisionChecker& checker,
                                    const RobotState& from, const Eigen::Vector3d& direction_base,
                                    const CollisionQuery& query,
                                    const StraightLineParams& params = {});

/// An approach that ends at `at` (the grasp or place configuration) while moving along
/// `direction_base`: solved backwards from `at` (PlanStraightLine against the direction), then
/// reversed so that the path ends at at.q.
StraightLineResult PlanApproach(const RightArmIk& ik, const CollisionChecker& checker,
                                const RobotState& at, const Eigen::Vector3d& direction_base,
                                const CollisionQuery& query, const StraightLineParams& params = {});

}  // namespace pickplace::planning::motion
