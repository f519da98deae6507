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

/// The shipped default scene (datasets/scenes/swap.yaml of the source tree).
std::string DefaultScenePath();

}  // namespace pickplace::apps
