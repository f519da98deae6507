// pickplace run: the main job (issue 5). HPN plans hierarchically and in the now on the world
// model perceived from the simulated PR2's clouds; every primitive runs on the simulated robot,
// which checks its motions against the true scene; success is judged against that truth. The
// work is RunTask's (task_run.h); this is the command line and the terminal output.
#include <cstdio>
#include <iostream>
#include <stdexcept>

#include "apps/cli.h"
#include "apps/commands.h"
#include "apps/profile_option.h"
#include "executive/task_run.h"
#include "planning/hpn/hpn.h"
#include "planning/pickplace/goal_parser.h"
#include "worldmodel/scene_yaml.h"

namespace pickplace::apps {

using executive::Clip;
using executive::kSwapGoal;
using executive::RunTask;
using executive::TaskConfig;
using executive::TaskOutcome;

int RunRun(const std::vector<std::string>& args) {
  ArgParser p("run",
              "Runs a task in the simulated world, planning hierarchically and in the now (HPN):\n"
              "the PR2 perceives the scene from its simulated clouds, the planner works on that\n"
              "world model only, every primitive (Scan, Look, Pick, Place) runs on the simulated\n"
              "robot, which checks its motions against the true scene, and the robot re-perceives\n"
              "after each. Success: the goal holds in the true simulated world and nothing but\n"
              "the handled object was touched. Writes report.json, plan_tree.dot/.svg, the\n"
              "collision maps before/ and after/ (PCD, PNG, OctoMap, world.json) and\n"
              "execution.gif into --out.");
  p.AddOption("scene", "FILE", "scene file", DefaultScenePath());
  p.AddOption("goal", "GOAL", "goal: fluents joined by ∧ (or 'and', '&')", kSwapGoal);
  p.AddOption("order", "ORDER",
              "goal order switch: box-first (the goal's objects in the order written) or "
              "soup-first (reversed)",
              "box-first");
  p.AddOption("seed", "N", "seed of the sensor noise, the settle errors and the motion planner",
              "1");
  p.AddOption("out", "DIR", "output folder (created)", "out");
  p.AddOption("max-replans", "N", "replans allowed over the run (default: the profile's, 5)");
  p.AddOption("stereo-strays", "FRACTION",
              "fraction of table-top pixels the simulated stereo camera returns as stray points "
              "above the table",
              "0.004");
  p.AddFlag("no-animation", "do not write execution.gif (faster)");
  AddProfileOption(p);
  p.AddFlag("quiet", "print nothing but the result line and errors");
  p.AddFlag("verbose", "also print the perceived objects and notes after every primitive");
  p.Parse(args);
  if (p.help_requested()) {
    std::cout << p.Help();
    return 0;
  }
  TaskConfig cfg;
  cfg.scene_path = p.Get("scene");
  cfg.goal_text = p.Get("goal");
  cfg.order = p.Get("order");
  cfg.seed = p.GetUint("seed");
  cfg.out = p.Get("out");
  const bool quiet = p.Flag("quiet");
  cfg.animation = !p.Flag("no-animation");
  cfg.profile = ProfileOption(p);
  if (p.Has("max-replans"))
    cfg.profile.hpn.max_replans = static_cast<int>(p.GetUint("max-replans"));
  cfg.verbose = p.Flag("verbose") && !quiet;
  if (cfg.order != "box-first" && cfg.order != "as-written" && cfg.order != "soup-first" &&
      cfg.order != "reversed") {
    throw UsageError("--order: expected box-first or soup-first, got '" + cfg.order + "'");
  }
  // Bad goals are usage errors, found before anything runs.
  try {
    planning::pickplace::ParseGoalFluents(cfg.goal_text);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--goal: ") + e.what());
  }
  cfg.sim.sensors.stereo.stray_fraction = p.GetDouble("stereo-strays");
  if (!(cfg.sim.sensors.stereo.stray_fraction >= 0 && cfg.sim.sensors.stereo.stray_fraction <= 1)) {
    throw UsageError("--stereo-strays: expected a fraction in 0 ... 1");
  }
  cfg.scene = worldmodel::LoadScene(cfg.scene_path);
  if (!quiet) {
    cfg.say = [](const std::string& line) {
      std::printf("%s\n", line.c_str());
      std::fflush(stdout);
    };
  }
  const TaskOutcome o = RunTask(cfg);

  const double planning_s = o.task_planning_s + o.motion_planning_s + o.perception_s;
  if (!quiet) {
    std::printf(
        "\n%zu primitives, %zu replans; planning %.2f s (task %.2f, motion %.2f, "
        "perception %.2f), robot time %.1f s\n",
        o.records.size(), o.replans.size(), planning_s, o.task_planning_s, o.motion_planning_s,
        o.perception_s, o.robot_s);
    for (const auto& t : o.truth) {
      if (t.checked) {
        std::printf("  truth: %s %s (%s is the scene's %s)\n", t.fluent.c_str(),
                    t.holds ? "holds" : "does NOT hold", t.object.c_str(), t.true_object.c_str());
      }
    }
    std::printf("wrote %s: report.json plan_tree.dot %s before/ after/%s\n",
                cfg.out.string().c_str(), o.svg_written ? "plan_tree.svg" : "",
                cfg.animation ? " execution.gif" : "");
  }
  if (!o.success) {
    std::fprintf(stderr, "pickplace run: %s\n", Clip(o.reason, 400).c_str());
    return 1;
  }
  std::printf(
      "pickplace run: success: %s holds in the true simulated world (%zu primitives, "
      "planning %.2f s)\n",
      cfg.goal_text.c_str(), o.records.size(), planning_s);
  return 0;
}

}  // namespace pickplace::apps
