#include "executive/live_planning.h"

#include <memory>
#include <stdexcept>

#include "executive/robot_executor.h"
#include "executive/task_session.h"
#include "planning/hpn/hpn.h"
#include "planning/hpn/plan_tree.h"
#include "planning/pickplace/goal_parser.h"
#include "worldmodel/robot/pr2_model.h"

namespace pickplace::executive {
namespace {

namespace hpn = planning::hpn;
namespace pm = planning::motion;
namespace pp = planning::pickplace;

// Without --execute: sensing primitives run, the first primitive that would move the robot is
// published instead of sent, and every primitive after it fails (so HPN stops: no replans).
class PreviewExecutor : public hpn::Executor {
 public:
  PreviewExecutor(RobotExecutor& inner, drivers::ros1::LiveRobot& robot)
      : inner_(inner), robot_(robot) {}

  const hpn::World& CurrentWorld() const override { return inner_.CurrentWorld(); }

  hpn::ExecutionResult Execute(const hpn::Primitive& primitive) override {
    if (!previewed_.empty()) return {false, "not executed: planning stopped at " + previewed_};
    if (primitive.name == pp::kScanPrimitive) return inner_.Execute(primitive);
    const std::string id = primitive.args.empty() ? "" : primitive.args[0];
    if (primitive.name == pp::kLookPrimitive) {
      const worldmodel::ObjectModel* object = nullptr;
      for (const auto& o : inner_.world().model().objects) {
        if (o.id == id) object = &o;
      }
      if (object == nullptr) return {false, "no object '" + id + "' to look at"};
      robot_.PreviewLookAt(object->box.center());
    } else if (primitive.name == pp::kPickPrimitive || primitive.name == pp::kPlacePrimitive) {
      const bool pick = primitive.name == pp::kPickPrimitive;
      const auto& motion = primitive.bindings.Get<pm::ArmMotion>(pick ? pp::kPickMotionSuggestor
                                                                      : pp::kPlaceMotionSuggestor);
      const bool open_first =
          inner_.runner().arm().gripper_opening_m < worldmodel::kGripperMaxOpening - 1e-3;
      robot_.PreviewArm(ArmStepsOf(motion, open_first));
    } else {
      throw std::invalid_argument("live planning: unknown primitive '" + primitive.name + "'");
    }
    previewed_ = primitive.Describe();
    return {false, "not executed (no --execute): published on /pickplace/planned_trajectory"};
  }

  const std::string& previewed() const { return previewed_; }

 private:
  RobotExecutor& inner_;
  drivers::ros1::LiveRobot& robot_;
  std::string previewed_;
};

}  // namespace

std::string PlanLiveGoal(drivers::ros1::LivePlanRequest& request,
                         const LivePlanningOptions& options) {
  const std::string quoted = "'" + request.goal + "'";
  const bool execute = request.robot.executes();
  TaskSessionConfig config;
  config.goal_text = request.goal;
  config.order = pp::GoalOrder::kAsWritten;
  config.regions_base = options.regions_base;
  config.runner = options.profile.runner;
  config.domain = options.profile.domain;
  config.hpn = options.profile.hpn;
  config.domain.motion.move.max_time_s *= options.time_scale;
  config.domain.motion.move.simplify_time_s *= options.time_scale;
  config.domain.motion_time_limit_s *= options.time_scale;
  if (!execute) config.hpn.max_replans = 0;
  std::unique_ptr<TaskSession> session;
  try {  // a goal that does not parse, or names what the world does not know
    session = std::make_unique<TaskSession>(request.robot, config);
    session->executor().runner().ShareTracker(request.tracker);  // the ids the node publishes
    session->Start();
  } catch (const std::invalid_argument& e) {
    return std::string("bad goal: ") + e.what();
  }
  RobotExecutor& executor = session->executor();
  request.publish_status("planning " + quoted + (execute ? " (executing)" : " (preview)"));

  if (execute) {
    session->SetProgressCallback([&](const hpn::ProgressEvent& e) {
      if (e.kind == hpn::ProgressKind::kExecuting) request.publish_status("executing " + e.step);
      if (e.kind == hpn::ProgressKind::kReplanning) {
        request.publish_status("replanning: " + e.detail);
      }
    });
  }
  PreviewExecutor preview(executor, request.robot);
  const hpn::HpnResult result = execute ? session->Run() : session->Run(preview);
  request.publish_tree(hpn::PlanTreeToDot(result.tree));

  const std::string why = std::string(hpn::HpnStatusName(result.status)) +
                          (result.reason.empty() ? "" : ": " + result.reason);
  if (execute) {
    executor.Rescan();  // the world after the last primitive, from fresh clouds
    const bool holds = session->goal().Holds(executor.world());
    const std::string n = std::to_string(result.executed.size()) + " primitives";
    if (result.success && holds) {
      return "done: " + quoted + " holds in the perceived world (" + n + ")";
    }
    return "failed: " + quoted + (result.success ? "" : ": " + why) + "; " +
           (holds ? "it holds" : "it does not hold") + " in the perceived world (" + n + ")";
  }
  if (!preview.previewed().empty()) {
    return "planned: " + quoted + ": next primitive " + preview.previewed() +
           " published on /pickplace/planned_trajectory, not executed (no --execute)";
  }
  if (result.success) return "planned: " + quoted + " holds already (nothing to execute)";
  return "no plan: " + quoted + ": " + why;
}

}  // namespace pickplace::executive
