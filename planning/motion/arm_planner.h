#pragma once

#include <string>
#include <vector>

#include "planning/motion/collision_checker.h"
#include "planning/motion/motion_types.h"

namespace pickplace::planning::motion {

/// Parameters of a joint-space move of the right arm; printed in reports.
struct MoveParams {
  /// An OMPL geometric planner by name (see MovePlannerNames()); RRT-Connect by default.
  std::string planner = "RRTConnect";
  /// The planner's range (maximum extension), radians in joint space; 0 keeps OMPL's default
  /// (a fifth of the space's extent, ~2.6 rad here). 0.4 rad: long extensions into the cabinet
  /// mostly fail their dense motion checks, so shorter ones find a place under the shelf in
  /// about half the time (bench/motion_bench.cc measures it).
  double range_rad = 0.4;
  /// Motion checks: consecutive checked states are close enough that no point of the arm, gripper
  /// or held object moves more than this (from per-joint lever arms, MaxPointDisplacementM). With
  /// the collision model's 1 cm padding, 1 cm leaves no gap between checked states.
  double check_resolution_m = 0.01;
  /// OMPL path simplification (reduce vertices, shortcut, B-spline smoothing) within this time.
  bool simplify = true;
  double simplify_time_s = 0.05;
  /// A returned path is re-checked at half the resolution; one that fails is planned again, at
  /// most this many times in all.
  int max_attempts = 3;
  /// Planning time per attempt, seconds (the caller's deadline also applies).
  double max_time_s = 1.0;
  /// Seeds OMPL's random numbers. Each move mixes it with its start and goal into seeds for its
  /// own sampler, planner and simplifier, so a query plans the same path whatever was planned
  /// before it (OMPL otherwise draws every generator's seed from one process-wide sequence).
  unsigned seed = 1;
};

/// A planned move.
struct MoveResult {
  MotionStatus status = MotionStatus::kNoPath;
  ArmPath path;  ///< from the start to the goal, validated densely
  double planning_time_s = 0.0;
  int attempts = 0;
  int simplified_rejected = 0;  ///< simplified paths the dense re-check rejected
};

/// Names MoveParams::planner accepts: "RRTConnect", "RRT", "RRTstar", "BiTRRT", "LazyRRT", "PRM",
/// "KPIECE1", "BKPIECE1", "LBKPIECE1", "EST", "BiEST", "SBL", "STRIDE", "PDST".
std::vector<std::string> MovePlannerNames();

/// Plans a collision-free move of the right arm from `start` (its torso, gripper and held object
/// stay as they are) to `goal` with OMPL over the seven arm joints, using `checker` as state
/// validity and a motion validator at MoveParams::check_resolution_m, then simplifies and
/// re-validates. Throws std::invalid_argument for an unknown planner name or non-finite joints;
/// every expected failure is a status.
MoveResult PlanMove(const CollisionChecker& checker, const RobotState& start,
                    const worldmodel::ArmJoints& goal, const CollisionQuery& query,
                    const MoveParams& params = {}, const Deadline& deadline = {});

/// True when every waypoint is within the arm's joint limits and every state along the path
/// (densely, so that no robot point moves more than `resolution_m` between checks) is
/// collision-free under `query`. `like` gives the torso,
/// gripper and held object. When `first_bad` is given it receives the index of the segment that
/// fails (or -1).
bool PathIsValid(const CollisionChecker& checker, const RobotState& like, const ArmPath& path,
                 const CollisionQuery& query, double resolution_m, int* first_bad = nullptr);

/// How far a held object reaches beyond the tool frame (m): the farthest corner of its bounding
/// box from the tool origin; 0 without one.
double HeldReachM(const RobotState& state);

}  // namespace pickplace::planning::motion
