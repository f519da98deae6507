#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "executive/primitive_runner.h"
#include "planning/hpn/executor.h"
#include "planning/pickplace/domain_world.h"
#include "worldmodel/region.h"

namespace pickplace::executive {

/// The HPN engine's executor for the pickplace domain (docs/architecture.md, "The loop"): a
/// primitive goes to a drivers::Robot (simulated or the PR2) and the perception pipeline
/// (PrimitiveRunner), and comes back as a new PickPlaceWorld: the perceived world model, the
/// regions (base_link), the robot's joints and held object, the knowledge after the primitive
/// (planning::pickplace::AfterPrimitive) and the revision one higher. Lives in executive/ because
/// it wires drivers/ and pipeline/ to planning/pickplace/ (drivers/ knows no domain).
/// Non-copyable; keeps a reference to the robot.
class RobotExecutor : public planning::hpn::Executor {
 public:
  RobotExecutor(drivers::Robot& robot, std::vector<worldmodel::Region> regions_base,
                PrimitiveRunnerParams runner_params = {},
                planning::motion::PickPlaceParams motion_params = {});
  RobotExecutor(const RobotExecutor&) = delete;
  RobotExecutor& operator=(const RobotExecutor&) = delete;

  /// Perceives the first world (PrimitiveRunner::Start; revision 0, nothing known yet: the
  /// domain still plans its Scan).
  void Start(bool full_scan = true);

  /// The current world. Throws std::logic_error before Start.
  const planning::hpn::World& CurrentWorld() const override;
  /// The current world as the domain's type. Throws std::logic_error before Start.
  const planning::pickplace::PickPlaceWorld& world() const;

  /// Runs the primitive and re-perceives (see PrimitiveRunner::Execute), every pick and place
  /// motion through the safety gate on the current world's collision map (its planner's checker)
  /// unless SetSafetyGate(false); then calls the executed callback. Throws std::logic_error
  /// before Start.
  planning::hpn::ExecutionResult Execute(const planning::hpn::Primitive& primitive) override;

  /// A final scan and perception update (no primitive, knowledge kept), e.g. to check the
  /// outcome. Throws std::logic_error before Start.
  void Rescan();

  /// Called after every primitive with its record (and the new world).
  using ExecutedCallback = std::function<void(const PrimitiveRecord&)>;
  void SetExecutedCallback(ExecutedCallback callback) { executed_ = std::move(callback); }

  /// The safety gate (PrimitiveRunner::Execute) on or off; on by default.
  void SetSafetyGate(bool on) { gate_ = on; }

  /// Swept-volume overlap checks over every world revision so far: computed, from the cache.
  std::size_t swept_overlaps_computed() const;
  std::size_t swept_overlaps_cached() const;

  /// The parameters of the pick and place motions the domain plans on this executor's worlds.
  const planning::motion::PickPlaceParams& motion_params() const { return *motion_params_; }

  PrimitiveRunner& runner() { return runner_; }
  const PrimitiveRunner& runner() const { return runner_; }

 private:
  void MakeWorld(worldmodel::WorldModel model, planning::pickplace::Knowledge knowledge);

  PrimitiveRunner runner_;
  std::vector<worldmodel::Region> regions_;
  /// Shared by every world revision.
  std::shared_ptr<const planning::motion::PickPlaceParams> motion_params_;
  std::unique_ptr<planning::pickplace::PickPlaceWorld> world_;
  std::uint64_t revision_ = 0;
  std::size_t swept_computed_ = 0, swept_cached_ = 0;  ///< of the revisions before world_
  ExecutedCallback executed_;
  bool gate_ = true;
};

}  // namespace pickplace::executive
