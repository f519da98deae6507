// pickplace trials: the swap task N times in one process with seeded variation and injected
// faults (executive/trials.h); DIR/trials.json says how often it reached the goal, whether it
// ever touched a fixed solid, and what became of every fault.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "apps/cli.h"
#include "apps/commands.h"
#include "apps/profile_option.h"
#include "executive/trials.h"
#include "planning/pickplace/goal_parser.h"
#include "worldmodel/scene_yaml.h"

namespace pickplace::apps {

using executive::FaultKinds;
using executive::kSwapGoal;
using executive::TrialResult;
using executive::TrialsConfig;
namespace {

namespace fs = std::filesystem;

std::string Fmt(double v, int precision = 1) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", precision, v);
  return buf;
}

// The progress line of one run.
void PrintRun(const TrialResult& r, std::uint64_t last) {
  const executive::TaskOutcome& o = r.outcome;
  std::string line = "run " + std::to_string(r.run.index + 1) + "/" + std::to_string(last) + " " +
                     r.run.task.order + ": " + (o.success ? "success" : "FAILED") + ", " +
                     std::to_string(o.replans.size()) +
                     (o.replans.size() == 1 ? " replan" : " replans") + ", faults: ";
  if (r.run.scheduled.empty()) line += "none";
  bool first = true;
  for (const auto& [kind, k] : r.run.scheduled) {
    line += (first ? "" : " ") + kind + "(" +
            (!r.fired_kinds.count(kind) ? "not fired"
             : o.success                ? "recovered"
                                        : "not recovered") +
            ")";
    first = false;
  }
  line += ", " + Fmt(o.wall_s) + " s";
  if (o.collisions_with_fixed > 0) {
    line += ", " + std::to_string(o.collisions_with_fixed) + " collisions with fixed solids";
  }
  if (!o.success)
    line += " -- " + (o.reason.size() > 160 ? o.reason.substr(0, 157) + "..." : o.reason);
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

}  // namespace

int RunTrials(const std::vector<std::string>& args) {
  ArgParser p("trials",
              "Runs the task (the swap by default) N times in one process, each run with seeded\n"
              "variation (object start poses within their regions, sensor noise, stray stereo\n"
              "points, settle error) and injected faults (a grasp that slips, a stereo frame with\n"
              "a hole, a laser sweep that never arrives, an arm that stops half way, a motion\n"
              "planner answer through a fixed solid). Success is judged against the true\n"
              "simulated world, as in 'pickplace run'. Prints one line per run and writes\n"
              "DIR/trials.json: runs, successes, success_rate, collisions_with_fixed, per order\n"
              "and per fault counts, and one record per run. Exits 0 once the file is written.");
  p.AddOption("scene", "FILE", "scene file", DefaultScenePath());
  p.AddOption("goal", "GOAL", "goal: fluents joined by ∧ (or 'and', '&')", kSwapGoal);
  p.AddOption("runs", "N", "number of runs (at least 1)", "10");
  p.AddOption("first", "K",
              "number of the first run (0-based): --first K --runs 1 repeats run K of a longer "
              "series exactly",
              "0");
  p.AddOption("seed", "S", "seed of the trials: each run's seed, variation and faults follow", "1");
  p.AddOption("out", "DIR", "output folder (created): trials.json", "trials");
  p.AddOption("order", "ORDER",
              "box-first, soup-first, or alternate (even runs box-first, odd soup-first)",
              "alternate");
  p.AddOption("faults", "LIST",
              "all, none, or a comma list of slip, stereo_hole, missing_sweep, stop, "
              "colliding_path",
              "all");
  p.AddOption("fault-rate", "P", "probability that each enabled fault is injected in a run", "0.3");
  p.AddOption("max-replans", "N", "replans allowed per run (default: the profile's, 5)");
  p.AddOption("max-shift", "METRES", "object start poses move by up to this in x and y", "0.02");
  p.AddOption("max-yaw", "RADIANS", "object start poses turn by up to this", "0.2");
  p.AddOption("max-settle-error", "METRES", "settle error of placed objects drawn up to this",
              "0.008");
  p.AddFlag("keep-runs", "also write each run's report.json and plan tree into DIR/run_NNN/");
  p.AddFlag("keep-maps",
            "with --keep-runs, also each run's collision maps before and after (before/, after/: "
            "collision_map.pcd, laser.bt, world.json, pictures)");
  p.AddFlag("no-gate",
            "run without the safety gate (colliding planner answers then reach the robot)");
  AddProfileOption(p);
  p.AddFlag("quiet", "print nothing but the summary line and errors");
  p.AddFlag("verbose",
            "also print every run's progress (levels, steps, primitives) and the perceived "
            "objects after every primitive, as 'pickplace run --verbose' does");
  p.Parse(args);
  if (p.help_requested()) {
    std::cout << p.Help();
    return 0;
  }
  const std::string scene_path = p.Get("scene");
  const std::string goal_text = p.Get("goal");
  const std::uint64_t runs = p.GetUint("runs");
  if (runs < 1 || runs > 100000) throw UsageError("--runs: expected 1 ... 100000");
  const std::uint64_t first_run = p.GetUint("first");
  if (first_run > 1000000) throw UsageError("--first: expected 0 ... 1000000");
  const std::uint64_t seed = p.GetUint("seed");
  const fs::path out = p.Get("out");
  const std::string order_opt = p.Get("order");
  if (order_opt != "box-first" && order_opt != "soup-first" && order_opt != "alternate") {
    throw UsageError("--order: expected box-first, soup-first or alternate, got '" + order_opt +
                     "'");
  }
  std::set<std::string> enabled;
  {
    const std::string f = p.Get("faults");
    if (f == "all") {
      enabled.insert(FaultKinds().begin(), FaultKinds().end());
    } else if (f != "none") {
      std::stringstream ss(f);
      std::string item;
      while (std::getline(ss, item, ',')) {
        if (std::find(FaultKinds().begin(), FaultKinds().end(), item) == FaultKinds().end()) {
          throw UsageError("--faults: unknown fault '" + item +
                           "' (expected all, none, or slip, stereo_hole, missing_sweep, stop, "
                           "colliding_path)");
        }
        enabled.insert(item);
      }
      if (enabled.empty()) throw UsageError("--faults: empty list");
    }
  }
  const double rate = p.GetDouble("fault-rate");
  if (!(rate >= 0 && rate <= 1)) throw UsageError("--fault-rate: expected a probability 0 ... 1");
  const double max_shift = p.GetDouble("max-shift");
  const double max_yaw = p.GetDouble("max-yaw");
  const double max_settle = p.GetDouble("max-settle-error");
  if (!(max_shift >= 0 && max_shift <= 0.1)) throw UsageError("--max-shift: expected 0 ... 0.1");
  if (!(max_yaw >= 0 && max_yaw <= 1.0)) throw UsageError("--max-yaw: expected 0 ... 1");
  if (!(max_settle >= 0 && max_settle <= 0.05)) {
    throw UsageError("--max-settle-error: expected 0 ... 0.05");
  }
  const bool keep_runs = p.Flag("keep-runs");
  const bool keep_maps = p.Flag("keep-maps");
  if (keep_maps && !keep_runs) throw UsageError("--keep-maps: needs --keep-runs");
  const bool gate = !p.Flag("no-gate");
  const bool quiet = p.Flag("quiet");
  const bool verbose = p.Flag("verbose") && !quiet;
  try {
    planning::pickplace::ParseGoalFluents(goal_text);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--goal: ") + e.what());
  }
  TrialsConfig config;
  config.base = worldmodel::LoadScene(scene_path);
  config.scene_path = scene_path;
  config.goal_text = goal_text;
  config.runs = runs;
  config.first_run = first_run;
  config.seed = seed;
  config.order = order_opt;
  config.faults = enabled;
  config.fault_rate = rate;
  config.max_shift_m = max_shift;
  config.max_yaw_rad = max_yaw;
  config.max_settle_error_m = max_settle;
  config.profile = ProfileOption(p);
  if (p.Has("max-replans"))
    config.profile.hpn.max_replans = static_cast<int>(p.GetUint("max-replans"));
  config.safety_gate = gate;
  config.out = out;
  config.keep_runs = keep_runs;
  config.keep_maps = keep_maps;
  if (verbose)
    config.say = [](const std::string& line) { std::cout << line << "\n" << std::flush; };
  fs::create_directories(out);

  const auto summary = executive::RunTrials(config, [&](const TrialResult& r) {
    if (!quiet) PrintRun(r, first_run + runs);
  });
  std::printf(
      "pickplace trials: %d/%llu runs reached the goal (%.1f %%), %d collisions with fixed "
      "solids, %.1f s per run; wrote %s\n",
      summary.successes, static_cast<unsigned long long>(runs), 100.0 * summary.successes / runs,
      summary.collisions_with_fixed, summary.wall_s / runs, (out / "trials.json").string().c_str());
  return 0;
}

}  // namespace pickplace::apps
