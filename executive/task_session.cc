#include "executive/task_session.h"

#include <utility>

namespace pickplace::executive {

namespace hpn = planning::hpn;
namespace pp = planning::pickplace;

TaskSession::TaskSession(drivers::Robot& robot, TaskSessionConfig config)
    : config_(std::move(config)),
      fluents_(pp::ParseGoalFluents(config_.goal_text)),
      goal_(fluents_),
      executor_(std::make_unique<RobotExecutor>(robot, config_.regions_base, config_.runner,
                                                config_.domain.motion)) {
  config_.domain.placement_order = pp::PlacementOrder(fluents_, config_.order);
  domain_ = pp::MakePickPlaceDomain(config_.domain, &domain_stats_);
  planner_ = std::make_unique<hpn::Hpn>(domain_, config_.hpn);
}

void TaskSession::Start() {
  executor_->Start();
  pp::ValidateGoal(goal_, executor_->world());
}

void TaskSession::SetProgressCallback(hpn::ProgressCallback callback) {
  planner_->SetProgressCallback(std::move(callback));
}

hpn::HpnResult TaskSession::Run() { return planner_->Run(goal_, *executor_); }

hpn::HpnResult TaskSession::Run(hpn::Executor& executor) { return planner_->Run(goal_, executor); }

}  // namespace pickplace::executive
