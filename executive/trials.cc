#include "executive/trials.h"

#include <chrono>
#include <cstdio>
#include <exception>
#include <fstream>
#include <random>
#include <stdexcept>

#include "executive/reports.h"
#include "worldmodel/scene_yaml.h"
#include "worldmodel/shape.h"

namespace pickplace::executive {
namespace {

// SplitMix64: one well-mixed seed per run from the trials' seed.
std::uint64_t Mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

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

// Faults: each enabled one with probability `rate`, at a count drawn where a swap reaches it
// (it has some 4 picks, 30 stereo frames, 10 laser sweeps, 24 path steps, 8 arm commands). Every
// kind draws its numbers whether or not it is injected, so that enabling one moves no other.
void ScheduleFaults(const TrialsConfig& config, std::mt19937_64& rng, TrialRun* run) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double a, double b) { return a + (b - a) * unit(rng); };
  auto count = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  drivers::sim::SimulatedFaults& f = run->task.sim.faults;
  for (const auto& kind : FaultKinds()) {
    const bool inject = config.faults.count(kind) && unit(rng) < config.fault_rate;
    const int k = kind == "slip"            ? count(1, 3)
                  : kind == "stereo_hole"   ? count(2, 14)
                  : kind == "missing_sweep" ? count(2, 6)
                  : kind == "stop"          ? count(1, 12)
                                            : count(1, 4);
    const double frac = uniform(0.3, 0.7);
    const double hole_area = uniform(0.2, 0.4);
    const double hu = uniform(0.3, 0.7), hv = uniform(0.3, 0.7);
    if (!inject) continue;
    run->scheduled[kind] = k;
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
      run->task.corrupt_motion = k;
    }
  }
}

}  // namespace

const std::vector<std::string>& FaultKinds() {
  static const std::vector<std::string> kinds = {"slip", "stereo_hole", "missing_sweep", "stop",
                                                 "colliding_path"};
  return kinds;
}

TrialRun DrawTrialRun(const TrialsConfig& config, std::uint64_t i) {
  static const drivers::sim::SimulatedRobotParams defaults;
  TrialRun run;
  run.index = i;
  run.seed = Mix(config.seed * 1000003ULL + i) % 1000000000ULL + 1;
  std::mt19937_64 rng(Mix(run.seed));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double a, double b) { return a + (b - a) * unit(rng); };
  TaskConfig& cfg = run.task;
  cfg.scene_path = config.scene_path;
  cfg.goal_text = config.goal_text;
  cfg.order =
      config.order == "alternate" ? (i % 2 == 0 ? "box-first" : "soup-first") : config.order;
  cfg.seed = run.seed;
  cfg.profile = config.profile;
  cfg.safety_gate = config.safety_gate;
  // Variation.
  Variation& v = run.variation;
  cfg.scene = VaryPoses(config.base, config.max_shift_m, config.max_yaw_rad, rng, &v);
  v.stereo_noise_scale = uniform(0.5, 1.5);
  v.laser_noise_scale = uniform(0.5, 1.5);
  v.stray_fraction = defaults.sensors.stereo.stray_fraction * uniform(0.5, 1.5);
  v.settle_error_m = uniform(0.0, config.max_settle_error_m);
  cfg.sim.sensors.stereo.disparity_noise_px *= v.stereo_noise_scale;
  cfg.sim.sensors.laser.range_noise_m *= v.laser_noise_scale;
  cfg.sim.sensors.stereo.stray_fraction = v.stray_fraction;
  cfg.sim.settle_position_error_m = v.settle_error_m;
  ScheduleFaults(config, rng, &run);
  char dir[32];
  std::snprintf(dir, sizeof(dir), "run_%03llu", static_cast<unsigned long long>(i));
  run.dir = dir;
  if (config.keep_runs) {
    cfg.out = config.out / dir;
    cfg.write_world_outputs = config.keep_maps;
    cfg.animation = false;
  }
  if (config.say) {
    cfg.verbose = true;
    cfg.say = config.say;
  }
  return run;
}

TrialsSummary Summarize(const std::vector<TrialResult>& results) {
  TrialsSummary s;
  for (const auto& k : FaultKinds()) s.faults[k];
  for (const auto& r : results) {
    const TaskOutcome& o = r.outcome;
    ++s.runs;
    for (const auto& [kind, k] : r.run.scheduled) ++s.faults[kind].injected;
    s.per_order[r.run.task.order].first++;
    if (o.success) {
      ++s.successes;
      s.per_order[r.run.task.order].second++;
    } else {
      s.failures.emplace_back(static_cast<int>(r.run.index), o.reason);
    }
    s.collisions_with_fixed += o.collisions_with_fixed;
    for (const auto& kind : r.fired_kinds) {
      ++s.faults[kind].fired;
      if (o.success) ++s.faults[kind].recovered;
    }
  }
  return s;
}

TrialsSummary RunTrials(const TrialsConfig& config,
                        const std::function<void(const TrialResult&)>& on_run) {
  const auto wall0 = std::chrono::steady_clock::now();
  std::vector<TrialResult> results;
  for (std::uint64_t i = config.first_run; i < config.first_run + config.runs; ++i) {
    TrialResult r;
    r.run = DrawTrialRun(config, i);
    try {
      r.outcome = RunTask(r.run.task);
    } catch (const std::exception& e) {
      // An exception is a defect, not an outcome: recorded as a failure with its message.
      r.error = e.what();
      r.outcome = TaskOutcome{};
      r.outcome.success = false;
      r.outcome.reason = std::string("the run threw: ") + e.what();
    }
    r.outcome.report_json.clear();
    for (const auto& e : r.outcome.faults) r.fired_kinds.insert(e.kind);
    results.push_back(std::move(r));
    if (on_run) on_run(results.back());
  }
  TrialsSummary summary = Summarize(results);
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const std::filesystem::path path = config.out / "trials.json";
  std::ofstream f(path);
  f << TrialsJson(config, summary, results);
  if (!f) throw std::runtime_error(path.string() + ": cannot write");
  return summary;
}

}  // namespace pickplace::executive
