#include "planning/motion/motion_types.h"

#include <algorithm>
#include <cmath>

#include "worldmodel/robot/pr2_model.h"

namespace pickplace::planning::motion {
namespace {

// Lever arms (m) of the right arm's joints, conservative: the farthest any point of the chain
// beyond a joint lies from that joint's axis, without a held object. Shoulder pan and lift: the
// upper arm 0.4 + forearm 0.321 + tool 0.18 + fingertip spheres 0.05 beyond the tool frame, plus
// the 0.1 pan-to-lift offset for the pan. Upper-arm roll (its axis runs along the upper arm):
// the forearm and hand folded at 90 degrees. Elbow flex: forearm + hand. The forearm roll, wrist
// flex and wrist roll: the hand (0.18 + 0.05) and finger width.
constexpr double kLever[7] = {1.06, 0.96, 0.56, 0.56, 0.24, 0.24, 0.24};

}  // namespace

const char* MotionStatusName(MotionStatus status) {
  switch (status) {
    case MotionStatus::kSolved:
      return "solved";
    case MotionStatus::kNoIk:
      return "no IK";
    case MotionStatus::kStartInCollision:
      return "start in collision";
    case MotionStatus::kGoalInCollision:
      return "goal in collision";
    case MotionStatus::kTimedOut:
      return "timed out";
    case MotionStatus::kNoPath:
      return "no path";
    case MotionStatus::kTooShort:
      return "too short";
  }
  return "unknown";
}

double JointDistance(const worldmodel::ArmJoints& a, const worldmodel::ArmJoints& b) {
  const auto& joints = worldmodel::Pr2RightArmJoints();
  double s = 0.0;
  for (int j = 0; j < 7; ++j) {
    double d = b[j] - a[j];
    if (joints[j].continuous) d = std::remainder(d, 2 * M_PI);
    s += d * d;
  }
  return std::sqrt(s);
}

double PathLengthRad(const ArmPath& path) {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    double s = 0.0;
    for (int j = 0; j < 7; ++j) s += (path[i][j] - path[i - 1][j]) * (path[i][j] - path[i - 1][j]);
    length += std::sqrt(s);
  }
  return length;
}

Deadline Deadline::In(double seconds) {
  if (!std::isfinite(seconds) || seconds > 1e6) return Deadline();
  return Deadline(Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                     std::chrono::duration<double>(std::max(0.0, seconds))));
}

double Deadline::RemainingS() const {
  if (end_ == Clock::time_point::max()) return 1e9;
  return std::max(0.0, std::chrono::duration<double>(end_ - Clock::now()).count());
}

double MaxPointDisplacementM(const worldmodel::ArmJoints& dq, double held_reach_m) {
  // A held object adds its reach to every joint's lever (it hangs beyond the tool frame).
  double d = 0.0;
  for (int j = 0; j < 7; ++j) d += std::abs(dq[j]) * (kLever[j] + std::max(0.0, held_reach_m));
  return d;
}

int DenseSteps(const worldmodel::ArmJoints& a, const worldmodel::ArmJoints& b, double resolution_m,
               double held_reach_m) {
  worldmodel::ArmJoints dq;
  for (int j = 0; j < 7; ++j) dq[j] = b[j] - a[j];
  const double d = MaxPointDisplacementM(dq, held_reach_m);
  return std::max(1, static_cast<int>(std::ceil(d / resolution_m)));
}

worldmodel::ArmJoints Interpolate(const worldmodel::ArmJoints& a, const worldmodel::ArmJoints& b,
                                  double t) {
  worldmodel::ArmJoints q;
  for (int j = 0; j < 7; ++j) q[j] = a[j] + t * (b[j] - a[j]);
  return q;
}

}  // namespace pickplace::planning::motion
