#pragma once

// Planning on request for `pickplace live`: a goal from /pickplace/goal planned with HPN against
// the node's sensor data, and run through the node's LiveRobot when it executes.

#include <string>
#include <vector>

#include "drivers/ros/live_node.h"
#include "executive/primitive_runner.h"
#include "executive/profile.h"
#include "planning/motion/pick_place.h"
#include "worldmodel/region.h"

namespace pickplace::executive {

/// What the live node plans with.
struct LivePlanningOptions {
  /// The named regions goals refer to, in base_link (worldmodel::RegionsInBase of a scene).
  std::vector<worldmodel::Region> regions_base;
  /// The parameter profile (its replans apply with execution; a preview stops at the first
  /// primitive).
  Profile profile;
  /// Multiplies the motion planners' time limits (DomainParams::motion_time_limit_s, the OMPL
  /// planning and simplification times): for builds that run many times slower (sanitizers).
  double time_scale = 1.0;
};

/// Plans one goal (the planning hook of drivers::ros1::LiveNodeHooks). The goal text is parsed
/// (planning/pickplace/goal_parser.h); a bad one (or one naming an object or region the world
/// does not know) gets the status "bad goal: why". The first world model is perceived from the
/// node's newest laser sweep and stereo cloud (RobotExecutor::Start on the LiveRobot). Then HPN
/// plans in the now with the pickplace domain (as `pickplace run` does):
///  - request.robot.executes(): every primitive runs through the LiveRobot (controller
///    commands, waiting on /joint_states) and the world is re-perceived from the clouds that come
///    after it; a final scan checks the goal. Status "done: 'GOAL' holds in the perceived world
///    (N primitives)" or "failed: 'GOAL': why".
///  - otherwise: ScanPrimitive (it moves nothing) runs, the first primitive that would move the
///    robot is published on /pickplace/planned_trajectory (LiveRobot::PreviewArm/PreviewLookAt)
///    and not executed, and planning stops there. Status "planned: 'GOAL': next primitive STEP
///    published on /pickplace/planned_trajectory, not executed (no --execute)", "planned: 'GOAL'
///    holds already" or "no plan: 'GOAL': why".
/// The plan tree (Graphviz dot) is published when the run ends. Progress lines ("planning ...",
/// "executing ...", "replanning: ...") are published through the request; the final status
/// ("bad goal", "planned", "no plan", "done", "failed") is returned, for the node to publish.
std::string PlanLiveGoal(drivers::ros1::LivePlanRequest& request,
                         const LivePlanningOptions& options);

}  // namespace pickplace::executive
