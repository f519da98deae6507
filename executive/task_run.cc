// RunTask: one task in the simulated world. HPN plans hierarchically and in the now on the world
// model perceived from the simulated PR2's clouds; every primitive runs on the simulated robot,
// which checks its motions against the true scene; success is judged against that truth.
#include "executive/task_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>

#include "drivers/pictures/map_pictures.h"
#include "drivers/sim/execution_animation.h"
#include "executive/fault_events.h"
#include "executive/reports.h"
#include "executive/task_session.h"
#include "executive/truth_check.h"
#include "executive/world_outputs.h"
#include "planning/hpn/hpn.h"
#include "planning/hpn/plan_tree.h"
#include "planning/motion/collision_checker.h"
#include "planning/motion/path_contact.h"
#include "planning/pickplace/domain.h"
#include "planning/pickplace/goal_parser.h"
#include "worldmodel/pose.h"
#include "worldmodel/world_from_scene.h"

namespace pickplace::executive {
namespace {

namespace fs = std::filesystem;
namespace hpn = planning::hpn;
namespace pm = planning::motion;
namespace pp = planning::pickplace;

double CpuSeconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

// The yaw of a pose about base_link's vertical, folded into [-45, 45] degrees: a box looks the
// same turned by a quarter turn, so this is what perception can tell apart.
double QuarterTurnYaw(const Eigen::Isometry3d& X) {
  const double yaw = worldmodel::YawOf(X);
  return yaw - (M_PI / 2) * std::round(yaw / (M_PI / 2));
}

pp::GoalOrder ParseOrder(const std::string& order) {
  if (order == "box-first" || order == "as-written") return pp::GoalOrder::kAsWritten;
  if (order == "soup-first" || order == "reversed") return pp::GoalOrder::kReversed;
  throw std::invalid_argument("order: expected box-first or soup-first, got '" + order + "'");
}

// The session's configuration for a simulated task.
TaskSessionConfig SessionConfig(const TaskConfig& cfg,
                                const std::vector<worldmodel::Region>& regions) {
  TaskSessionConfig s;
  s.goal_text = cfg.goal_text;
  s.order = ParseOrder(cfg.order);
  s.regions_base = regions;
  s.runner = cfg.profile.runner;
  s.domain = cfg.profile.domain;
  s.domain.motion.move.seed = static_cast<unsigned>(cfg.seed);
  s.hpn = cfg.profile.hpn;
  return s;
}

// One simulated task run, step by step: the simulated PR2 and its observers, the session on it,
// the run, and the judgement against the true scene.
class SimulatedTask {
 public:
  explicit SimulatedTask(const TaskConfig& cfg)
      : cfg_(cfg),
        write_(!cfg.out.empty()),
        world_outputs_(write_ && cfg.write_world_outputs),
        verbose_(cfg.verbose && cfg.say),
        wall0_(std::chrono::steady_clock::now()),
        cpu0_(CpuSeconds()),
        sim_(cfg.scene, cfg.sim, cfg.seed),
        regions_(worldmodel::RegionsInBase(cfg.scene)) {}

  TaskOutcome Run();

 private:
  void Say(const std::string& line) const {
    if (cfg_.say) cfg_.say(line);
  }
  void StartAnimation();
  void InstallMotionFault();
  void InstallObservers();
  void SayPerceivedWorld();
  void SayProgress(const hpn::ProgressEvent& e);
  void LearnIds();
  TaskOutcome Judge(const hpn::HpnResult& result);
  std::string FailureReason(const hpn::HpnResult& result, const TaskOutcome& out) const;
  void WriteOutputs(const hpn::HpnResult& result, bool final_goal_holds, TaskOutcome* out);

  const TaskConfig& cfg_;
  const bool write_, world_outputs_, verbose_;
  const std::chrono::steady_clock::time_point wall0_;
  const double cpu0_;
  drivers::sim::SimulatedRobot sim_;
  const std::vector<worldmodel::Region> regions_;
  std::optional<drivers::sim::ExecutionAnimation> animation_;
  std::string caption_ = "start";
  std::unique_ptr<TaskSession> session_;
  // The injected planner fault.
  int arm_motions_ = 0;
  std::vector<FaultEvent> planner_faults_;  // primitive index set when it fires
  bool wrote_before_ = false, write_after_ = false;
  // Which true object each planner id stands for (the planner never reads this), and the true
  // object each primitive handled.
  std::map<std::string, std::string> true_of_;
  std::optional<std::string> held_before_;
  std::vector<std::string> handled_true_;
  FaultTimeline timeline_;  // when the robot's faults fired
  int executed_count_ = 0;
};

void SimulatedTask::StartAnimation() {
  if (!write_ || !cfg_.animation) return;
  Eigen::Vector3d target = Eigen::Vector3d(0.75, -0.25, 0.75);
  if (!regions_.empty()) {
    target.setZero();
    for (const auto& r : regions_) target += r.box.center();
    target /= static_cast<double>(regions_.size());
  }
  drivers::PictureView view = drivers::ViewFromRobotSide(target, 1.5, 0.6);
  view.width = 640;
  view.height = 480;
  animation_.emplace((cfg_.out / "execution.gif").string(), view, 8);
  sim_.SetObserver([this](const drivers::sim::SimulatedMoment& m) {
    animation_->AddFrame(m.truth, caption_ + (m.step.empty() ? "" : ": " + m.step));
  });
}

void SimulatedTask::InstallMotionFault() {
  if (cfg_.corrupt_motion <= 0) return;
  RobotExecutor& executor = session_->executor();
  executor.runner().SetMotionFault([this, &executor](const hpn::Primitive&, pm::ArmMotion* motion) {
    if (++arm_motions_ != cfg_.corrupt_motion) return false;
    std::set<std::string> movable;
    for (const auto& o : executor.world().model().objects) {
      if (o.movable) movable.insert(o.id);
    }
    auto truly_in_fixed = [this](const worldmodel::ArmJoints& a, const worldmodel::ArmJoints& b) {
      return pm::FirstContactStep(
                 {a, b}, {0.01, 0.3, false},
                 [this](const worldmodel::ArmJoints& q) {
                   for (const auto& c : sim_.ContactsAt(q)) {
                     const worldmodel::SceneObject* o = sim_.truth().FindObject(c.hit);
                     if (c.hit == "floor" || c.hit == "robot_body" || (o && o->movable)) continue;
                     if (c.depth_m >= 0.01) return true;  // through it, not grazing it
                   }
                   return false;
                 })
          .has_value();
    };
    const auto what =
        RouteThroughFixedSolid(executor.world().planner().checker(), executor.runner().arm(),
                               movable, truly_in_fixed, motion);
    FaultEvent e;
    e.kind = "colliding_path";
    e.count = cfg_.corrupt_motion;
    e.primitive = static_cast<int>(executor.runner().records().size()) + 1;
    e.detail = what ? *what : "no bend of the move reached a fixed solid: not injected";
    if (what) planner_faults_.push_back(e);
    return what.has_value();
  });
}

void SimulatedTask::LearnIds() {
  for (const auto& obj : session_->executor().world().model().objects) {
    if (true_of_.count(obj.id)) continue;
    const std::string t = NearestTrueObject(sim_.truth(), obj.box.center());
    if (!t.empty()) true_of_[obj.id] = t;
  }
}

void SimulatedTask::SayPerceivedWorld() {
  const auto& w = session_->executor().world();
  char buf[256];
  for (const auto& obj : w.model().objects) {
    const Eigen::Vector3d c = obj.box.center();
    std::snprintf(buf, sizeof(buf), "    perceived %s at (%.3f, %.3f, %.3f) yaw %+.2f%s",
                  obj.id.c_str(), c.x(), c.y(), c.z(), QuarterTurnYaw(obj.box.pose()),
                  obj.cylinder ? " round" : "");
    Say(buf);
  }
  for (const auto& obj : sim_.truth().objects) {
    if (!obj.movable) continue;
    const Eigen::Vector3d c = TrueCentreInBase(sim_.truth(), obj.id);
    std::snprintf(buf, sizeof(buf), "    true %s at (%.3f, %.3f, %.3f) yaw %+.2f", obj.id.c_str(),
                  c.x(), c.y(), c.z(),
                  QuarterTurnYaw(worldmodel::BaseLinkPose(sim_.truth().robot).inverse() *
                                 worldmodel::PoseOf(obj.shape)));
    Say(buf);
  }
  for (const auto& n : w.model().notes) Say("    note: " + n);
  // Where the arm now stands in the new world model, as the planner will check it.
  const planning::motion::CollisionChecker checker(w.model().collision_map,
                                                   session_->executor().motion_params().checker);
  for (const auto& contact : checker.Contacts(w.robot().arm)) {
    std::snprintf(
        buf, sizeof(buf), "    arm now touches (%s, link %d): %s %s",
        contact.part == planning::motion::CollisionContact::Part::kArm ? "arm" : "held",
        contact.link, contact.self ? "robot body" : "world",
        contact.hit.object_id.empty()
            ? (contact.hit.layer == worldmodel::CollisionLayer::kStereoPoints ? "stereo points"
                                                                              : "laser cells")
            : contact.hit.object_id.c_str());
    Say(buf);
  }
}

void SimulatedTask::InstallObservers() {
  RobotExecutor& executor = session_->executor();
  if (world_outputs_) {
    executor.runner().SetPerceivedCallback(
        [this](const pipeline::PerceptionResult& r, const pipeline::SensorFrame& frame) {
          if (!wrote_before_) {  // the first look: a full scan
            WriteWorldOutputs(r, frame.stereo, cfg_.scene_path, (cfg_.out / "before").string());
            wrote_before_ = true;
          }
          if (write_after_)
            WriteWorldOutputs(r, frame.stereo, cfg_.scene_path, (cfg_.out / "after").string());
        });
  }
  executor.SetExecutedCallback([this](const PrimitiveRecord& rec) {
    std::string handled;
    if (rec.name == pp::kPickPrimitive && sim_.held()) handled = *sim_.held();
    if (rec.name == pp::kPlacePrimitive && held_before_) handled = *held_before_;
    if (handled.empty() && !rec.handled.empty() && true_of_.count(rec.handled)) {
      handled = true_of_[rec.handled];
    }
    handled_true_.push_back(handled);
    held_before_ = sim_.held();
    timeline_.after.push_back(sim_.fired_faults().size());
    LearnIds();
    if (verbose_) SayPerceivedWorld();
  });
}

void SimulatedTask::SayProgress(const hpn::ProgressEvent& e) {
  if (e.kind == hpn::ProgressKind::kExecuting) {
    ++executed_count_;
    caption_ = "#" + std::to_string(executed_count_) + " " + e.step;
  }
  if (!cfg_.say) return;
  std::string line(2 * e.depth, ' ');
  line += "[depth " + std::to_string(e.depth) + "] " + hpn::ProgressKindName(e.kind);
  if (!e.step.empty()) line += ": " + e.step;
  if (e.kind == hpn::ProgressKind::kPlanning || e.kind == hpn::ProgressKind::kAchieved) {
    line += " goal " + e.goal;
    if (!e.abstraction.empty()) line += " at " + e.abstraction;
  }
  if (!e.detail.empty()) line += " -- " + e.detail;
  Say(Clip(line, 200));
}

TaskOutcome SimulatedTask::Run() {
  if (write_) fs::create_directories(cfg_.out);
  if (world_outputs_) {
    fs::create_directories(cfg_.out / "before");
    fs::create_directories(cfg_.out / "after");
  }
  // The simulated PR2, with the animation watching it; the executor on it: the robot followed by
  // perception.
  StartAnimation();
  session_ = std::make_unique<TaskSession>(sim_, SessionConfig(cfg_, regions_));
  RobotExecutor& executor = session_->executor();
  executor.SetSafetyGate(cfg_.safety_gate);
  executor.runner().SetGateResolution(executor.motion_params().move.check_resolution_m);
  InstallMotionFault();
  InstallObservers();

  Say("pickplace run: scene '" + cfg_.scene.name + "', goal " + cfg_.goal_text + ", order " +
      cfg_.order + ", seed " + std::to_string(cfg_.seed));
  session_->Start();
  timeline_.at_start = sim_.fired_faults().size();
  LearnIds();

  session_->SetProgressCallback([this](const hpn::ProgressEvent& e) { SayProgress(e); });
  const hpn::HpnResult result = session_->Run();
  timeline_.before_final = sim_.fired_faults().size();
  // A final scan: the collision map after, and the final world model the goal is checked in.
  caption_ = "final scan";
  write_after_ = true;
  executor.Rescan();
  const bool final_goal_holds = session_->goal().Holds(executor.world());
  if (animation_) animation_->Finish();

  TaskOutcome out = Judge(result);
  WriteOutputs(result, final_goal_holds, &out);
  return out;
}

TaskOutcome SimulatedTask::Judge(const hpn::HpnResult& result) {
  TaskOutcome out;
  // The truth: every In/KIn of the goal against the true scene, and every collision.
  out.truth = CheckGoalInTruth(session_->fluents(), regions_, sim_.truth(), true_of_, sim_.held(),
                               &out.truth_holds);
  const auto& records = session_->executor().runner().records();
  ClassifyCollisions(records, handled_true_, sim_.truth(), &out);
  // The faults: the robot's, each placed in the primitive it fired in, and the planner's.
  out.faults = AccountFaults(sim_.fired_faults(), timeline_, planner_faults_, records,
                             hpn::HpnStatusName(result.status));

  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
  out.cpu_s = CpuSeconds() - cpu0_;
  const auto& st = result.stats;
  const double planning_s = std::max(0.0, st.total_time_s - st.execution_time_s);
  out.motion_planning_s = std::min(planning_s, st.search.suggestor_time_s);
  out.task_planning_s = planning_s - out.motion_planning_s;
  out.perception_s = session_->executor().runner().perception_time_s();
  out.robot_s = 0.0;
  for (const auto& r : records) out.robot_s += r.robot_s;

  out.success = result.success && out.truth_holds && out.forbidden_collisions == 0;
  out.reason = FailureReason(result, out);
  out.hpn_status = hpn::HpnStatusName(result.status);
  out.placement_order = session_->domain_params().placement_order;
  out.records = records;
  for (const auto& r : result.replans) out.replans.push_back(ReplanInfo{r.depth, r.goal, r.reason});
  out.planning_cpu_s = st.search.cpu_time_s;
  out.planning_cpu_total_s = st.planning_cpu_s + session_->executor().runner().perception_cpu_s();
  return out;
}

std::string SimulatedTask::FailureReason(const hpn::HpnResult& result,
                                         const TaskOutcome& out) const {
  std::string reason;
  if (!result.success) {
    reason = std::string("the planner failed (") + hpn::HpnStatusName(result.status) +
             "): " + result.reason;
    // An object the world model has lost explains it (a goal object it no longer has).
    for (const auto& [id, why] : session_->executor().runner().lost()) reason += "; lost: " + why;
  } else if (!out.truth_holds) {
    for (const auto& t : out.truth) {
      if (t.checked && !t.holds) {
        reason = "the goal does not hold in the true simulated world: " + t.fluent + " (" +
                 (t.true_object.empty() ? t.object : t.true_object) + ")" +
                 (t.note.empty() ? "" : ", " + t.note);
        break;
      }
    }
  } else if (out.forbidden_collisions > 0) {
    for (const auto& c : out.collisions) {
      if (!c.allowed) {
        reason = "primitive #" + std::to_string(c.primitive) + " collided: " + c.contact.step +
                 " " + c.contact.part + " touched " + c.contact.hit;
        break;
      }
    }
  }
  return reason;
}

void SimulatedTask::WriteOutputs(const hpn::HpnResult& result, bool final_goal_holds,
                                 TaskOutcome* out) {
  // Plan tree.
  hpn::RenderResult svg_result;
  const bool plan_tree = write_ && cfg_.write_plan_tree;
  if (plan_tree) {
    const std::string dot = (cfg_.out / "plan_tree.dot").string();
    const std::string svg = (cfg_.out / "plan_tree.svg").string();
    const hpn::RenderResult dot_result = hpn::WritePlanTreeDot(result.tree, dot);
    if (!dot_result.ok()) throw std::runtime_error(dot + ": " + dot_result.message);
    svg_result = hpn::RenderDotToSvg(dot, svg);
  }
  // Report.
  TaskReportContext c;
  c.goal_text = cfg_.goal_text;
  c.order = cfg_.order;
  c.scene_name = cfg_.scene.name;
  c.scene_file = cfg_.scene_path;
  c.seed = cfg_.seed;
  c.result = &result;
  c.profile = &cfg_.profile;
  c.domain_stats = &session_->domain_stats();
  c.executor = &session_->executor();
  c.handled_true = handled_true_;
  c.final_goal_holds = final_goal_holds;
  c.plan_tree = plan_tree;
  c.svg_ok = svg_result.ok();
  c.svg_error = svg_result.message;
  c.world_outputs = world_outputs_;
  c.animation = animation_.has_value();
  if (animation_) c.animation_frames = static_cast<int>(animation_->frames());
  out->report_json = TaskReportJson(*out, c);
  if (write_) {
    std::ofstream report(cfg_.out / "report.json");
    report << out->report_json;
    if (!report) throw std::runtime_error((cfg_.out / "report.json").string() + ": cannot write");
  }
  out->svg_written = plan_tree && svg_result.ok();
}

}  // namespace

TaskOutcome RunTask(const TaskConfig& cfg) {
  // Bad input throws before the simulated robot is built.
  ParseOrder(cfg.order);
  pp::ParseGoalFluents(cfg.goal_text);
  SimulatedTask task(cfg);
  return task.Run();
}

}  // namespace pickplace::executive
