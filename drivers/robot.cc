#include "drivers/robot.h"

#include <stdexcept>

#include "worldmodel/robot/pr2_model.h"

namespace pickplace::drivers {

const char* ArmStatusName(ArmStatus status) {
  switch (status) {
    case ArmStatus::kDone:
      return "done";
    case ArmStatus::kRejected:
      return "rejected";
    case ArmStatus::kGraspFailed:
      return "grasp failed";
    case ArmStatus::kStopped:
      return "stopped";
  }
  return "unknown";
}

worldmodel::ArmJoints RightArmFromJoints(const pipeline::JointState& joints) {
  worldmodel::ArmJoints q{};
  const auto& spec = worldmodel::Pr2RightArmJoints();
  for (int i = 0; i < 7; ++i) {
    const auto v = joints.Find(spec[i].name);
    if (!v) {
      throw std::invalid_argument(std::string("joint state: no ") + spec[i].name);
    }
    q[i] = *v;
  }
  return q;
}

double JointOr(const pipeline::JointState& joints, const std::string& name, double fallback) {
  const auto v = joints.Find(name);
  return v ? *v : fallback;
}

}  // namespace pickplace::drivers
