#pragma once

// The faults of a simulated task run: the injected planner fault (a move routed through a fixed
// solid) and the account of every fault that fired, placed in the primitive it fired in.

#include <cstddef>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "drivers/sim/simulated_robot.h"
#include "executive/task_outcome.h"
#include "planning/motion/collision_checker.h"
#include "planning/motion/motion_types.h"

namespace pickplace::executive {

/// The injected planner fault: the free-space move of `motion` routed through a fixed solid of
/// the world model (the table, a cabinet part, a book), as the original robot's planner once
/// answered; `truly_in_fixed(a, b)` says whether the arm moving from a to b passes through a
/// fixed solid of the true world (the fault is the simulator's: it may know). A waypoint of the
/// move is bent down and forward in joint space until the arm at it touches a fixed known object
/// in `checker`; the bent waypoint is inserted after it, so that the path goes there and comes
/// back. Returns what it did, or nothing when no bend reaches a fixed solid within the joint
/// limits.
std::optional<std::string> RouteThroughFixedSolid(
    const planning::motion::CollisionChecker& checker, const planning::motion::RobotState& arm,
    const std::set<std::string>& movable,
    const std::function<bool(const worldmodel::ArmJoints&, const worldmodel::ArmJoints&)>&
        truly_in_fixed,
    planning::motion::ArmMotion* motion);

/// When the robot's faults fired: how many had fired by the end of the start scan, after each
/// primitive (fired_after[i]: after primitive i+1), and before the final scan.
struct FaultTimeline {
  std::size_t at_start = 0;
  std::vector<std::size_t> after;
  std::size_t before_final = 0;
};

/// Every fault of the run: the robot's (`fired`, placed in the primitive they fired in by
/// `timeline`) and then the planner's (`planner_faults`, primitive already set), each with when
/// it happened ("start scan", "Pick(thing1)", "final scan") and how the runner and HPN handled
/// it (`hpn_status` names how HPN ended, for a fault in the last primitive).
std::vector<FaultEvent> AccountFaults(const std::vector<drivers::sim::FiredFault>& fired,
                                      const FaultTimeline& timeline,
                                      const std::vector<FaultEvent>& planner_faults,
                                      const std::vector<PrimitiveRecord>& records,
                                      const std::string& hpn_status);

}  // namespace pickplace::executive
