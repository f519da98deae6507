#pragma once

// A test executor of the domain tests' own: it applies each primitive to a ground-truth scene and
// hands back the perfect world model of the result (WorldModelFromScene), so that the domain can
// be run end to end at the symbolic level without the simulator or perception.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "planning/hpn/executor.h"
#include "planning/pickplace/domain_world.h"
#include "worldmodel/scene.h"

namespace pickplace::planning::pickplace::testing {

/// Executes ScanPrimitive, LookPrimitive, PickPrimitive and PlacePrimitive on a scene:
/// - a pick checks that its motion starts where the arm is and that the object stands where the
///   grasp expects it, then keeps the object in the hand (rigidly, at the motion's final
///   configuration);
/// - a place checks the same of the held object, then stands it at the motion's placed pose and
///   opens the hand;
/// - every pick and place motion is checked against the true scene before it runs: the movable
///   objects its swept volume reaches, other than the one handled, are recorded in collisions();
/// - after every primitive the world is rebuilt from the scene (revision + 1), with the knowledge
///   AfterPrimitive gives.
class TruthExecutor : public hpn::Executor {
 public:
  explicit TruthExecutor(worldmodel::Scene scene, motion::PickPlaceParams params = {});

  const hpn::World& CurrentWorld() const override { return *world_; }
  hpn::ExecutionResult Execute(const hpn::Primitive& primitive) override;

  const PickPlaceWorld& world() const { return *world_; }
  const worldmodel::Scene& scene() const { return scene_; }
  /// What ran, in order: "Scan", "Look(thing0)", "Pick(thing0)", "Place(thing0, loc_back)" (for
  /// an Ungrasp, the parking space's name).
  const std::vector<std::string>& log() const { return log_; }
  /// "Pick(thing0) sweeps through thing1", one per offending motion.
  const std::vector<std::string>& collisions() const { return collisions_; }

 private:
  void Rebuild(const hpn::Primitive& primitive, bool success);
  void MoveSceneObject(const std::string& id, const Eigen::Isometry3d& X_base_object);
  void CheckSweep(const std::string& what, const std::string& handled, const motion::ArmMotion& m,
                  bool place);

  worldmodel::Scene scene_;
  std::shared_ptr<const motion::PickPlaceParams> params_;  // every revision shares it
  RobotKnowledge robot_;
  Knowledge knowledge_;
  std::uint64_t revision_ = 0;
  std::unique_ptr<PickPlaceWorld> world_;
  std::vector<std::string> log_;
  std::vector<std::string> collisions_;
};

}  // namespace pickplace::planning::pickplace::testing
