#include "drivers/sim/simulated_pr2.h"

#include "worldmodel/robot/pr2_model.h"

namespace pickplace::drivers::sim {
namespace {

// Distinct seed streams per sensor so that adding laser sweeps does not change stereo frames.
constexpr std::uint64_t kStereoStream = 0x5354455245ULL;
constexpr std::uint64_t kLaserStream = 0x4c41534552ULL;

}  // namespace

SimulatedPr2::SimulatedPr2(worldmodel::Scene scene, SensorSimParams params, std::uint64_t seed)
    : params_(params), seed_(seed) {
  SetScene(std::move(scene));
}

void SimulatedPr2::SetScene(worldmodel::Scene scene) {
  std::vector<worldmodel::Solid> solids = worldmodel::SceneSolids(scene);
  int table_solid = -1;
  for (std::size_t i = 0; i < solids.size(); ++i) {
    if (solids[i].part == worldmodel::PartKind::kTableTop) table_solid = static_cast<int>(i);
  }
  raycaster_ = std::make_unique<Raycaster>(std::move(solids), true, params_.floor_half_size_m);
  table_solid_ = table_solid;
  scene_ = std::move(scene);
}

Eigen::Isometry3d SimulatedPr2::BasePose() const { return worldmodel::BaseLinkPose(scene_.robot); }

Eigen::Isometry3d SimulatedPr2::StereoPose() const {
  const auto& r = scene_.robot;
  return worldmodel::NarrowStereoOpticalPose(r.torso_m, r.head_pan, r.head_tilt);
}

SimulatedCloud SimulatedPr2::CaptureStereo() {
  const Eigen::Isometry3d X_base_optical = StereoPose();
  SimulatedCloud c =
      SimulateStereo(*raycaster_, BasePose() * X_base_optical, X_base_optical, table_solid_,
                     params_.stereo, seed_ ^ (kStereoStream + 0x100000000ULL * stereo_count_++));
  c.cloud.stamp_s = now_s_;
  return c;
}

SimulatedCloud SimulatedPr2::CaptureLaserSweep() {
  SimulatedCloud c =
      SimulateLaserSweep(*raycaster_, BasePose(), scene_.robot.torso_m, params_.laser,
                         seed_ ^ (kLaserStream + 0x100000000ULL * laser_count_++));
  c.cloud.stamp_s += now_s_;
  now_s_ += params_.laser.sweep_duration_s;
  return c;
}

pipeline::SensorFrame SimulatedPr2::Sense() {
  pipeline::SensorFrame frame;
  frame.laser = CaptureLaserSweep().cloud;
  frame.stereo = CaptureStereo().cloud;
  frame.joints = Joints();
  frame.stamp_s = now_s_;
  return frame;
}

pipeline::JointState SimulatedPr2::Joints() const {
  const auto& r = scene_.robot;
  pipeline::JointState js;
  js.names = {"torso_lift_joint", "head_pan_joint", "head_tilt_joint"};
  js.positions = {r.torso_m, r.head_pan, r.head_tilt};
  const auto& right = worldmodel::Pr2RightArmJoints();
  const auto& left = worldmodel::Pr2LeftArmJoints();
  for (int i = 0; i < 7; ++i) {
    js.names.push_back(right[i].name);
    js.positions.push_back(r.right_arm[i]);
  }
  for (int i = 0; i < 7; ++i) {
    js.names.push_back(left[i].name);
    js.positions.push_back(r.left_arm[i]);
  }
  js.names.push_back("r_gripper_joint");
  js.positions.push_back(r.right_gripper_m);
  return js;
}

}  // namespace pickplace::drivers::sim
