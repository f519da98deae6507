// RunTask: one task in the simulated world (issues 5 and 7). HPN plans hierarchically and in
// the now on the world model perceived from the simulated PR2's clouds; every primitive runs on
// the simulated robot, which checks its motions against the true scene; success is judged
// against that truth.
#include "apps/task_run.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>

#include "apps/json_writer.h"
#include "apps/robot_executor.h"
#include "apps/world_outputs.h"
#include "drivers/pictures/map_pictures.h"
#include "drivers/sim/execution_animation.h"
#include "planning/hpn/hpn.h"
#include "planning/motion/collision_checker.h"
#include "planning/pickplace/domain.h"
#include "planning/pickplace/fluents.h"
#include "planning/pickplace/goal_parser.h"
#include "worldmodel/overlap.h"
#include "worldmodel/pose.h"
#include "worldmodel/robot/pr2_model.h"
#include "worldmodel/world_from_scene.h"

namespace pickplace::apps {
namespace {

namespace fs = std::filesystem;
namespace hpn = planning::hpn;
namespace pm = planning::motion;
namespace pp = planning::pickplace;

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

// The yaw of a pose about base_link's vertical, folded into [-45, 45] degrees: a box looks the
// same turned by a quarter turn, so this is what perception can tell apart.
double QuarterTurnYaw(const Eigen::Isometry3d& X) {
  const double yaw = worldmodel::YawOf(X);
  return yaw - (M_PI / 2) * std::round(yaw / (M_PI / 2));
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

// The injected planner fault: the free-space move of `motion` routed through a fixed solid of
// the world model (the table, a cabinet part, a book), as the original robot's planner once
// answered; `truly_in_fixed(a, b)` says whether the arm moving from a to b passes through a
// fixed solid of the true world (the fault is the simulator's: it may know). A waypoint of the move
// is bent down and forward in joint space until the arm at it touches a fixed known object in
// `checker`; the bent waypoint is inserted after it, so that the path goes there and comes back.
// Returns what it did, or nothing when no bend reaches a fixed solid within the joint limits.
std::optional<std::string> RouteThroughFixedSolid(
    const pm::CollisionChecker& checker, const pm::RobotState& arm,
    const std::set<std::string>& movable,
    const std::function<bool(const worldmodel::ArmJoints&, const worldmodel::ArmJoints&)>&
        truly_in_fixed,
    pm::ArmMotion* motion) {
  const auto& limits = worldmodel::Pr2RightArmJoints();
  for (auto& seg : motion->segments) {
    if (seg.name != "move" || seg.path.size() < 2) continue;
    pm::RobotState state = arm;
    if (!seg.holding) state.held.reset();
    const std::size_t n = seg.path.size();
    // Waypoints from the middle outwards; bends of the shoulder lift (down), the elbow and the
    // shoulder pan.
    std::vector<std::size_t> order;
    for (std::size_t d = 0; d < n; ++d) {
      const std::size_t mid = n / 2;
      if (mid + d < n) order.push_back(mid + d);
      if (d > 0 && d <= mid) order.push_back(mid - d);
    }
    const std::vector<std::array<double, 3>> bends = {
        {0.4, 0, 0},   {0.6, 0, 0},     {0.8, 0, 0},      {1.0, 0, 0},     {0.6, 0.6, 0},
        {0.8, 0.8, 0}, {0.6, 0.6, 0.4}, {0.6, 0.6, -0.4}, {1.0, 1.0, 0.5}, {1.0, 1.0, -0.5},
        {1.2, 0, 0},   {1.2, 1.2, 0},   {1.2, 1.2, 0.5},  {1.2, 1.2, -0.5}};
    for (std::size_t i : order) {
      for (const auto& b : bends) {
        worldmodel::ArmJoints q = seg.path[i];
        q[1] += b[0];  // shoulder lift: down
        q[3] += b[1];  // elbow flex: straighter
        q[0] += b[2];  // shoulder pan
        bool within = true;
        for (int j = 0; j < 7; ++j) within = within && worldmodel::WithinLimits(limits[j], q[j]);
        if (!within) continue;
        pm::RobotState at = state;
        at.q = q;
        std::string fixed;
        for (const auto& c : checker.Contacts(at)) {
          if (c.self || c.hit.layer != worldmodel::CollisionLayer::kKnownObjects) continue;
          if (movable.count(c.hit.object_id) || c.hit.object_id.empty()) continue;
          if (state.held && c.hit.object_id == state.held->id) continue;
          fixed = c.hit.object_id;
          break;
        }
        if (fixed.empty()) continue;
        // Deeper in: the first touch may be the padding only, and the bent move should reach
        // into the solid itself.
        worldmodel::ArmJoints deeper = q;
        deeper[1] += 0.5 * b[0];
        deeper[3] += 0.5 * b[1];
        bool deeper_within = true;
        for (int j = 0; j < 7; ++j) {
          deeper_within = deeper_within && worldmodel::WithinLimits(limits[j], deeper[j]);
        }
        if (deeper_within) q = deeper;
        // The simulated fault must be real: the bent waypoint in a fixed solid of the true
        // world too, not only in the model's (a perceived table may reach lower than the true
        // top).
        if (!truly_in_fixed(seg.path[i], q)) continue;
        seg.path.insert(seg.path.begin() + static_cast<long>(i) + 1, q);
        return "the " + seg.name + " was routed through " + fixed + " after waypoint " +
               std::to_string(i) + " of " + std::to_string(n);
      }
    }
  }
  return std::nullopt;
}

std::string Describe(const PrimitiveRecord& r) {
  std::string s = ShortName(r.name) + "(";
  for (std::size_t i = 0; i < r.args.size(); ++i) s += (i ? ", " : "") + r.args[i];
  return s + ")";
}

}  // namespace

TaskOutcome RunTask(const TaskConfig& cfg) {
  pp::GoalOrder order;
  if (cfg.order == "box-first" || cfg.order == "as-written") {
    order = pp::GoalOrder::kAsWritten;
  } else if (cfg.order == "soup-first" || cfg.order == "reversed") {
    order = pp::GoalOrder::kReversed;
  } else {
    throw std::invalid_argument("order: expected box-first or soup-first, got '" + cfg.order + "'");
  }
  const std::vector<hpn::Fluent> fluents = pp::ParseGoalFluents(cfg.goal_text);
  const hpn::Goal goal(fluents);
  const worldmodel::Scene& scene = cfg.scene;
  const bool write = !cfg.out.empty();
  const bool world_outputs = write && cfg.write_world_outputs;
  if (write) fs::create_directories(cfg.out);
  if (world_outputs) {
    fs::create_directories(cfg.out / "before");
    fs::create_directories(cfg.out / "after");
  }
  auto say = [&](const std::string& line) {
    if (cfg.say) cfg.say(line);
  };
  const bool verbose = cfg.verbose && cfg.say;
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = CpuSeconds();

  // The simulated PR2, with the animation watching it.
  drivers::sim::SimulatedRobot sim(scene, cfg.sim, cfg.seed);
  const auto regions = worldmodel::RegionsInBase(scene);
  std::optional<drivers::sim::ExecutionAnimation> animation;
  std::string caption = "start";
  if (write && cfg.animation) {
    Eigen::Vector3d target = Eigen::Vector3d(0.75, -0.25, 0.75);
    if (!regions.empty()) {
      target.setZero();
      for (const auto& r : regions) target += r.box.center();
      target /= static_cast<double>(regions.size());
    }
    drivers::PictureView view = drivers::ViewFromRobotSide(target, 1.5, 0.6);
    view.width = 640;
    view.height = 480;
    animation.emplace((cfg.out / "execution.gif").string(), view, 8);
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
  motion_params.move.seed = static_cast<unsigned>(cfg.seed);
  RobotExecutor executor(sim, regions, runner_params, motion_params);
  executor.SetSafetyGate(cfg.safety_gate);
  executor.runner().SetGateResolution(motion_params.move.check_resolution_m);
  // The injected planner fault.
  int arm_motions = 0;
  std::vector<FaultEvent> planner_faults;  // primitive index set when it fires
  if (cfg.corrupt_motion > 0) {
    executor.runner().SetMotionFault([&](const hpn::Primitive&, pm::ArmMotion* motion) {
      if (++arm_motions != cfg.corrupt_motion) return false;
      std::set<std::string> movable;
      for (const auto& o : executor.world().model().objects) {
        if (o.movable) movable.insert(o.id);
      }
      auto truly_in_fixed = [&](const worldmodel::ArmJoints& a, const worldmodel::ArmJoints& b) {
        const int n = pm::DenseSteps(a, b, 0.01, 0.3);
        for (int k = 1; k <= n; ++k) {
          for (const auto& c : sim.ContactsAt(pm::Interpolate(a, b, static_cast<double>(k) / n))) {
            const worldmodel::SceneObject* o = sim.truth().FindObject(c.hit);
            if (c.hit == "floor" || c.hit == "robot_body" || (o && o->movable)) continue;
            if (c.depth_m >= 0.01) return true;  // through it, not grazing it
          }
        }
        return false;
      };
      const auto what =
          RouteThroughFixedSolid(executor.world().planner().checker(), executor.runner().arm(),
                                 movable, truly_in_fixed, motion);
      FaultEvent e;
      e.kind = "colliding_path";
      e.count = cfg.corrupt_motion;
      e.primitive = static_cast<int>(executor.runner().records().size()) + 1;
      e.detail = what ? *what : "no bend of the move reached a fixed solid: not injected";
      if (what) planner_faults.push_back(e);
      return what.has_value();
    });
  }
  bool wrote_before = false, write_after = false;
  if (world_outputs) {
    executor.runner().SetPerceivedCallback(
        [&](const pipeline::PerceptionResult& r, const pipeline::SensorFrame& frame) {
          if (!wrote_before) {  // the first look: a full scan
            WriteWorldOutputs(r, frame.stereo, cfg.scene_path, (cfg.out / "before").string());
            wrote_before = true;
          }
          if (write_after)
            WriteWorldOutputs(r, frame.stereo, cfg.scene_path, (cfg.out / "after").string());
        });
  }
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
  // The robot's fired faults before each primitive: which primitive each fired in.
  std::vector<std::size_t> fired_after;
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
    fired_after.push_back(sim.fired_faults().size());
    learn_ids();
    if (verbose) {
      const auto& w = executor.world();
      char buf[256];
      for (const auto& obj : w.model().objects) {
        const Eigen::Vector3d c = obj.box.center();
        std::snprintf(buf, sizeof(buf), "    perceived %s at (%.3f, %.3f, %.3f) yaw %+.2f%s",
                      obj.id.c_str(), c.x(), c.y(), c.z(), QuarterTurnYaw(obj.box.pose()),
                      obj.cylinder ? " round" : "");
        say(buf);
      }
      for (const auto& obj : sim.truth().objects) {
        if (!obj.movable) continue;
        const Eigen::Vector3d c = TrueCentreInBase(sim.truth(), obj.id);
        std::snprintf(buf, sizeof(buf), "    true %s at (%.3f, %.3f, %.3f) yaw %+.2f",
                      obj.id.c_str(), c.x(), c.y(), c.z(),
                      QuarterTurnYaw(worldmodel::BaseLinkPose(sim.truth().robot).inverse() *
                                     worldmodel::PoseOf(obj.shape)));
        say(buf);
      }
      for (const auto& n : w.model().notes) say("    note: " + n);
      // Where the arm now stands in the new world model, as the planner will check it.
      const planning::motion::CollisionChecker checker(w.model().collision_map,
                                                       motion_params.checker);
      for (const auto& contact : checker.Contacts(w.robot().arm)) {
        std::snprintf(
            buf, sizeof(buf), "    arm now touches (%s, link %d): %s %s",
            contact.part == planning::motion::CollisionContact::Part::kArm ? "arm" : "held",
            contact.link, contact.self ? "robot body" : "world",
            contact.hit.object_id.empty()
                ? (contact.hit.layer == worldmodel::CollisionLayer::kStereoPoints ? "stereo points"
                                                                                  : "laser cells")
                : contact.hit.object_id.c_str());
        say(buf);
      }
    }
  });

  say("pickplace run: scene '" + scene.name + "', goal " + cfg.goal_text + ", order " + cfg.order +
      ", seed " + std::to_string(cfg.seed));
  executor.Start();
  const std::size_t fired_at_start = sim.fired_faults().size();
  learn_ids();
  pp::ValidateGoal(goal, executor.world());

  pp::DomainParams domain_params;
  domain_params.placement_order = pp::PlacementOrder(fluents, order);
  pp::DomainStats domain_stats;
  const hpn::Domain domain = pp::MakePickPlaceDomain(domain_params, &domain_stats);
  hpn::HpnParams hpn_params;
  hpn_params.max_replans = cfg.max_replans;
  hpn::Hpn planner(domain, hpn_params);
  planner.SetProgressCallback([&](const hpn::ProgressEvent& e) {
    if (e.kind == hpn::ProgressKind::kExecuting) {
      ++executed_count;
      caption = "#" + std::to_string(executed_count) + " " + e.step;
    }
    if (!cfg.say) return;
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
  const std::size_t fired_before_final = sim.fired_faults().size();
  // A final scan: the collision map after, and the final world model the goal is checked in.
  caption = "final scan";
  write_after = true;
  executor.Rescan();
  const auto& final_world = executor.world();
  const bool final_goal_holds = goal.Holds(final_world);
  if (animation) animation->Finish();

  TaskOutcome out;
  // The truth: every In/KIn of the goal against the true scene, and every collision.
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
    out.truth.push_back(t);
  }
  // The solids that never move: the table, the cabinet's parts, fixed objects (books).
  std::set<std::string> fixed_solids;
  for (const auto& s : worldmodel::SceneSolids(sim.truth())) {
    const worldmodel::SceneObject* o = sim.truth().FindObject(s.id);
    if (o == nullptr || !o->movable) fixed_solids.insert(s.id);
  }
  const auto& records = executor.runner().records();
  for (std::size_t i = 0; i < records.size(); ++i) {
    const std::string handled = i < handled_true.size() ? handled_true[i] : "";
    const std::string support =
        handled.empty() ? "" : TrueSupportOf(sim.truth(), handled);  // where it ended
    for (const auto& c : records[i].contacts) {
      ClassifiedCollision col{static_cast<int>(i) + 1, c, false, false, ""};
      // What the last arm primitive before this one let go of (looks may come between).
      std::string released_before;
      for (std::size_t j = i; j-- > 0;) {
        if (records[j].name != pp::kPlacePrimitive && records[j].name != pp::kPickPrimitive) {
          continue;
        }
        if (records[j].name == pp::kPlacePrimitive && j < handled_true.size()) {
          released_before = handled_true[j];
        }
        break;
      }
      if (!handled.empty() && c.hit == handled) {
        col.allowed = true;
        col.why = "the handled object";
      } else if (c.step == "depart" && c.part == "gripper" && !released_before.empty() &&
                 c.hit == released_before) {
        col.allowed = true;
        col.why = "the object just set down, the fingers leaving it";
      } else if (records[i].name == pp::kPlacePrimitive && c.part == "held" && c.hit == support &&
                 c.depth_m <= 0.02) {
        col.allowed = true;
        col.why = "the held object set on its support";
      }
      if (!col.allowed) {
        ++out.forbidden_collisions;
        col.with_fixed = fixed_solids.count(c.hit) > 0;
        if (col.with_fixed) ++out.collisions_with_fixed;
      }
      out.collisions.push_back(col);
    }
  }
  const int forbidden = out.forbidden_collisions;

  // The faults: the robot's, each placed in the primitive it fired in, and the planner's.
  for (std::size_t j = 0; j < sim.fired_faults().size(); ++j) {
    const auto& f = sim.fired_faults()[j];
    FaultEvent e;
    e.kind = drivers::sim::SimFaultName(f.kind);
    e.count = f.count;
    e.detail = f.detail;
    if (j < fired_at_start) {
      e.primitive = 0;
    } else if (j >= fired_before_final) {
      e.primitive = -1;
    } else {
      for (std::size_t i = 0; i < fired_after.size(); ++i) {
        if (j < fired_after[i]) {
          e.primitive = static_cast<int>(i) + 1;
          break;
        }
      }
    }
    out.faults.push_back(e);
  }
  out.faults.insert(out.faults.end(), planner_faults.begin(), planner_faults.end());
  for (auto& e : out.faults) {
    if (e.primitive == 0) {
      e.during = "start scan";
    } else if (e.primitive < 0) {
      e.during = "final scan";
    } else if (e.primitive <= static_cast<int>(records.size())) {
      e.during = Describe(records[e.primitive - 1]);
    }
    // How it was handled: what the runner did (its notes and the primitive's outcome), and what
    // HPN did next.
    std::string h;
    if (e.primitive > 0 && e.primitive <= static_cast<int>(records.size())) {
      const PrimitiveRecord& r = records[e.primitive - 1];
      for (const auto& n : r.notes) h += (h.empty() ? "" : "; ") + n;
      if (e.kind == "colliding_path") {
        h += std::string(h.empty() ? "" : "; ") +
             (r.gate_rejected ? "the safety gate refused it" : "the safety gate let it through");
      }
      h += std::string(h.empty() ? "" : "; ") +
           (r.success ? "the primitive succeeded" : "the primitive failed: " + Clip(r.message));
      if (!r.success) {
        h += e.primitive < static_cast<int>(records.size())
                 ? "; HPN's execution monitoring went on from the world perceived after it"
                 : "; no primitive ran after it (" +
                       std::string(hpn::HpnStatusName(result.status)) + ")";
      }
    } else if (e.kind == "missing_sweep") {
      h = e.primitive == 0 ? "the first world model has no laser layer; the plan scans again"
                           : "the final world model keeps the previous sweep";
    } else if (e.kind == "stereo_hole") {
      h = e.primitive == 0 ? "objects in the hole are unseen at the start; later looks see them"
                           : "objects in the hole remembered in the final world model";
    }
    e.handled = h;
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
    // An object the world model has lost explains it (a goal object it no longer has).
    for (const auto& [id, why] : executor.runner().lost()) reason += "; lost: " + why;
  } else if (!truth_holds) {
    for (const auto& t : out.truth) {
      if (t.checked && !t.holds) {
        reason = "the goal does not hold in the true simulated world: " + t.fluent + " (" +
                 (t.true_object.empty() ? t.object : t.true_object) + ")" +
                 (t.note.empty() ? "" : ", " + t.note);
        break;
      }
    }
  } else if (forbidden > 0) {
    for (const auto& c : out.collisions) {
      if (!c.allowed) {
        reason = "primitive #" + std::to_string(c.primitive) + " collided: " + c.contact.step +
                 " " + c.contact.part + " touched " + c.contact.hit;
        break;
      }
    }
  }

  // Plan tree.
  hpn::RenderResult svg_result;
  const bool plan_tree = write && cfg.write_plan_tree;
  if (plan_tree) {
    const std::string dot = (cfg.out / "plan_tree.dot").string();
    const std::string svg = (cfg.out / "plan_tree.svg").string();
    const hpn::RenderResult dot_result = hpn::WritePlanTreeDot(result.tree, dot);
    if (!dot_result.ok()) throw std::runtime_error(dot + ": " + dot_result.message);
    svg_result = hpn::RenderDotToSvg(dot, svg);
  }

  // Report.
  JsonWriter j;
  j.BeginObject();
  j.Value("command", "run");
  j.Value("success", success);
  if (!success) j.Value("reason", reason);
  j.Value("goal", cfg.goal_text);
  j.Value("order", cfg.order);
  j.BeginArray("placement_order");
  for (const auto& id : domain_params.placement_order) j.Value(nullptr, id);
  j.EndArray();
  j.Value("scene", scene.name);
  j.Value("scene_file", cfg.scene_path);
  j.Value("seed", static_cast<long long>(cfg.seed));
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
    if (r.arm_status != drivers::ArmStatus::kDone) {
      j.Value("arm_status", drivers::ArmStatusName(r.arm_status));
    }
    if (r.motion_corrupted) j.Value("motion_corrupted", true);
    if (r.gate_rejected) j.Value("gate_rejected", true);
    if (!r.notes.empty()) {
      j.BeginArray("notes");
      for (const auto& n : r.notes) j.Value(nullptr, n);
      j.EndArray();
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
  j.BeginArray("faults");
  for (const auto& f : out.faults) {
    j.BeginObject();
    j.Value("kind", f.kind);
    j.Value("count", f.count);
    j.Value("primitive", f.primitive);
    j.Value("during", f.during);
    j.Value("detail", f.detail);
    j.Value("handled", f.handled);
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
  // Everything planning costs: HPN outside execution (the monitor's checks too) and perception.
  j.Value("planning_cpu_total_s", st.planning_cpu_s + executor.runner().perception_cpu_s());
  j.BeginObject("planning_cpu_split_s");
  j.Value("hpn_outside_execution", st.planning_cpu_s);
  j.Value("perception", executor.runner().perception_cpu_s());
  j.EndObject();
  j.BeginObject("truth");
  j.Value("checked_against", "the simulator's true scene (the planner never reads it)");
  j.Value("goal_holds", truth_holds);
  j.BeginArray("fluents");
  for (const auto& t : out.truth) {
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
  j.Value("collisions_with_fixed", out.collisions_with_fixed);
  j.BeginArray("collisions");
  for (const auto& c : out.collisions) {
    j.BeginObject();
    j.Value("primitive", c.primitive);
    j.Value("step", c.contact.step);
    j.Value("part", c.contact.part);
    j.Value("link", c.contact.link);
    j.Value("hit", c.contact.hit);
    j.Value("depth_m", c.contact.depth_m);
    j.Value("samples", c.contact.samples);
    j.Value("allowed", c.allowed);
    if (c.with_fixed) j.Value("with_fixed", true);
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
  j.Value("replan_episodes", st.replan_episodes);
  j.Value("motions_planned", domain_stats.motions_planned);
  j.Value("motion_memo_hits", domain_stats.motion_memo_hits);
  j.Value("motions_failed", domain_stats.motions_failed);
  j.Value("picks_unfit_for_place", domain_stats.picks_unfit_for_place);
  j.Value("planners_built", domain_stats.planners_built);
  j.Value("swept_overlaps_computed", executor.swept_overlaps_computed());
  j.Value("swept_overlaps_cached", executor.swept_overlaps_cached());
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
  j.Value("plan_tree_dot", plan_tree ? "plan_tree.dot" : "");
  j.Value("plan_tree_svg", plan_tree && svg_result.ok() ? "plan_tree.svg" : "");
  if (plan_tree && !svg_result.ok()) j.Value("plan_tree_svg_error", svg_result.message);
  j.Value("before", world_outputs ? "before/" : "");
  j.Value("after", world_outputs ? "after/" : "");
  j.Value("animation", animation ? "execution.gif" : "");
  if (animation) j.Value("animation_frames", animation->frames());
  j.EndObject();
  j.EndObject();
  out.report_json = j.str();
  if (write) {
    std::ofstream report(cfg.out / "report.json");
    report << out.report_json;
    if (!report) throw std::runtime_error((cfg.out / "report.json").string() + ": cannot write");
  }

  out.success = success;
  out.reason = reason;
  out.hpn_status = hpn::HpnStatusName(result.status);
  out.placement_order = domain_params.placement_order;
  out.records = records;
  for (const auto& r : result.replans) out.replans.push_back(ReplanInfo{r.depth, r.goal, r.reason});
  out.truth_holds = truth_holds;
  out.task_planning_s = task_s;
  out.motion_planning_s = motion_s;
  out.perception_s = perception_s;
  out.planning_cpu_s = st.search.cpu_time_s;
  out.planning_cpu_total_s = st.planning_cpu_s + executor.runner().perception_cpu_s();
  out.robot_s = robot_s;
  out.wall_s = wall_s;
  out.cpu_s = cpu_s;
  out.svg_written = plan_tree && svg_result.ok();
  return out;
}

}  // namespace pickplace::apps
