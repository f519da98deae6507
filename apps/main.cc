// pickplace: the command line. Argument parsing, wiring and reports only; the work happens in
// the libraries.
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "apps/cli.h"
#include "apps/commands.h"
#include "pipeline/perception.h"

namespace {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(const std::vector<std::string>&);
};

const Command kCommands[] = {
    {"run",
     "plan and execute a task in the simulated world (HPN, closed loop); the swap by default",
     pickplace::apps::RunRun},
    {"trials", "run the task N times with seeded variation and injected faults; write trials.json",
     pickplace::apps::RunTrials},
    {"simulate", "simulate the PR2's narrow stereo and tilting laser in a scene; write a recording",
     pickplace::apps::RunSimulate},
    {"process", "build the world model and collision map from recorded clouds",
     pickplace::apps::RunProcess},
    {"segment", "label a cloud's points: table, objects", pickplace::apps::RunSegment},
    {"check-scene", "validate a scene file and summarise it", pickplace::apps::RunCheckScene},
    {"plan-motion", "plan one pick or place motion in a scene; write motion.json and motion.png",
     pickplace::apps::RunPlanMotion},
    {"params", "print the parameter profile (the tuned defaults, or a file's overrides) as YAML",
     pickplace::apps::RunParams},
#ifdef PICKPLACE_WITH_ROS
    {"live", "ROS node: keep the world model and collision map up to date from the PR2's sensors",
     pickplace::apps::RunLive},
    {"sim-node", "ROS node: the simulated PR2 (sensor topics, tf, arm and head controllers)",
     pickplace::apps::RunSimNode},
#endif
};

void PrintUsage(std::ostream& out) {
  out << "usage: pickplace COMMAND [options]\n\n"
         "Perception and planning for a PR2 that picks and places objects in a cabinet.\n\n"
         "commands:\n";
  for (const auto& c : kCommands) out << "  " << c.name << "\n      " << c.summary << "\n";
  out << "\n'pickplace COMMAND --help' describes a command's options.\n";
}

}  // namespace

int main(int argc, char** argv) {
  pickplace::pipeline::TuneAllocatorForRepeatedFrames();
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    PrintUsage(std::cerr);
    return 2;
  }
  if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    PrintUsage(std::cout);
    return 0;
  }
  if (args[0] == "--version") {
    std::cout << "pickplace 0.1.0\n";
    return 0;
  }
  for (const auto& c : kCommands) {
    if (args[0] == c.name) {
      try {
        return c.run(std::vector<std::string>(args.begin() + 1, args.end()));
      } catch (const pickplace::apps::UsageError& e) {
        std::cerr << "pickplace " << c.name << ": " << e.what() << "\n";
        return 2;
      } catch (const std::exception& e) {
        std::cerr << "pickplace " << c.name << ": " << e.what() << "\n";
        return 1;
      }
    }
  }
  std::cerr << "pickplace: unknown command '" << args[0] << "' (see 'pickplace --help')\n";
  return 2;
}
