#pragma once

#include <chrono>
#include <limits>
#include <string>
#include <vector>

#include "worldmodel/robot/pr2_arm.h"

namespace pickplace::planning::motion {

/// How a motion query ended. Expected failures are values, never exceptions (STYLE.md).
enum class MotionStatus {
  kSolved,
  kNoIk,              ///< no arm configuration reaches the pose (or all collide)
  kStartInCollision,  ///< the arm's current configuration is already in collision
  kGoalInCollision,   ///< every goal configuration collides
  kTimedOut,          ///< the deadline passed first
  kNoPath,            ///< the planner found nothing within its attempts
  kTooShort,          ///< a straight line fell short of its minimum length
};

/// "solved", "no IK", ... for reports.
const char* MotionStatusName(MotionStatus status);

/// A joint-space path of the right arm, waypoint by waypoint; consecutive waypoints are joined by
/// straight lines in joint space.
using ArmPath = std::vector<worldmodel::ArmJoints>;

/// Joint-space distance between two arm configurations (Euclidean; the continuous forearm and
/// wrist roll joints by their wrapped difference).
double JointDistance(const worldmodel::ArmJoints& a, const worldmodel::ArmJoints& b);

/// Sum of the Euclidean joint-space lengths of the path's segments, radians.
double PathLengthRad(const ArmPath& path);

/// A point in time after which long computations give up (OMPL's termination condition, in
/// spirit). Default: never.
class Deadline {
 public:
  using Clock = std::chrono::steady_clock;
  Deadline() : end_(Clock::time_point::max()) {}
  explicit Deadline(Clock::time_point end) : end_(end) {}
  /// The deadline `seconds` from now (non-finite or huge: never).
  static Deadline In(double seconds);
  bool Passed() const { return Clock::now() >= end_; }
  /// Seconds left (0 when passed; a large number when there is no deadline).
  double RemainingS() const;

 private:
  Clock::time_point end_;
};

/// Joint-space step bound for dense checks: the largest distance any point of the arm, gripper or
/// a held object (up to `held_reach_m` beyond the tool frame) can move when the joints change by
/// `dq`, from per-joint lever arms (conservative: each joint's lever is the farthest the chain
/// beyond it reaches from its axis).
double MaxPointDisplacementM(const worldmodel::ArmJoints& dq, double held_reach_m = 0.3);

/// Number of equal steps that keep every point's displacement at or below `resolution_m` between
/// a and b (at least 1). Checks along a path walk it with WalkPath (path_contact.h), which uses
/// this and Interpolate.
int DenseSteps(const worldmodel::ArmJoints& a, const worldmodel::ArmJoints& b, double resolution_m,
               double held_reach_m = 0.3);

/// a + t (b - a), joint by joint.
worldmodel::ArmJoints Interpolate(const worldmodel::ArmJoints& a, const worldmodel::ArmJoints& b,
                                  double t);

}  // namespace pickplace::planning::motion
