#include "tests/planning/pickplace/truth_executor.h"

#include <algorithm>
#include <set>

#include "planning/motion/grasps.h"
#include "planning/pickplace/fluents.h"
#include "worldmodel/robot/pr2_arm.h"
#include "worldmodel/robot/pr2_model.h"
#include "worldmodel/shape.h"
#include "worldmodel/world_from_scene.h"

namespace pickplace::planning::pickplace::testing {
namespace {

bool StartsAt(const motion::ArmMotion& m, const motion::RobotState& arm) {
  return !m.segments.empty() && !m.segments.front().path.empty() &&
         motion::JointDistance(m.segments.front().path.front(), arm.q) < 1e-6;
}

}  // namespace

TruthExecutor::TruthExecutor(worldmodel::Scene scene, motion::PickPlaceParams params)
    : scene_(std::move(scene)),
      params_(std::make_shared<const motion::PickPlaceParams>(std::move(params))) {
  robot_.arm.torso_m = scene_.robot.torso_m;
  robot_.arm.q = scene_.robot.right_arm;
  robot_.arm.gripper_opening_m = scene_.robot.right_gripper_m;
  robot_.head_pan = scene_.robot.head_pan;
  robot_.head_tilt = scene_.robot.head_tilt;
  world_ = std::make_unique<PickPlaceWorld>(worldmodel::WorldModelFromScene(scene_),
                                            worldmodel::RegionsInBase(scene_), robot_, knowledge_,
                                            revision_, params_);
}

void TruthExecutor::MoveSceneObject(const std::string& id, const Eigen::Isometry3d& X_base_object) {
  for (auto& object : scene_.objects) {
    if (object.id != id) continue;
    object.shape =
        worldmodel::WithPose(object.shape, worldmodel::BaseLinkPose(scene_.robot) * X_base_object);
  }
}

void TruthExecutor::CheckSweep(const std::string& what, const std::string& handled,
                               const motion::ArmMotion& m, bool place) {
  // Real contact: the unpadded robot, a finer sweep than the planner's (5 mm), the true map.
  worldmodel::RobotCollisionParams robot = params_->checker.robot;
  robot.padding_m = 0.0;
  motion::TrajectoryValidity validity(world_->model().collision_map, revision_, robot, 0.005);
  const auto volume = place ? PlaceMotionVolume(*world_, m) : PickMotionVolume(*world_, handled, m);
  const auto offending = [&](const std::string& id) {
    const worldmodel::ObjectModel* o = world_->model().FindObject(id);
    return o != nullptr && o->movable && id != handled;
  };
  // An object the arm touches where the motion starts (the one a place has just released) may be
  // touched while the arm departs from it, never again once it has left.
  std::set<std::string> departing;
  for (const auto& id :
       validity.Overlaps(volume->segment_states[0], {m.segments[0].path.front()}, {}).objects) {
    if (offending(id)) departing.insert(id);
  }
  std::vector<std::string> hit;
  for (std::size_t i = 0; i < m.segments.size(); ++i) {
    const motion::ArmPath& path = m.segments[i].path;
    for (std::size_t k = 0; k + 1 < path.size() || (k == 0 && path.size() == 1); ++k) {
      const motion::ArmPath edge = path.size() == 1 ? path : motion::ArmPath{path[k], path[k + 1]};
      const auto& objects = validity.Overlaps(volume->segment_states[i], edge, {}).objects;
      for (auto it = departing.begin(); it != departing.end();) {
        it = std::find(objects.begin(), objects.end(), *it) == objects.end() ? departing.erase(it)
                                                                             : std::next(it);
      }
      for (const auto& id : objects) {
        if (!offending(id) || departing.count(id) > 0) continue;
        if (std::find(hit.begin(), hit.end(), id) == hit.end()) hit.push_back(id);
      }
    }
  }
  for (const auto& id : hit) collisions_.push_back(what + " sweeps through " + id);
}

hpn::ExecutionResult TruthExecutor::Execute(const hpn::Primitive& primitive) {
  hpn::ExecutionResult result;
  const std::string object = primitive.args.empty() ? std::string() : primitive.args.front();
  if (primitive.name == kScanPrimitive) {
    log_.push_back("Scan");
  } else if (primitive.name == kLookPrimitive) {
    log_.push_back("Look(" + object + ")");
    if (scene_.FindObject(object) == nullptr)
      result = {false, "no object " + object + " to look at"};
  } else if (primitive.name == kPickPrimitive) {
    log_.push_back("Pick(" + object + ")");
    const auto& m = primitive.bindings.Get<motion::ArmMotion>(kPickMotionSuggestor);
    const worldmodel::ObjectModel* o = world_->model().FindObject(object);
    if (robot_.arm.held || o == nullptr || !m.grasp) {
      result = {false, "cannot pick " + object};
    } else if (!StartsAt(m, robot_.arm)) {
      result = {false, "the pick motion does not start where the arm is"};
    } else if (!(m.grasp->X_base_tool * m.grasp->X_tool_object)
                    .isApprox(motion::ObjectPose(*o), 1e-6)) {
      result = {false, object + " is not where the grasp expects it"};
    } else {
      CheckSweep(log_.back(), object, m, false);
      robot_.X_base_picked_from = motion::ObjectPose(*o);
      robot_.arm.held = motion::PickPlacePlanner::Held(*o, *m.grasp);
      robot_.arm.gripper_opening_m = std::min(m.grasp->width_m, worldmodel::kGripperMaxOpening);
      robot_.arm.q = m.segments.back().path.back();
      MoveSceneObject(object, worldmodel::RightArmToolPose(robot_.arm.torso_m, robot_.arm.q) *
                                  m.grasp->X_tool_object);
    }
  } else if (primitive.name == kPlacePrimitive) {
    std::string region = primitive.args.size() > 1 ? primitive.args[1] : std::string();
    if (region == kUngraspRegion) {
      if (const hpn::Candidate* spot = primitive.bindings.Find(kParkingSuggestor)) {
        region = spot->label;
      }
    }
    log_.push_back("Place(" + object + ", " + region + ")");
    const auto& m = primitive.bindings.Get<motion::ArmMotion>(kPlaceMotionSuggestor);
    if (!robot_.arm.held || robot_.arm.held->id != object) {
      result = {false, "not holding " + object};
    } else if (!StartsAt(m, robot_.arm)) {
      result = {false, "the place motion does not start where the arm is"};
    } else {
      CheckSweep(log_.back(), object, m, true);
      MoveSceneObject(object, m.X_base_object_placed);
      robot_.arm.held.reset();
      robot_.X_base_picked_from.reset();
      robot_.arm.gripper_opening_m = worldmodel::kGripperMaxOpening;
      robot_.arm.q = m.segments.back().path.back();
    }
  } else {
    log_.push_back(primitive.name);
    result = {false, "unknown primitive " + primitive.name};
  }
  Rebuild(primitive, result.success);
  return result;
}

void TruthExecutor::Rebuild(const hpn::Primitive& primitive, bool success) {
  knowledge_ = AfterPrimitive(knowledge_, primitive, success);
  ++revision_;
  world_ = std::make_unique<PickPlaceWorld>(worldmodel::WorldModelFromScene(scene_),
                                            worldmodel::RegionsInBase(scene_), robot_, knowledge_,
                                            revision_, params_);
}

}  // namespace pickplace::planning::pickplace::testing
