// pickplace run: the main job (issue 5). HPN plans hierarchically and in the now on the world
// model perceived from the simulated PR2's clouds; every primitive runs on the simulated robot,
// which checks its motions against the true scene; success is judged against that truth.
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>

#include "apps/cli.h"
#include "apps/commands.h"
#include "apps/json_writer.h"
#include "apps/robot_executor.h"
#include "apps/world_outputs.h"
#include "drivers/pictures/map_pictures.h"
#include "drivers/sim/execution_animation.h"
#include "drivers/sim/simulated_robot.h"
#include "planning/hpn/hpn.h"
#include "planning/motion/collision_checker.h"
#include "planning/pickplace/domain.h"
#include "planning/pickplace/fluents.h"
#include "planning/pickplace/goal_parser.h"
#include "worldmodel/overlap.h"
#include "worldmodel/scene_yaml.h"
#include "worldmodel/world_from_scene.h"

namespace pickplace::apps {
namespace {

namespace fs = std::filesystem;
namespace hpn = planning::hpn;
namespace pp = planning::pickplace;

constexpr char kSwapGoal[] = "KIn(thing1, loc_back) \xE2\x88\xA7 KIn(thing0, loc_front)";

double CpuSeconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

// "PickPrimitive" -> "Pick".
std::string ShortName(const std::string& primitive) {
  const std::string suffix = "Primitive";
  if (primitive.size() > suffix.size() &&
      primitive.compare(primitive.size() - suffix.size(), suffix.size(), suffix) == 0) {
    return primitive.substr(0, primitive.size() - suffix.size());
  }
  return primitive;
}

std::string Clip(const std::string& s, std::size_t n = 150) {
  return s.size() <= n ? s : s.substr(0, n - 3) + "...";
}

Eigen::Vector3d TrueCentreInBase(const worldmodel::Scene& truth, const std::string& id) {
  return worldmodel::BaseLinkPose(truth.robot).inverse() *
         worldmodel::PoseOf(truth.FindObject(id)->shape).translation();
}

// The true movable object nearest a perceived position (base_link), within `max_m`.
std::string NearestTrueObject(const worldmodel::Scene& truth, const Eigen::Vector3d& p_base,
                              double max_m = 0.06) {
  std::string best;
  double best_d = max_m;
  for (const auto& o : truth.objects) {
    if (!o.movable) continue;
    const double d = (TrueCentreInBase(truth, o.id) - p_base).norm();
    if (d < best_d) {
      best_d = d;
      best = o.id;
    }
  }
  return best;
}

// The solid a true object rests on (the highest top surface under its centre, at its bottom).
std::string TrueSupportOf(const worldmodel::Scene& truth, const std::string& id) {
  const worldmodel::SceneObject* o = truth.FindObject(id);
  if (!o) return "";
  const double bottom = worldmodel::Support(o->shape, -Eigen::Vector3d::UnitZ()).z();
  const Eigen::Vector3d c = worldmodel::PoseOf(o->shape).translation();
  std::string best;
  double best_top = -1;
  for (const auto& s : worldmodel::SceneSolids(truth)) {
    if (s.id == id) continue;
    const double top = worldmodel::Support(s.shape, Eigen::Vector3d::UnitZ()).z();
    if (std::abs(top - bottom) > 0.02 || top < best_top) continue;
    if (worldmodel::Contains(s.shape, Eigen::Vector3d(c.x(), c.y(), top - 1e-4))) {
      best_top = top;
      best = s.id;
    }
  }
  return best;
}

// What became of one goal fluent in the true scene.
struct TruthFluent {
  std::string fluent;
  std::string object;       // the planner's id
  std::string true_object;  // the scene's object it stands for
  std::string region;
  bool checked = false;
  bool holds = false;
  std::string note;
};

struct Options {
  std::string scene_path;
  std::string goal_text;
  std::string order;
  std::uint64_t seed = 1;
  fs::path out;
  bool quiet = false;
  bool animation = true;
  int max_replans = 5;
};

}  // namespace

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
  p.AddOption("max-replans", "N", "replans allowed over the run", "5");
  p.AddOption("stereo-strays", "FRACTION",
              "fraction of table-top pixels the simulated stereo camera returns as stray points "
              "above the table",
              "0.004");
  p.AddFlag("no-animation", "do not write execution.gif (faster)");
  p.AddFlag("quiet", "print nothing but the result line and errors");
  p.AddFlag("verbose", "also print the perceived objects and notes after every primitive");
  p.Parse(args);
  if (p.help_requested()) {
    std::cout << p.Help();
    return 0;
  }
  Options o;
  o.scene_path = p.Get("scene");
  o.goal_text = p.Get("goal");
  o.order = p.Get("order");
  o.seed = p.GetUint("seed");
  o.out = p.Get("out");
  o.quiet = p.Flag("quiet");
  o.animation = !p.Flag("no-animation");
  o.max_replans = static_cast<int>(p.GetUint("max-replans"));
  const bool verbose = p.Flag("verbose") && !o.quiet;
  pp::GoalOrder order;
  if (o.order == "box-first" || o.order == "as-written") {
    order = pp::GoalOrder::kAsWritten;
  } else if (o.order == "soup-first" || o.order == "reversed") {
    order = pp::GoalOrder::kReversed;
  } else {
    throw UsageError("--order: expected box-first or soup-first, got '" + o.order + "'");
  }
  // Bad goals are usage errors, found before anything runs.
  std::vector<hpn::Fluent> fluents;
  try {
    fluents = pp::ParseGoalFluents(o.goal_text);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--goal: ") + e.what());
  }
  const hpn::Goal goal(fluents);
  const worldmodel::Scene scene = worldmodel::LoadScene(o.scene_path);
  fs::create_directories(o.out);
  fs::create_directories(o.out / "before");
  fs::create_directories(o.out / "after");
  auto say = [&](const std::string& line) {
    if (!o.quiet) std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  };
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = CpuSeconds();

  // The simulated PR2, with the animation watching it.
  drivers::sim::SimulatedRobotParams sim_params;
  sim_params.sensors.stereo.stray_fraction = p.GetDouble("stereo-strays");
  if (!(sim_params.sensors.stereo.stray_fraction >= 0 &&
        sim_params.sensors.stereo.stray_fraction <= 1)) {
    throw UsageError("--stereo-strays: expected a fraction in 0 ... 1");
  }
  drivers::sim::SimulatedRobot sim(scene, sim_params, o.seed);
  const auto regions = worldmodel::RegionsInBase(scene);
  std::optional<drivers::sim::ExecutionAnimation> animation;
  std::string caption = "start";
  if (o.animation) {
    Eigen::Vector3d target = Eigen::Vector3d(0.75, -0.25, 0.75);
    if (!regions.empty()) {
      target.setZero();
      for (const auto& r : regions) target += r.box.center();
      target /= static_cast<double>(regions.size());
    }
    drivers::PictureView view = drivers::ViewFromRobotSide(target, 1.5, 0.6);
    view.width = 640;
    view.height = 480;
    animation.emplace((o.out / "execution.gif").string(), view, 8);
    sim.SetObserver([&](const drivers::sim::SimulatedMoment& m) {
      animation->AddFrame(m.truth, caption + (m.step.empty() ? "" : ": " + m.step));
    });
  }

  // The executor: the robot followed by perception.
  PrimitiveRunnerParams runner_params;
  // Laser returns of a known object's faces scatter by the range noise (1 cm, one sigma) beyond
  // the 3 cm default margin; the arm reaching past the shelf's front edge met those cells and the
  // next motion could not start. 3 sigma plus half a 2 cm cell's diagonal.
  runner_params.perception.collision_map.laser_known_margin_m = 0.047;
  planning::motion::PickPlaceParams motion_params;
  motion_params.move.seed = static_cast<unsigned>(o.seed);
  RobotExecutor executor(sim, regions, runner_params, motion_params);
  bool wrote_before = false, write_after = false;
  executor.runner().SetPerceivedCallback(
      [&](const pipeline::PerceptionResult& r, const pipeline::SensorFrame& frame) {
        if (!wrote_before) {  // the first look: a full scan
          WriteWorldOutputs(r, frame.stereo, o.scene_path, (o.out / "before").string());
          wrote_before = true;
        }
        if (write_after)
          WriteWorldOutputs(r, frame.stereo, o.scene_path, (o.out / "after").string());
      });
  // Which true object each planner id stands for (the planner never reads this), and the true
  // object each primitive handled.
  std::map<std::string, std::string> true_of;
  auto learn_ids = [&]() {
    for (const auto& obj : executor.world().model().objects) {
      if (true_of.count(obj.id)) continue;
      const std::string t = NearestTrueObject(sim.truth(), obj.box.center());
      if (!t.empty()) true_of[obj.id] = t;
    }
  };
  std::optional<std::string> held_before;
  std::vector<std::string> handled_true;
  int executed_count = 0;
  executor.SetExecutedCallback([&](const PrimitiveRecord& rec) {
    std::string handled;
    if (rec.name == pp::kPickPrimitive && sim.held()) handled = *sim.held();
    if (rec.name == pp::kPlacePrimitive && held_before) handled = *held_before;
    if (handled.empty() && !rec.handled.empty() && true_of.count(rec.handled)) {
      handled = true_of[rec.handled];
    }
    handled_true.push_back(handled);
    held_before = sim.held();
    learn_ids();
    if (verbose) {
      const auto& w = executor.world();
      for (const auto& obj : w.model().objects) {
        const Eigen::Vector3d c = obj.box.center();
        std::printf("    perceived %s at (%.3f, %.3f, %.3f)%s\n", obj.id.c_str(), c.x(), c.y(),
                    c.z(), obj.cylinder ? " round" : "");
      }
      for (const auto& obj : sim.truth().objects) {
        if (!obj.movable) continue;
        const Eigen::Vector3d c = TrueCentreInBase(sim.truth(), obj.id);
        std::printf("    true %s at (%.3f, %.3f, %.3f)\n", obj.id.c_str(), c.x(), c.y(), c.z());
      }
      for (const auto& n : w.model().notes) std::printf("    note: %s\n", n.c_str());
      // Where the arm now stands in the new world model, as the planner will check it.
      const planning::motion::CollisionChecker checker(w.model().collision_map,
                                                       motion_params.checker);
      for (const auto& contact : checker.Contacts(w.robot().arm)) {
        std::printf(
            "    arm now touches (%s, link %d): %s %s\n",
            contact.part == planning::motion::CollisionContact::Part::kArm ? "arm" : "held",
            contact.link, contact.self ? "robot body" : "world",
            contact.hit.object_id.empty()
                ? (contact.hit.layer == worldmodel::CollisionLayer::kStereoPoints ? "stereo points"
                                                                                  : "laser cells")
                : contact.hit.object_id.c_str());
      }
    }
  });

  say("pickplace run: scene '" + scene.name + "', goal " + o.goal_text + ", order " + o.order +
      ", seed " + std::to_string(o.seed));
  executor.Start();
  learn_ids();
  pp::ValidateGoal(goal, executor.world());

  pp::DomainParams domain_params;
  domain_params.placement_order = pp::PlacementOrder(fluents, order);
  pp::DomainStats domain_stats;
  const hpn::Domain domain = pp::MakePickPlaceDomain(domain_params, &domain_stats);
  hpn::HpnParams hpn_params;
  hpn_params.max_replans = o.max_replans;
  hpn::Hpn planner(domain, hpn_params);
  planner.SetProgressCallback([&](const hpn::ProgressEvent& e) {
    if (e.kind == hpn::ProgressKind::kExecuting) {
      ++executed_count;
      caption = "#" + std::to_string(executed_count) + " " + e.step;
    }
    if (o.quiet) return;
    std::string line(2 * e.depth, ' ');
    line += "[depth " + std::to_string(e.depth) + "] " + hpn::ProgressKindName(e.kind);
    if (!e.step.empty()) line += ": " + e.step;
    if (e.kind == hpn::ProgressKind::kPlanning || e.kind == hpn::ProgressKind::kAchieved) {
      line += " goal " + e.goal;
      if (!e.abstraction.empty()) line += " at " + e.abstraction;
    }
    if (!e.detail.empty()) line += " -- " + e.detail;
    say(Clip(line, 200));
  });
  const hpn::HpnResult result = planner.Run(goal, executor);
  // A final scan: the collision map after, and the final world model the goal is checked in.
  caption = "final scan";
  write_after = true;
  executor.Rescan();
  const auto& final_world = executor.world();
  const bool final_goal_holds = goal.Holds(final_world);
  if (animation) animation->Finish();

  // The truth: every In/KIn of the goal against the true scene, and every collision.
  std::vector<TruthFluent> truth_fluents;
  bool truth_holds = true;
  for (const auto& f : fluents) {
    TruthFluent t;
    t.fluent = f.Name();
    const pp::InFluent* in = f.As<pp::InFluent>();
    const pp::KInFluent* kin = f.As<pp::KInFluent>();
    if (in || kin) {
      t.object = in ? in->object() : kin->object();
      t.region = in ? in->region().name() : kin->region().name();
      const bool strict = in ? in->strict() : kin->strict();
      const auto it = true_of.find(t.object);
      const worldmodel::Region* region = nullptr;
      for (const auto& r : regions) {
        if (r.name == t.region) region = &r;
      }
      t.checked = true;
      if (it == true_of.end() || !region) {
        t.holds = false;
        t.note = "no true object for " + t.object;
      } else {
        t.true_object = it->second;
        const worldmodel::Shape shape =
            worldmodel::TransformShape(sim.truth().FindObject(t.true_object)->shape,
                                       worldmodel::BaseLinkPose(sim.truth().robot).inverse());
        t.holds = strict ? worldmodel::ContainedIn(shape, region->box)
                         : worldmodel::Overlaps(shape, worldmodel::Shape(region->box));
        if (sim.held() && *sim.held() == t.true_object) {
          t.holds = false;
          t.note = "still held";
        }
      }
      if (!t.holds) truth_holds = false;
    } else {
      t.note = "not an In/KIn fluent: checked in the final world model only";
    }
    truth_fluents.push_back(t);
  }
  struct Collision {
    int primitive;
    drivers::RobotContact contact;
    bool allowed;
    std::string why;
  };
  std::vector<Collision> collisions;
  int forbidden = 0;
  const auto& records = executor.runner().records();
  for (std::size_t i = 0; i < records.size(); ++i) {
    const std::string handled = i < handled_true.size() ? handled_true[i] : "";
    const std::string support =
        handled.empty() ? "" : TrueSupportOf(sim.truth(), handled);  // where it ended
    for (const auto& c : records[i].contacts) {
      Collision col{static_cast<int>(i) + 1, c, false, ""};
      if (!handled.empty() && c.hit == handled) {
        col.allowed = true;
        col.why = "the handled object";
      } else if (records[i].name == pp::kPlacePrimitive && c.part == "held" && c.hit == support &&
                 c.depth_m <= 0.02) {
        col.allowed = true;
        col.why = "the held object set on its support";
      }
      if (!col.allowed) ++forbidden;
      collisions.push_back(col);
    }
  }

  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double cpu_s = CpuSeconds() - cpu0;
  const auto& st = result.stats;
  const double planning_s = std::max(0.0, st.total_time_s - st.execution_time_s);
  const double motion_s = std::min(planning_s, st.search.suggestor_time_s);
  const double task_s = planning_s - motion_s;
  const double perception_s = executor.runner().perception_time_s();
  double robot_s = 0.0;
  for (const auto& r : records) robot_s += r.robot_s;

  bool success = result.success && truth_holds && forbidden == 0;
  std::string reason;
  if (!result.success) {
    reason = std::string("the planner failed (") + hpn::HpnStatusName(result.status) +
             "): " + result.reason;
  } else if (!truth_holds) {
    for (const auto& t : truth_fluents) {
      if (t.checked && !t.holds) {
        reason = "the goal does not hold in the true simulated world: " + t.fluent + " (" +
                 (t.true_object.empty() ? t.object : t.true_object) + ")" +
                 (t.note.empty() ? "" : ", " + t.note);
        break;
      }
    }
  } else if (forbidden > 0) {
    for (const auto& c : collisions) {
      if (!c.allowed) {
        reason = "primitive #" + std::to_string(c.primitive) + " collided: " + c.contact.step +
                 " " + c.contact.part + " touched " + c.contact.hit;
        break;
      }
    }
  }

  // Plan tree.
  const std::string dot = (o.out / "plan_tree.dot").string();
  const std::string svg = (o.out / "plan_tree.svg").string();
  const hpn::RenderResult dot_result = hpn::WritePlanTreeDot(result.tree, dot);
  if (!dot_result.ok()) throw std::runtime_error(dot + ": " + dot_result.message);
  const hpn::RenderResult svg_result = hpn::RenderDotToSvg(dot, svg);

  // Report.
  JsonWriter j;
  j.BeginObject();
  j.Value("command", "run");
  j.Value("success", success);
  if (!success) j.Value("reason", reason);
  j.Value("goal", o.goal_text);
  j.Value("order", o.order);
  j.BeginArray("placement_order");
  for (const auto& id : domain_params.placement_order) j.Value(nullptr, id);
  j.EndArray();
  j.Value("scene", scene.name);
  j.Value("scene_file", o.scene_path);
  j.Value("seed", static_cast<long long>(o.seed));
  j.Value("hpn_status", hpn::HpnStatusName(result.status));
  if (!result.reason.empty()) j.Value("hpn_reason", result.reason);
  j.BeginArray("primitives");
  for (std::size_t i = 0; i < records.size(); ++i) {
    const auto& r = records[i];
    j.BeginObject();
    j.Value("name", ShortName(r.name));
    if (!r.args.empty()) j.Value("object", r.args[0]);
    if (r.name == pp::kPlacePrimitive && r.args.size() > 1) j.Value("region", r.args[1]);
    if (i < result.executed.size()) {
      j.Value("step", result.executed[i].primitive.Describe());
      j.Value("depth", result.executed[i].depth);
      j.Value("tree_node", result.executed[i].tree_node);
    }
    j.Value("success", r.success);
    if (!r.message.empty()) j.Value("message", r.message);
    if (i < handled_true.size() && !handled_true[i].empty()) {
      j.Value("true_object", handled_true[i]);
    }
    j.Value("robot_time_s", r.robot_s);
    j.Value("perception_s", r.perception_s);
    j.EndObject();
  }
  j.EndArray();
  j.BeginArray("replans");
  for (const auto& r : result.replans) {
    j.BeginObject();
    j.Value("reason", r.reason);
    j.Value("depth", r.depth);
    j.Value("goal", r.goal);
    j.Value("abstraction", r.abstraction);
    j.Value("tree_node", r.tree_node);
    j.EndObject();
  }
  j.EndArray();
  j.BeginObject("planning_time_s");
  j.Value("task", task_s);
  j.Value("motion", motion_s);
  j.Value("perception", perception_s);
  j.Value("total", task_s + motion_s + perception_s);
  j.EndObject();
  j.BeginObject("planning_time_notes");
  j.Value("task", "wall-clock time of HPN outside Executor::Execute, less the suggestors'");
  j.Value("motion",
          "wall-clock time inside the suggestors (grasps, pick/place motions, "
          "parking spaces, the collision checkers they build)");
  j.Value("perception", "wall-clock time of the perception updates (and id keeping)");
  j.EndObject();
  j.Value("planning_cpu_s", st.search.cpu_time_s);
  j.BeginObject("truth");
  j.Value("checked_against", "the simulator's true scene (the planner never reads it)");
  j.Value("goal_holds", truth_holds);
  j.BeginArray("fluents");
  for (const auto& t : truth_fluents) {
    j.BeginObject();
    j.Value("fluent", t.fluent);
    j.Value("checked", t.checked);
    if (t.checked) {
      j.Value("object", t.object);
      j.Value("true_object", t.true_object);
      j.Value("region", t.region);
      j.Value("holds", t.holds);
    }
    if (!t.note.empty()) j.Value("note", t.note);
    j.EndObject();
  }
  j.EndArray();
  j.Value("forbidden_collisions", forbidden);
  j.BeginArray("collisions");
  for (const auto& c : collisions) {
    j.BeginObject();
    j.Value("primitive", c.primitive);
    j.Value("step", c.contact.step);
    j.Value("part", c.contact.part);
    j.Value("link", c.contact.link);
    j.Value("hit", c.contact.hit);
    j.Value("depth_m", c.contact.depth_m);
    j.Value("samples", c.contact.samples);
    j.Value("allowed", c.allowed);
    if (!c.why.empty()) j.Value("why", c.why);
    j.EndObject();
  }
  j.EndArray();
  j.EndObject();
  j.BeginObject("final_world");
  j.Value("goal_holds", final_goal_holds);
  j.Value("describe", final_world.Describe());
  j.EndObject();
  j.BeginObject("statistics");
  j.Value("searches", st.search.searches);
  j.Value("expansions", st.search.expansions);
  j.Value("generated", st.search.generated);
  j.Value("suggestor_calls", st.search.suggestor_calls);
  j.Value("suggestor_cache_hits", st.search.suggestor_cache_hits);
  j.Value("candidates", st.search.candidates);
  j.Value("holds_evaluations", st.search.holds_evaluations);
  j.Value("holds_cache_hits", st.search.holds_cache_hits);
  j.Value("holds_time_s", st.search.holds_time_s);
  j.Value("refinements", st.refinements);
  j.Value("primitives", st.primitives);
  j.Value("skipped", st.skipped);
  j.Value("replans", st.replans);
  j.Value("motions_planned", domain_stats.motions_planned);
  j.Value("motion_memo_hits", domain_stats.motion_memo_hits);
  j.Value("motions_failed", domain_stats.motions_failed);
  j.Value("planners_built", domain_stats.planners_built);
  j.Value("motion_cpu_s", domain_stats.motion_cpu_s);
  j.Value("planner_build_cpu_s", domain_stats.planner_build_cpu_s);
  j.Value("parking_cpu_s", domain_stats.parking_cpu_s);
  j.Value("perception_updates", executor.runner().perception_updates());
  j.EndObject();
  j.BeginArray("motion_log");
  for (const auto& line : domain_stats.log) j.Value(nullptr, line);
  j.EndArray();
  j.Value("execution_time_s", st.execution_time_s);
  j.Value("robot_time_s", robot_s);
  j.Value("wall_time_s", wall_s);
  j.Value("cpu_time_s", cpu_s);
  j.BeginObject("outputs");
  j.Value("plan_tree_dot", "plan_tree.dot");
  j.Value("plan_tree_svg", svg_result.ok() ? "plan_tree.svg" : "");
  if (!svg_result.ok()) j.Value("plan_tree_svg_error", svg_result.message);
  j.Value("before", "before/");
  j.Value("after", "after/");
  j.Value("animation", animation ? "execution.gif" : "");
  if (animation) j.Value("animation_frames", animation->frames());
  j.EndObject();
  j.EndObject();
  {
    std::ofstream report(o.out / "report.json");
    report << j.str();
    if (!report) throw std::runtime_error((o.out / "report.json").string() + ": cannot write");
  }

  if (!o.quiet) {
    std::printf(
        "\n%zu primitives, %zu replans; planning %.2f s (task %.2f, motion %.2f, "
        "perception %.2f), robot time %.1f s\n",
        records.size(), result.replans.size(), task_s + motion_s + perception_s, task_s, motion_s,
        perception_s, robot_s);
    for (const auto& t : truth_fluents) {
      if (t.checked) {
        std::printf("  truth: %s %s (%s is the scene's %s)\n", t.fluent.c_str(),
                    t.holds ? "holds" : "does NOT hold", t.object.c_str(), t.true_object.c_str());
      }
    }
    std::printf("wrote %s: report.json plan_tree.dot %s before/ after/%s\n", o.out.string().c_str(),
                svg_result.ok() ? "plan_tree.svg" : "", animation ? " execution.gif" : "");
  }
  if (!success) {
    std::fprintf(stderr, "pickplace run: %s\n", Clip(reason, 400).c_str());
    return 1;
  }
  std::printf(
      "pickplace run: success: %s holds in the true simulated world (%zu primitives, "
      "planning %.2f s)\n",
      o.goal_text.c_str(), records.size(), task_s + motion_s + perception_s);
  return 0;
}

}  // namespace pickplace::apps
