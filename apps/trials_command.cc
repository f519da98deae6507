// pickplace trials: the swap task N times in one process with seeded variation and injected
// faults (issue 7); DIR/trials.json says how often it reached the goal, whether it ever touched
// a fixed solid, and what became of every fault.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>

#include "apps/cli.h"
#include "apps/commands.h"
#include "apps/json_writer.h"
#include "apps/task_run.h"
#include "planning/pickplace/goal_parser.h"
#include "worldmodel/scene_yaml.h"
#include "worldmodel/shape.h"

namespace pickplace::apps {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string>& FaultKinds() {
  static const std::vector<std::string> kinds = {"slip", "stereo_hole", "missing_sweep", "stop",
                                                 "colliding_path"};
  return kinds;
}

// SplitMix64: one well-mixed seed per run from the trials' seed.
std::uint64_t Mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

std::string Fmt(double v, int precision = 1) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", precision, v);
  return buf;
}

// How one movable object's start pose was varied.
struct ObjectVariation {
  std::string id;
  std::string region;  // the region it stayed in ("" when it stood in none)
  double dx_m = 0, dy_m = 0, dyaw_rad = 0;
  int draws = 0;  // draws until one was accepted (0: none was, the pose is the scene's)
};

struct Variation {
  std::vector<ObjectVariation> objects;
  double stereo_noise_scale = 1, laser_noise_scale = 1;
  double stray_fraction = 0;
  double settle_error_m = 0;
};

// Moves each movable object by up to +-max_shift_m in x and y and +-max_yaw_rad about the
// vertical, redrawing (up to 50 times) while its centre leaves the region it stood in or the
// scene's validation finds solids interpenetrating.
worldmodel::Scene VaryPoses(const worldmodel::Scene& base, double max_shift_m, double max_yaw_rad,
                            std::mt19937_64& rng, Variation* v) {
  worldmodel::Scene scene = base;
  std::uniform_real_distribution<double> shift(-max_shift_m, max_shift_m);
  std::uniform_real_distribution<double> yaw(-max_yaw_rad, max_yaw_rad);
  for (auto& object : scene.objects) {
    if (!object.movable) continue;
    ObjectVariation ov;
    ov.id = object.id;
    const Eigen::Isometry3d X0 = worldmodel::PoseOf(object.shape);
    const worldmodel::Region* region = nullptr;
    for (const auto& r : base.regions) {
      if (r.box.Contains(X0.translation())) {
        region = &r;
        break;
      }
    }
    if (region) ov.region = region->name;
    const worldmodel::Shape original = object.shape;
    for (int draw = 1; draw <= 50; ++draw) {
      const double dx = shift(rng), dy = shift(rng), dyaw = yaw(rng);
      Eigen::Isometry3d X = X0;
      X.translation() += Eigen::Vector3d(dx, dy, 0);
      X.linear() = Eigen::AngleAxisd(dyaw, Eigen::Vector3d::UnitZ()).matrix() * X0.linear();
      if (region && !region->box.Contains(X.translation())) continue;
      object.shape = worldmodel::WithPose(original, X);
      try {
        worldmodel::ValidateScene(scene, "varied scene");
      } catch (const std::invalid_argument&) {
        object.shape = original;
        continue;
      }
      ov.dx_m = dx;
      ov.dy_m = dy;
      ov.dyaw_rad = dyaw;
      ov.draws = draw;
      break;
    }
    v->objects.push_back(ov);
  }
  return scene;
}

struct FaultCounts {
  int injected = 0, fired = 0, recovered = 0;
};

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
              "series (its variation and faults; its motion plans may differ)",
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
  p.AddOption("max-replans", "N", "replans allowed per run", "5");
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
  const int max_replans = static_cast<int>(p.GetUint("max-replans"));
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
  const worldmodel::Scene base = worldmodel::LoadScene(scene_path);
  fs::create_directories(out);

  const auto wall0 = std::chrono::steady_clock::now();
  std::map<std::string, FaultCounts> fault_counts;
  for (const auto& k : FaultKinds()) fault_counts[k];
  std::map<std::string, std::pair<int, int>> per_order;  // runs, successes
  int successes = 0, collisions_with_fixed = 0;
  JsonWriter records;  // {"records": [...]}, spliced into trials.json at the end
  records.BeginObject();
  records.BeginArray("records");
  std::vector<std::pair<int, std::string>> failures;
  const drivers::sim::SimulatedRobotParams defaults;

  for (std::uint64_t i = first_run; i < first_run + runs; ++i) {
    const std::uint64_t run_seed = Mix(seed * 1000003ULL + i) % 1000000000ULL + 1;
    std::mt19937_64 rng(Mix(run_seed));
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    auto uniform = [&](double a, double b) { return a + (b - a) * unit(rng); };
    auto count = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
    TaskConfig cfg;
    cfg.scene_path = scene_path;
    cfg.goal_text = goal_text;
    cfg.order = order_opt == "alternate" ? (i % 2 == 0 ? "box-first" : "soup-first") : order_opt;
    cfg.seed = run_seed;
    cfg.max_replans = max_replans;
    cfg.safety_gate = gate;
    // Variation.
    Variation v;
    cfg.scene = VaryPoses(base, max_shift, max_yaw, rng, &v);
    v.stereo_noise_scale = uniform(0.5, 1.5);
    v.laser_noise_scale = uniform(0.5, 1.5);
    v.stray_fraction = defaults.sensors.stereo.stray_fraction * uniform(0.5, 1.5);
    v.settle_error_m = uniform(0.0, max_settle);
    cfg.sim.sensors.stereo.disparity_noise_px *= v.stereo_noise_scale;
    cfg.sim.sensors.laser.range_noise_m *= v.laser_noise_scale;
    cfg.sim.sensors.stereo.stray_fraction = v.stray_fraction;
    cfg.sim.settle_position_error_m = v.settle_error_m;
    // Faults: each enabled one with probability `rate`, at a count drawn where a swap reaches it
    // (it has some 4 picks, 30 stereo frames, 10 laser sweeps, 24 path steps, 8 arm commands).
    std::map<std::string, int> scheduled;
    drivers::sim::SimulatedFaults& f = cfg.sim.faults;
    for (const auto& kind : FaultKinds()) {
      const bool inject = enabled.count(kind) && unit(rng) < rate;
      const int k = kind == "slip"            ? count(1, 3)
                    : kind == "stereo_hole"   ? count(2, 14)
                    : kind == "missing_sweep" ? count(2, 6)
                    : kind == "stop"          ? count(1, 12)
                                              : count(1, 4);
      const double frac = uniform(0.3, 0.7);
      const double hole_area = uniform(0.2, 0.4);
      const double hu = uniform(0.3, 0.7), hv = uniform(0.3, 0.7);
      if (!inject) continue;
      scheduled[kind] = k;
      ++fault_counts[kind].injected;
      if (kind == "slip") {
        f.slip_on_grasp = k;
        f.slip_fraction = frac;
      } else if (kind == "stereo_hole") {
        f.stereo_hole_on_frame = k;
        f.hole_area_fraction = hole_area;
        f.hole_u = hu;
        f.hole_v = hv;
      } else if (kind == "missing_sweep") {
        f.missing_sweep = k;
      } else if (kind == "stop") {
        f.stop_on_path_step = k;
        f.stop_fraction = frac;
      } else {
        cfg.corrupt_motion = k;
      }
    }
    char dir[32];
    std::snprintf(dir, sizeof(dir), "run_%03llu", static_cast<unsigned long long>(i));
    if (keep_runs) {
      cfg.out = out / dir;
      cfg.write_world_outputs = keep_maps;
      cfg.animation = false;
    }

    if (verbose) {
      cfg.verbose = true;
      cfg.say = [](const std::string& line) { std::cout << line << "\n" << std::flush; };
    }
    TaskOutcome o;
    std::string error;
    try {
      o = RunTask(cfg);
    } catch (const std::exception& e) {
      // An exception is a defect, not an outcome: recorded as a failure with its message.
      error = e.what();
      o.success = false;
      o.reason = std::string("the run threw: ") + e.what();
    }
    per_order[cfg.order].first++;
    if (o.success) {
      ++successes;
      per_order[cfg.order].second++;
    } else {
      failures.emplace_back(static_cast<int>(i), o.reason);
    }
    collisions_with_fixed += o.collisions_with_fixed;
    std::set<std::string> fired_kinds;
    for (const auto& e : o.faults) {
      if (fired_kinds.insert(e.kind).second) {
        ++fault_counts[e.kind].fired;
        if (o.success) ++fault_counts[e.kind].recovered;
      }
    }

    // The record.
    records.BeginObject();
    records.Value("run", static_cast<long long>(i));
    records.Value("seed", static_cast<long long>(run_seed));
    records.Value("order", cfg.order);
    records.Value("success", o.success);
    if (!o.success) records.Value("reason", o.reason);
    records.BeginObject("variation");
    records.BeginArray("objects");
    for (const auto& ov : v.objects) {
      records.BeginObject();
      records.Value("id", ov.id);
      records.Value("region", ov.region);
      records.Value("dx_m", ov.dx_m);
      records.Value("dy_m", ov.dy_m);
      records.Value("dyaw_rad", ov.dyaw_rad);
      records.Value("draws", ov.draws);
      records.EndObject();
    }
    records.EndArray();
    records.Value("stereo_noise_scale", v.stereo_noise_scale);
    records.Value("laser_noise_scale", v.laser_noise_scale);
    records.Value("stray_fraction", v.stray_fraction);
    records.Value("settle_error_m", v.settle_error_m);
    records.EndObject();
    records.BeginObject("faults_scheduled");
    for (const auto& [kind, k] : scheduled) records.Value(kind.c_str(), k);
    records.EndObject();
    records.BeginArray("faults");
    for (const auto& e : o.faults) {
      records.BeginObject();
      records.Value("kind", e.kind);
      records.Value("count", e.count);
      records.Value("during", e.during);
      records.Value("detail", e.detail);
      records.Value("handled", e.handled);
      records.Value("recovered", o.success);
      records.EndObject();
    }
    records.EndArray();
    records.Value("primitives", o.records.size());
    records.BeginArray("replans");
    for (const auto& r : o.replans) {
      records.BeginObject();
      records.Value("depth", r.depth);
      records.Value("reason", r.reason);
      records.EndObject();
    }
    records.EndArray();
    records.Value("collisions_with_fixed", o.collisions_with_fixed);
    records.BeginArray("fixed_collisions");
    for (const auto& c : o.collisions) {
      if (!c.with_fixed) continue;
      records.BeginObject();
      records.Value("primitive", c.primitive);
      records.Value("step", c.contact.step);
      records.Value("part", c.contact.part);
      records.Value("hit", c.contact.hit);
      records.Value("depth_m", c.contact.depth_m);
      records.EndObject();
    }
    records.EndArray();
    records.Value("forbidden_collisions", o.forbidden_collisions);
    records.Value("planning_cpu_s", o.planning_cpu_s);
    records.Value("planning_cpu_total_s", o.planning_cpu_total_s);
    records.Value("planning_s", o.task_planning_s + o.motion_planning_s + o.perception_s);
    records.Value("robot_time_s", o.robot_s);
    records.Value("wall_time_s", o.wall_s);
    if (keep_runs && error.empty()) records.Value("report", std::string(dir) + "/report.json");
    records.EndObject();

    if (!quiet) {
      std::string line = "run " + std::to_string(i + 1) + "/" + std::to_string(first_run + runs) +
                         " " + cfg.order + ": " + (o.success ? "success" : "FAILED") + ", " +
                         std::to_string(o.replans.size()) +
                         (o.replans.size() == 1 ? " replan" : " replans") + ", faults: ";
      if (scheduled.empty()) line += "none";
      bool first = true;
      for (const auto& [kind, k] : scheduled) {
        line += (first ? "" : " ") + kind + "(" +
                (!fired_kinds.count(kind) ? "not fired"
                 : o.success              ? "recovered"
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
  }
  records.EndArray();
  records.EndObject();
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  JsonWriter j;
  j.BeginObject();
  j.Value("command", "trials");
  j.Value("scene", base.name);
  j.Value("scene_file", scene_path);
  j.Value("goal", goal_text);
  j.Value("seed", static_cast<long long>(seed));
  j.Value("runs", static_cast<long long>(runs));
  j.Value("successes", successes);
  j.Value("success_rate", static_cast<double>(successes) / static_cast<double>(runs));
  j.Value("collisions_with_fixed", collisions_with_fixed);
  j.Value("collisions_with_fixed_means",
          "contacts of the true robot (arm, gripper, held object) with a non-movable solid: the "
          "table, the cabinet's parts, the books; not the floor or the robot's own body");
  j.BeginObject("orders");
  for (const auto& [order, c] : per_order) {
    j.BeginObject(order.c_str());
    j.Value("runs", c.first);
    j.Value("successes", c.second);
    j.EndObject();
  }
  j.EndObject();
  j.BeginObject("faults");
  for (const auto& [kind, c] : fault_counts) {
    j.BeginObject(kind.c_str());
    j.Value("injected", c.injected);
    j.Value("fired", c.fired);
    j.Value("recovered", c.recovered);
    j.EndObject();
  }
  j.EndObject();
  j.BeginObject("settings");
  j.Value("order", order_opt);
  j.BeginArray("faults_enabled");
  for (const auto& k : enabled) j.Value(nullptr, k);
  j.EndArray();
  j.Value("fault_rate", rate);
  j.Value("max_replans", max_replans);
  j.Value("max_shift_m", max_shift);
  j.Value("max_yaw_rad", max_yaw);
  j.Value("max_settle_error_m", max_settle);
  j.Value("safety_gate", gate);
  j.Value("note",
          "a fault counts as fired once per run however often; recovered: it fired and the run "
          "still reached the goal. OMPL takes one seed per process, so a run's motion plans "
          "depend on the runs before it: 'pickplace run --seed' repeats its sensors and "
          "settle errors, not its motions");
  j.EndObject();
  j.BeginArray("failures");
  for (const auto& [run, reason] : failures) {
    j.BeginObject();
    j.Value("run", run);
    j.Value("reason", reason);
    j.EndObject();
  }
  j.EndArray();
  j.Value("wall_time_s", wall_s);
  j.Value("mean_wall_time_s", wall_s / static_cast<double>(runs));
  j.EndObject();
  // The records, written by their own writer, spliced in as the last member.
  std::string text = j.str();
  const std::string recs = records.str();
  const std::size_t open = recs.find('{'), close_recs = recs.rfind('}');
  std::string inner = recs.substr(open + 1, close_recs - open - 1);
  while (!inner.empty() && (inner.back() == '\n' || inner.back() == ' ')) inner.pop_back();
  text = text.substr(0, text.rfind('}'));
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  text += "," + inner + "\n}\n";
  {
    std::ofstream f(out / "trials.json");
    f << text;
    if (!f) throw std::runtime_error((out / "trials.json").string() + ": cannot write");
  }
  std::printf(
      "pickplace trials: %d/%llu runs reached the goal (%.1f %%), %d collisions with fixed "
      "solids, %.1f s per run; wrote %s\n",
      successes, static_cast<unsigned long long>(runs), 100.0 * successes / runs,
      collisions_with_fixed, wall_s / runs, (out / "trials.json").string().c_str());
  return 0;
}

}  // namespace pickplace::apps
