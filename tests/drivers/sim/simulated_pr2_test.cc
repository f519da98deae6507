#include "drivers/sim/simulated_pr2.h"

#include <gtest/gtest.h>

#include "tests/drivers/sim/sim_test_util.h"
#include "worldmodel/robot/pr2_model.h"

namespace pickplace::drivers::sim {
namespace {

SensorSimParams Small() {
  SensorSimParams p;
  p.laser.scans = 8;
  return p;
}

TEST(SimulatedPr2Test, SenseGivesStereoLaserAndJointsInBaseLinkConventions) {
  SimulatedPr2 robot(SwapScene(), Small(), 1);
  const pipeline::SensorFrame f = robot.Sense();
  const auto& r = robot.scene().robot;
  EXPECT_TRUE(f.stereo.X_base_sensor.isApprox(
      worldmodel::NarrowStereoOpticalPose(r.torso_m, r.head_pan, r.head_tilt), 1e-12));
  ASSERT_TRUE(f.laser.has_value());
  EXPECT_GT(f.laser->size(), 0u);
  EXPECT_EQ(f.joints.Find("torso_lift_joint").value_or(-1), r.torso_m);
  EXPECT_EQ(f.joints.Find("head_tilt_joint").value_or(-1), r.head_tilt);
  EXPECT_EQ(f.joints.Find("r_elbow_flex_joint").value_or(0), r.right_arm[3]);
  EXPECT_EQ(f.joints.Find("l_shoulder_pan_joint").value_or(-1), r.left_arm[0]);
  EXPECT_EQ(f.joints.names.size(), 18u);
  EXPECT_GT(f.stamp_s, 0.0);
}

TEST(SimulatedPr2Test, SuccessiveFramesDifferButRunsRepeat) {
  SimulatedPr2 a(SwapScene(), Small(), 7), b(SwapScene(), Small(), 7);
  const auto a1 = a.CaptureStereo(), a2 = a.CaptureStereo();
  const auto b1 = b.CaptureStereo();
  EXPECT_EQ(a1.truth_solid, b1.truth_solid);
  std::size_t same = 0, finite = 0;
  for (std::size_t i = 0; i < a1.cloud.size(); ++i) {
    if (!a1.cloud.points[i].allFinite()) continue;
    ++finite;
    ASSERT_EQ(a1.cloud.points[i], b1.cloud.points[i]);
    same += a2.cloud.points[i] == a1.cloud.points[i];
  }
  EXPECT_LT(same, finite / 10);  // new noise in the second frame
}

TEST(SimulatedPr2Test, StereoFrameSeesTheCabinetFromTheHead) {
  SimulatedPr2 robot(SwapScene(), Small(), 1);
  const auto c = robot.CaptureStereo();
  const auto& solids = robot.raycaster().solids();
  std::size_t cabinet = 0;
  for (int t : c.truth_solid)
    cabinet += t >= 0 && solids[t].kind == worldmodel::SolidKind::kCabinet;
  EXPECT_GT(cabinet, 10000u);
}

}  // namespace
}  // namespace pickplace::drivers::sim
