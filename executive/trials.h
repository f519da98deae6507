#pragma once

// A trials series: the task run N times, each run with seeded variation (object start poses,
// sensor noise, stray points, settle error) and injected faults, judged against the true
// simulated world; what `pickplace trials` runs and DIR/trials.json reports.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "executive/task_run.h"
#include "worldmodel/scene.h"

namespace pickplace::executive {

/// The faults a series can inject: "slip", "stereo_hole", "missing_sweep", "stop",
/// "colliding_path".
const std::vector<std::string>& FaultKinds();

/// What to run.
struct TrialsConfig {
  worldmodel::Scene base;  ///< the scene every run varies
  std::string scene_path;  ///< for reports
  std::string goal_text = kSwapGoal;
  std::uint64_t runs = 10;
  std::uint64_t first_run = 0;  ///< the number of the first run (0-based)
  std::uint64_t seed = 1;       ///< each run's seed, variation and faults follow from it
  /// "box-first", "soup-first" or "alternate" (even runs box first, odd soup first).
  std::string order = "alternate";
  std::set<std::string> faults;  ///< enabled, from FaultKinds()
  double fault_rate = 0.3;       ///< probability that each enabled fault is injected in a run
  double max_shift_m = 0.02;     ///< object start poses move by up to this in x and y
  double max_yaw_rad = 0.2;      ///< and turn by up to this
  double max_settle_error_m = 0.008;
  /// The parameter profile every run uses (replans included).
  Profile profile;
  bool safety_gate = true;
  std::filesystem::path out;  ///< the output folder: trials.json (and run_NNN/ with keep_runs)
  bool keep_runs = false;     ///< each run's report.json and plan tree into run_NNN/
  bool keep_maps = false;     ///< with keep_runs, each run's collision maps before and after
  /// Every run's progress and perceived objects (as `pickplace run --verbose`); none when empty.
  std::function<void(const std::string&)> say;
};

/// How one movable object's start pose was varied.
struct ObjectVariation {
  std::string id;
  std::string region;  ///< the region it stayed in ("" when it stood in none)
  double dx_m = 0, dy_m = 0, dyaw_rad = 0;
  int draws = 0;  ///< draws until one was accepted (0: none was, the pose is the scene's)
};

/// How one run differs from the scene.
struct Variation {
  std::vector<ObjectVariation> objects;
  double stereo_noise_scale = 1, laser_noise_scale = 1;
  double stray_fraction = 0;
  double settle_error_m = 0;
};

/// One run of a series, drawn from the series' seed and the run's number alone (so that
/// `--first K --runs 1` draws run K of a longer series).
struct TrialRun {
  std::uint64_t index = 0;
  std::uint64_t seed = 0;
  TaskConfig task;
  Variation variation;
  std::map<std::string, int> scheduled;  ///< fault kind -> the count it fires at
  std::string dir;                       ///< "run_NNN"
};

/// Draws run `index` of the series.
TrialRun DrawTrialRun(const TrialsConfig& config, std::uint64_t index);

/// A run and what it came to.
struct TrialResult {
  TrialRun run;
  TaskOutcome outcome;  ///< report_json dropped once written
  std::string error;    ///< the exception a run threw (a defect, counted as a failure)
  std::set<std::string> fired_kinds;  ///< the faults that fired
};

/// A series' counts, from its results.
struct TrialsSummary {
  struct FaultCounts {
    int injected = 0, fired = 0, recovered = 0;
  };
  int runs = 0, successes = 0, collisions_with_fixed = 0;
  std::map<std::string, std::pair<int, int>> per_order;  ///< runs, successes
  std::map<std::string, FaultCounts> faults;
  std::vector<std::pair<int, std::string>> failures;  ///< run number, reason
  double wall_s = 0;
};

/// The summary of `results`.
TrialsSummary Summarize(const std::vector<TrialResult>& results);

/// Runs the series, calling `on_run` after each run, and writes DIR/trials.json. Throws
/// std::runtime_error when an output cannot be written; a run that throws is recorded as a
/// failure with its message.
TrialsSummary RunTrials(const TrialsConfig& config,
                        const std::function<void(const TrialResult&)>& on_run = {});

}  // namespace pickplace::executive
