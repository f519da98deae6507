#pragma once

// One task in the simulated world, in process: what `pickplace run` does once and `pickplace
// trials` does N times. The task session (task_session.h) plans and executes; this adds the
// simulated PR2, its faults and observers, and the judgement against the true scene.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "drivers/robot.h"
#include "drivers/sim/simulated_robot.h"
#include "executive/primitive_runner.h"
#include "executive/profile.h"
#include "executive/task_outcome.h"
#include "worldmodel/scene.h"

namespace pickplace::executive {

/// The swap goal of datasets/scenes/swap.yaml.
inline constexpr char kSwapGoal[] = "KIn(thing1, loc_back) \xE2\x88\xA7 KIn(thing0, loc_front)";

/// What to run and what to write.
struct TaskConfig {
  worldmodel::Scene scene;  ///< the true scene (possibly varied by the caller)
  std::string scene_path;   ///< for reports and the world outputs
  std::string goal_text = kSwapGoal;
  /// "box-first"/"as-written" or "soup-first"/"reversed". RunTask throws std::invalid_argument
  /// for anything else.
  std::string order = "box-first";
  /// Sensor noise, settle errors and the motion planner: every move seeds OMPL's sampler,
  /// planner and simplifier from this and its own query, so a run repeats whatever ran before it.
  std::uint64_t seed = 1;
  /// The parameter profile: perception, identity, motion, the domain and HPN (replans included).
  Profile profile;
  drivers::sim::SimulatedRobotParams sim;  ///< the simulated robot, its faults included
  /// Injected planner fault: the k-th pick or place motion sent (counting from 1; 0 never) has
  /// its free-space move routed through a fixed solid of the world model.
  int corrupt_motion = 0;
  bool safety_gate = true;  ///< the runner's gate (PrimitiveRunner::Execute)
  /// Outputs: none when `out` is empty; else report.json, and the others when asked for.
  std::filesystem::path out;
  bool write_world_outputs = true;  ///< before/ and after/ collision maps
  bool write_plan_tree = true;      ///< plan_tree.dot and .svg
  bool animation = true;            ///< execution.gif
  bool verbose = false;             ///< perceived objects and notes after every primitive
  /// Progress lines (HPN's events); none when empty.
  std::function<void(const std::string&)> say;
};

/// Runs the task: the simulated PR2 in `config.scene`, HPN on the perceived world, every
/// primitive through the gate and the robot, success judged against the true scene (the goal
/// holds there, no forbidden collision). Throws std::invalid_argument for a bad goal or order,
/// std::runtime_error when an output cannot be written; the planner's failures are outcomes.
TaskOutcome RunTask(const TaskConfig& config);

}  // namespace pickplace::executive
