#include "executive/robot_executor.h"

#include <stdexcept>

namespace pickplace::executive {

namespace pp = planning::pickplace;

RobotExecutor::RobotExecutor(drivers::Robot& robot, std::vector<worldmodel::Region> regions_base,
                             PrimitiveRunnerParams runner_params,
                             planning::motion::PickPlaceParams motion_params)
    : runner_(robot, std::move(runner_params)),
      regions_(std::move(regions_base)),
      motion_params_(
          std::make_shared<const planning::motion::PickPlaceParams>(std::move(motion_params))) {}

void RobotExecutor::MakeWorld(worldmodel::WorldModel model, pp::Knowledge knowledge) {
  pp::RobotKnowledge robot{runner_.arm(), runner_.head_pan(), runner_.head_tilt(),
                           runner_.X_base_picked_from()};
  // The old world goes first: its planner holds a reference to its model.
  if (world_) {
    swept_computed_ += world_->swept_overlaps_computed();
    swept_cached_ += world_->swept_overlaps_cached();
  }
  world_.reset();
  world_ = std::make_unique<pp::PickPlaceWorld>(std::move(model), regions_, std::move(robot),
                                                std::move(knowledge), revision_, motion_params_);
}

void RobotExecutor::Start(bool full_scan) {
  revision_ = 0;
  MakeWorld(runner_.Start(full_scan), pp::Knowledge{});
}

const pp::PickPlaceWorld& RobotExecutor::world() const {
  if (!world_) throw std::logic_error("RobotExecutor: Start was not called");
  return *world_;
}

const planning::hpn::World& RobotExecutor::CurrentWorld() const { return world(); }

std::size_t RobotExecutor::swept_overlaps_computed() const {
  return swept_computed_ + (world_ ? world_->swept_overlaps_computed() : 0);
}

std::size_t RobotExecutor::swept_overlaps_cached() const {
  return swept_cached_ + (world_ ? world_->swept_overlaps_cached() : 0);
}

planning::hpn::ExecutionResult RobotExecutor::Execute(const planning::hpn::Primitive& primitive) {
  const pp::Knowledge before = world().knowledge();
  worldmodel::WorldModel model;
  const bool arm = primitive.name == pp::kPickPrimitive || primitive.name == pp::kPlacePrimitive;
  const planning::motion::CollisionChecker* gate =
      gate_ && arm ? &world().planner().checker() : nullptr;
  const planning::hpn::ExecutionResult result = runner_.Execute(primitive, &model, gate);
  ++revision_;
  MakeWorld(std::move(model), pp::AfterPrimitive(before, primitive, result.success));
  if (executed_) executed_(runner_.records().back());
  return result;
}

void RobotExecutor::Rescan() {
  const pp::Knowledge knowledge = world().knowledge();
  worldmodel::WorldModel model = runner_.Rescan();
  ++revision_;
  MakeWorld(std::move(model), knowledge);
}

}  // namespace pickplace::executive
