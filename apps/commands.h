#pragma once

#include <string>
#include <vector>

namespace pickplace::apps {

/// Each subcommand takes the arguments after its name and returns the process exit status:
/// 0 done, 1 failed on its input (the reason printed as one line on stderr), 2 usage error.
int RunSimulate(const std::vector<std::string>& args);
int RunCheckScene(const std::vector<std::string>& args);
int RunProcess(const std::vector<std::string>& args);
int RunSegment(const std::vector<std::string>& args);
int RunPlanMotion(const std::vector<std::string>& args);
/// The parameter profile as YAML (params_command.cc).
int RunParams(const std::vector<std::string>& args);
/// The main job: HPN in the simulated world, closed loop (run_command.cc).
int RunRun(const std::vector<std::string>& args);
/// The task N times with seeded variation and injected faults (trials_command.cc).
int RunTrials(const std::vector<std::string>& args);
/// ROS 1 nodes (built with PICKPLACE_WITH_ROS): the live perception node and the simulator node.
int RunLive(const std::vector<std::string>& args);
int RunSimNode(const std::vector<std::string>& args);

/// The shipped default scene (datasets/scenes/swap.yaml of the source tree).
std::string DefaultScenePath();

}  // namespace pickplace::apps
