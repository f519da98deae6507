#pragma once

// The shipped swap scene as a PickPlaceWorld (ground truth), for the domain's unit tests.

#include <memory>
#include <string>

#include "planning/motion/pick_place.h"
#include "planning/pickplace/domain_world.h"
#include "worldmodel/scene.h"
#include "worldmodel/scene_yaml.h"
#include "worldmodel/world_from_scene.h"

namespace pickplace::planning::pickplace::testing {

inline worldmodel::Scene SwapScene() {
  return worldmodel::LoadScene(PICKPLACE_DATASETS_DIR "/scenes/swap.yaml");
}

/// The swap scene's world with the given knowledge and arm (default: the scene's arm).
inline std::unique_ptr<PickPlaceWorld> MakeWorld(const worldmodel::Scene& scene,
                                                 Knowledge knowledge = {},
                                                 std::optional<RobotKnowledge> robot = {}) {
  RobotKnowledge r;
  r.arm.torso_m = scene.robot.torso_m;
  r.arm.q = scene.robot.right_arm;
  r.arm.gripper_opening_m = scene.robot.right_gripper_m;
  return std::make_unique<PickPlaceWorld>(worldmodel::WorldModelFromScene(scene),
                                          worldmodel::RegionsInBase(scene), robot ? *robot : r,
                                          std::move(knowledge), 1);
}

/// The robot at the end of `pick`'s lift, holding `id` in its grasp.
inline RobotKnowledge HoldingAtLiftEnd(const PickPlaceWorld& w, const std::string& id,
                                       const motion::ArmMotion& pick) {
  RobotKnowledge r = w.robot();
  r.arm.q = pick.segments.back().path.back();
  r.arm.held = motion::PickPlacePlanner::Held(*w.model().FindObject(id), *pick.grasp);
  r.arm.gripper_opening_m = pick.grasp->width_m;
  return r;
}

}  // namespace pickplace::planning::pickplace::testing
