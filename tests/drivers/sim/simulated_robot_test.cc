#include "drivers/sim/simulated_robot.h"

#include <gtest/gtest.h>

#include <cmath>

#include "planning/motion/ik.h"
#include "tests/drivers/sim/sim_test_util.h"
#include "worldmodel/robot/pr2_arm.h"
#include "worldmodel/robot/pr2_model.h"

namespace pickplace::drivers::sim {
namespace {

using worldmodel::ArmJoints;

// A table (top at z 0.75, front edge x 0.62) with one box standing on it, the PR2 at the origin;
// the arm starts at `start`.
constexpr double kBoxX = 0.70, kBoxY = -0.25;
constexpr double kBoxWidthY = 0.06;

worldmodel::Scene BoxScene() {
  worldmodel::Scene scene;
  scene.name = "box";
  scene.table.X_world_table.translation() = Eigen::Vector3d(1.02, -0.32, 0.735);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(kBoxX, kBoxY, 0.75 + 0.04);
  worldmodel::SceneObject box{
      "box0",
      "box",
      worldmodel::OrientedBox(X, Eigen::Vector3d(0.025, 0.5 * kBoxWidthY, 0.04)),
      {30, 60, 190},
      true};
  scene.objects.push_back(box);
  scene.robot.torso_m = 0.02;
  scene.robot.head_pan = -0.2;
  scene.robot.head_tilt = 0.6;
  scene.robot.left_arm = worldmodel::kLeftArmTucked;
  scene.robot.right_gripper_m = 0.0;
  return scene;
}

SimulatedRobotParams Small() {
  SimulatedRobotParams p;
  p.sensors.laser.scans = 8;
  return p;
}

// r_gripper_tool_frame in base_link at a world position, pointing along +x with the fingers
// closing along y.
Eigen::Isometry3d ToolAt(const worldmodel::Scene& scene, const Eigen::Vector3d& p_world) {
  Eigen::Isometry3d X_world_tool = Eigen::Isometry3d::Identity();
  X_world_tool.translation() = p_world;
  return worldmodel::BaseLinkPose(scene.robot).inverse() * X_world_tool;
}

// A Cartesian straight line of the tool from `a` to `b` (world positions) by IK at 5 mm steps,
// each solution nearest the previous.
std::vector<ArmJoints> Line(const worldmodel::Scene& scene, const ArmJoints& seed,
                            const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  planning::motion::RightArmIk ik;
  std::vector<ArmJoints> path;
  ArmJoints q = seed;
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.005)));
  for (int i = 0; i <= n; ++i) {
    const auto s = ik.SolveNearest(scene.robot.torso_m,
                                   ToolAt(scene, a + (b - a) * (static_cast<double>(i) / n)), q);
    EXPECT_TRUE(s.has_value()) << "IK failed at step " << i;
    if (!s) break;
    // Continuous joints (forearm and wrist roll) unwrapped next to the previous waypoint: the
    // robot interpolates joint values linearly.
    ArmJoints next = *s;
    for (int j : {4, 6}) next[j] = q[j] + std::remainder(next[j] - q[j], 2 * M_PI);
    q = next;
    path.push_back(q);
  }
  return path;
}

const Eigen::Vector3d kBoxCentre(kBoxX, kBoxY, 0.79);
const Eigen::Vector3d kPreGrasp = kBoxCentre - Eigen::Vector3d(0.10, 0, 0);
const Eigen::Vector3d kLifted = kBoxCentre + Eigen::Vector3d(0, 0, 0.10);

// The scene with the arm at the pre-grasp, and the approach, lift paths.
struct PickSetup {
  worldmodel::Scene scene;
  std::vector<ArmJoints> approach;
  std::vector<ArmJoints> lift;
};

PickSetup MakePick() {
  PickSetup s{BoxScene(), {}, {}};
  planning::motion::RightArmIk ik;
  const auto q_pre = ik.SolveNearest(s.scene.robot.torso_m, ToolAt(s.scene, kPreGrasp),
                                     worldmodel::kRightArmUntucked);
  EXPECT_TRUE(q_pre.has_value());
  s.scene.robot.right_arm = q_pre.value_or(ArmJoints{});
  s.approach = Line(s.scene, s.scene.robot.right_arm, kPreGrasp, kBoxCentre);
  s.lift = Line(s.scene, s.approach.back(), kBoxCentre, kLifted);
  return s;
}

Eigen::Vector3d ObjectCentre(const SimulatedRobot& robot, const std::string& id) {
  return worldmodel::PoseOf(robot.truth().FindObject(id)->shape).translation();
}

double Yaw(const Eigen::Isometry3d& X) { return std::atan2(X.linear()(1, 0), X.linear()(0, 0)); }

TEST(SimulatedRobotTest, ClosingOnAnObjectAttachesItAndItFollowsTheTool) {
  PickSetup s = MakePick();
  SimulatedRobot robot(s.scene, Small(), 3);
  const ArmResult r = robot.RunArm({ArmStep::Open("open"), ArmStep::Path("approach", s.approach),
                                    ArmStep::Close(), ArmStep::Path("lift", s.lift)});
  EXPECT_EQ(r.status, ArmStatus::kDone) << r.message;
  EXPECT_TRUE(r.holding);
  ASSERT_TRUE(robot.held().has_value());
  EXPECT_EQ(*robot.held(), "box0");
  // The pads closed on the box's width across them (tool y is world y here).
  EXPECT_NEAR(r.gripper_opening_m, kBoxWidthY, 1e-6);
  // Lifted straight up by 10 cm with the tool: x and y unchanged.
  const Eigen::Vector3d c = ObjectCentre(robot, "box0");
  EXPECT_NEAR(c.x(), kBoxX, 1e-4);
  EXPECT_NEAR(c.y(), kBoxY, 1e-4);
  EXPECT_NEAR(c.z(), 0.79 + 0.10, 1e-4);
  // Nothing but the handled box was touched (the fingers open 9 cm around a 6 cm box).
  for (const auto& contact : r.contacts) {
    EXPECT_EQ(contact.hit, "box0")
        << contact.step << " " << contact.part << " " << contact.link << " depth "
        << contact.depth_m << " at " << contact.first_fraction << " x" << contact.samples;
  }
  // The relative pose stays what it was at the grasp.
  const Eigen::Isometry3d X_world_tool =
      worldmodel::BaseLinkPose(robot.truth().robot) * robot.ToolPose();
  EXPECT_TRUE((X_world_tool * robot.X_tool_held())
                  .isApprox(worldmodel::PoseOf(robot.truth().FindObject("box0")->shape), 1e-9));
  // The joints the robot reports are where the lift ended.
  EXPECT_EQ(RightArmFromJoints(robot.Joints()), s.lift.back());
  EXPECT_NEAR(JointOr(robot.Joints(), "r_gripper_joint", -1), kBoxWidthY, 1e-6);
  EXPECT_GT(r.duration_s, 0.0);
}

TEST(SimulatedRobotTest, ReleasedObjectSettlesOnTheTableWithASmallSeededError) {
  PickSetup s = MakePick();
  // Down again to 5 mm above where it stood, then open.
  const std::vector<ArmJoints> lower =
      Line(s.scene, s.lift.back(), kLifted, kBoxCentre + Eigen::Vector3d(0, 0, 0.005));
  auto run = [&](std::uint64_t seed) {
    auto robot = std::make_unique<SimulatedRobot>(s.scene, Small(), seed);
    robot->RunArm({ArmStep::Open("open"), ArmStep::Path("approach", s.approach), ArmStep::Close(),
                   ArmStep::Path("lift", s.lift)});
    const ArmResult r = robot->RunArm({ArmStep::Path("lower", lower), ArmStep::Open()});
    EXPECT_EQ(r.status, ArmStatus::kDone);
    EXPECT_FALSE(r.holding);
    EXPECT_NE(r.message.find("onto table_top"), std::string::npos) << r.message;
    return robot;
  };
  const auto a = run(5), b = run(5), c = run(6);
  EXPECT_FALSE(a->held().has_value());
  EXPECT_NEAR(a->Joints().Find("r_gripper_joint").value(), worldmodel::kGripperMaxOpening, 1e-12);
  const auto pose = [](const SimulatedRobot& r) {
    return worldmodel::PoseOf(r.truth().FindObject("box0")->shape);
  };
  const Eigen::Isometry3d Xa = pose(*a);
  // Resting on the top surface (z 0.75), upright, within the settle error of the release point.
  const auto& box = std::get<worldmodel::OrientedBox>(a->truth().FindObject("box0")->shape);
  EXPECT_NEAR(box.Support(-Eigen::Vector3d::UnitZ()).z(), 0.75, 1e-9);
  EXPECT_NEAR(Xa.linear()(2, 2), 1.0, 1e-12);
  const double e = a->params().settle_position_error_m;
  EXPECT_LE(std::abs(Xa.translation().x() - kBoxX), e + 2e-4);
  EXPECT_LE(std::abs(Xa.translation().y() - kBoxY), e + 2e-4);
  EXPECT_LE(std::abs(Yaw(Xa)), a->params().settle_yaw_error_rad + 1e-4);
  EXPECT_GT((Xa.translation() - Eigen::Vector3d(kBoxX, kBoxY, 0.79)).norm(), 1e-5);
  // Deterministic per seed, different across seeds.
  EXPECT_TRUE(pose(*b).isApprox(Xa, 1e-12));
  EXPECT_FALSE(pose(*c).isApprox(Xa, 1e-9));
}

TEST(SimulatedRobotTest, ClosingOnNothingFailsTheGrasp) {
  PickSetup s = MakePick();
  SimulatedRobot robot(s.scene, Small(), 1);
  // Close at the pre-grasp: 10 cm in front of the box, nothing between the pads.
  const ArmResult r = robot.RunArm({ArmStep::Open("open"), ArmStep::Close()});
  EXPECT_EQ(r.status, ArmStatus::kGraspFailed);
  EXPECT_FALSE(r.holding);
  EXPECT_FALSE(robot.held().has_value());
  EXPECT_EQ(r.gripper_opening_m, 0.0);
  EXPECT_NE(r.message.find("closed on nothing"), std::string::npos);
  // The box did not move.
  EXPECT_TRUE(ObjectCentre(robot, "box0").isApprox(kBoxCentre, 1e-12));
}

TEST(SimulatedRobotTest, AMotionThroughTheTableIsReportedWithWhatItHit) {
  PickSetup s = MakePick();
  SimulatedRobot robot(s.scene, Small(), 1);
  // From the pre-grasp forwards, left of the box and down: the tool ends 1 cm under the top
  // surface, inside the 3 cm slab.
  const Eigen::Vector3d below(0.74, -0.10, 0.74);
  const std::vector<ArmJoints> down = Line(s.scene, s.scene.robot.right_arm, kPreGrasp, below);
  const ArmResult r = robot.RunArm({ArmStep::Path("down", down)});
  EXPECT_EQ(r.status, ArmStatus::kDone);
  const RobotContact* table = nullptr;
  for (const auto& c : r.contacts) {
    if (c.hit == "table_top" && (table == nullptr || c.depth_m > table->depth_m)) table = &c;
  }
  ASSERT_NE(table, nullptr) << "no contact with the table reported";
  EXPECT_EQ(table->step, "down");
  EXPECT_GT(table->first_fraction, 0.0);
  EXPECT_LT(table->first_fraction, 1.0);
  EXPECT_GT(table->samples, 1);
  // Independent check of the depth at the end: sample the finger spheres' surfaces against the
  // table slab, axis-aligned in world: |x - 1.02| <= 0.4, |y + 0.32| <= 0.6, 0.72 <= z <= 0.75.
  const Eigen::Isometry3d X_world_base = worldmodel::BaseLinkPose(s.scene.robot);
  worldmodel::RobotCollisionParams unpadded{0.0, worldmodel::kGripperMaxOpening};
  unpadded.gripper_opening_m = 0.0;  // the gripper never opened in this test
  double deepest = 0.0;
  for (const auto& sphere :
       worldmodel::RightArmSpheres(s.scene.robot.torso_m, down.back(), unpadded)) {
    const Eigen::Vector3d c = X_world_base * sphere.centre;
    for (int i = 0; i < 2000; ++i) {
      const double z = 1.0 - 2.0 * (i + 0.5) / 2000;
      const double rho = std::sqrt(1 - z * z), a = 2.399963 * i;
      const Eigen::Vector3d p =
          c + sphere.radius_m * Eigen::Vector3d(rho * std::cos(a), rho * std::sin(a), z);
      if (std::abs(p.x() - 1.02) <= 0.4 && std::abs(p.y() + 0.32) <= 0.6 && p.z() <= 0.75 &&
          p.z() >= 0.72) {
        deepest = std::max(deepest, 0.75 - p.z());
      }
    }
  }
  EXPECT_GT(deepest, 0.01);
  EXPECT_GE(table->depth_m + 1e-3, std::min(deepest, 0.03));
}

TEST(SimulatedRobotTest, PathsThatDoNotStartAtTheArmOrLeaveTheLimitsAreRejected) {
  PickSetup s = MakePick();
  SimulatedRobot robot(s.scene, Small(), 1);
  const ArmJoints start = robot.truth().robot.right_arm;
  std::vector<ArmJoints> late(s.approach.begin() + 5, s.approach.end());
  ArmResult r = robot.RunArm({ArmStep::Path("approach", late)});
  EXPECT_EQ(r.status, ArmStatus::kRejected);
  EXPECT_NE(r.message.find("from where the arm is"), std::string::npos) << r.message;
  EXPECT_EQ(robot.truth().robot.right_arm, start);
  std::vector<ArmJoints> wild = s.approach;
  wild.back()[3] = 0.5;  // elbow flex above its 0 limit
  r = robot.RunArm({ArmStep::Path("approach", wild)});
  EXPECT_EQ(r.status, ArmStatus::kRejected);
  EXPECT_NE(r.message.find("r_elbow_flex_joint"), std::string::npos) << r.message;
  EXPECT_EQ(robot.truth().robot.right_arm, start);
}

// Stereo points within 3 mm of the true box surface, in base_link.
std::size_t PointsOnBox(const pipeline::SensorFrame& f, const SimulatedRobot& robot) {
  const Eigen::Isometry3d X_base_world = worldmodel::BaseLinkPose(robot.truth().robot).inverse();
  const worldmodel::Shape box =
      worldmodel::TransformShape(robot.truth().FindObject("box0")->shape, X_base_world);
  std::size_t n = 0;
  for (std::size_t i = 0; i < f.stereo.size(); ++i) {
    if (!f.stereo.points[i].allFinite()) continue;
    if (std::abs(worldmodel::SignedDistance(box, f.stereo.PointInBase(i))) < 0.003) ++n;
  }
  return n;
}

TEST(SimulatedRobotTest, SensorsSeeTheMovedObjectAndTheSelfFilterCutsTheHeldOne) {
  PickSetup s = MakePick();
  for (bool filter : {false, true}) {
    SimulatedRobotParams p = Small();
    p.self_filter_held = filter;
    SimulatedRobot robot(s.scene, p, 2);
    EXPECT_GT(PointsOnBox(robot.Scan(), robot), 100u);
    const ArmResult r = robot.RunArm({ArmStep::Open("open"), ArmStep::Path("approach", s.approach),
                                      ArmStep::Close(), ArmStep::Path("lift", s.lift)});
    ASSERT_TRUE(r.frame.laser.has_value());
    if (filter) {
      EXPECT_EQ(PointsOnBox(r.frame, robot), 0u);
    } else {
      EXPECT_GT(PointsOnBox(r.frame, robot), 50u);  // seen 10 cm up, in the hand
    }
  }
}

TEST(SimulatedRobotTest, LookAtPointsTheCameraAtThePoint) {
  SimulatedRobot robot(BoxScene(), Small(), 1);
  const Eigen::Vector3d p_base(0.9, -0.5, 0.72);
  const pipeline::SensorFrame f = robot.LookAt(p_base);
  EXPECT_FALSE(f.laser.has_value());
  const auto& r = robot.truth().robot;
  const Eigen::Isometry3d X =
      worldmodel::NarrowStereoOpticalPose(r.torso_m, r.head_pan, r.head_tilt);
  EXPECT_TRUE(f.stereo.X_base_sensor.isApprox(X, 1e-12));
  const Eigen::Vector3d to = (p_base - X.translation()).normalized();
  EXPECT_LT(std::acos(std::min(1.0, to.dot(X.linear().col(2)))), 0.05);
  EXPECT_NEAR(robot.Joints().Find("head_pan_joint").value(), r.head_pan, 0);
  EXPECT_THROW(robot.LookAt(Eigen::Vector3d(NAN, 0, 0)), std::invalid_argument);
}

TEST(SimulatedRobotTest, TheObserverSeesEveryStepEnd) {
  PickSetup s = MakePick();
  SimulatedRobot robot(s.scene, Small(), 1);
  std::vector<std::string> steps;
  std::vector<bool> holding;
  robot.SetObserver([&](const SimulatedMoment& m) {
    steps.push_back(m.step);
    holding.push_back(m.held.has_value());
  });
  robot.RunArm({ArmStep::Open("open"), ArmStep::Path("approach", s.approach), ArmStep::Close(),
                ArmStep::Path("lift", s.lift)});
  ASSERT_GE(steps.size(), 4u);
  EXPECT_EQ(steps.front(), "open");
  EXPECT_EQ(steps.back(), "lift");
  EXPECT_TRUE(holding.back());
  EXPECT_NE(std::find(steps.begin(), steps.end(), "grasp"), steps.end());
  // The 10 cm approach at one moment per 3 cm of tool travel, plus its end.
  EXPECT_EQ(std::count(steps.begin(), steps.end(), "approach"), 4);
}

// Injected faults (issue 7): each fires at its scheduled count, does what it says, and is
// recorded; nothing fires without a schedule.

TEST(SimulatedRobotFaultsTest, TheHeldObjectSlipsPartWayThroughTheLiftAndFallsBackOnTheTable) {
  PickSetup s = MakePick();
  SimulatedRobotParams p = Small();
  p.faults.slip_on_grasp = 1;
  p.faults.slip_fraction = 0.5;
  SimulatedRobot robot(s.scene, p, 3);
  const ArmResult r = robot.RunArm({ArmStep::Open("open"), ArmStep::Path("approach", s.approach),
                                    ArmStep::Close(), ArmStep::Path("lift", s.lift)});
  EXPECT_EQ(r.status, ArmStatus::kDone) << r.message;
  EXPECT_FALSE(r.holding);
  EXPECT_FALSE(robot.held().has_value());
  EXPECT_NE(r.message.find("box0 slipped out of the gripper"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("onto table_top"), std::string::npos) << r.message;
  EXPECT_EQ(r.gripper_opening_m, 0.0);  // the fingers closed on nothing
  // The lift went on to its end without the box.
  EXPECT_EQ(RightArmFromJoints(robot.Joints()), s.lift.back());
  // The box stands on the table top again (bottom at z 0.75), near where it was picked: it left
  // the table by about half the 10 cm lift before it fell.
  const auto& box = std::get<worldmodel::OrientedBox>(robot.truth().FindObject("box0")->shape);
  EXPECT_NEAR(box.Support(-Eigen::Vector3d::UnitZ()).z(), 0.75, 1e-9);
  const Eigen::Vector3d c = ObjectCentre(robot, "box0");
  EXPECT_LT((c.head<2>() - kBoxCentre.head<2>()).norm(), p.settle_position_error_m * 1.5 + 1e-3);
  ASSERT_EQ(robot.fired_faults().size(), 1u);
  EXPECT_EQ(robot.fired_faults()[0].kind, SimFault::kSlip);
  EXPECT_EQ(robot.fired_faults()[0].count, 1);
  EXPECT_STREQ(SimFaultName(SimFault::kSlip), "slip");
  EXPECT_EQ(robot.grasps(), 1);
}

TEST(SimulatedRobotFaultsTest, APathStepStopsPartWayAndTheArmStaysWhereItStopped) {
  PickSetup s = MakePick();
  SimulatedRobotParams p = Small();
  p.faults.stop_on_path_step = 1;  // the approach
  p.faults.stop_fraction = 0.5;
  SimulatedRobot robot(s.scene, p, 1);
  const ArmResult r = robot.RunArm({ArmStep::Open("open"), ArmStep::Path("approach", s.approach),
                                    ArmStep::Close(), ArmStep::Path("lift", s.lift)});
  EXPECT_EQ(r.status, ArmStatus::kStopped);
  EXPECT_STREQ(ArmStatusName(r.status), "stopped");
  EXPECT_NE(r.message.find("approach stopped at"), std::string::npos) << r.message;
  // The grasp and the lift did not run: nothing held, the gripper still open.
  EXPECT_FALSE(r.holding);
  EXPECT_NEAR(r.gripper_opening_m, worldmodel::kGripperMaxOpening, 1e-12);
  // The tool stands about half way along the 10 cm approach (forward kinematics of the joints
  // the robot reports).
  const ArmJoints q = RightArmFromJoints(robot.Joints());
  EXPECT_NE(q, s.approach.back());
  const Eigen::Vector3d tool =
      worldmodel::BaseLinkPose(robot.truth().robot) *
      worldmodel::RightArmToolPose(robot.truth().robot.torso_m, q).translation();
  EXPECT_NEAR(tool.x(), kPreGrasp.x() + 0.05, 0.015);
  EXPECT_TRUE(ObjectCentre(robot, "box0").isApprox(kBoxCentre, 1e-12));  // untouched
  ASSERT_EQ(robot.fired_faults().size(), 1u);
  EXPECT_EQ(robot.fired_faults()[0].kind, SimFault::kStop);
  EXPECT_EQ(robot.path_steps(), 1);
  // The next command starts where the arm is.
  std::vector<ArmJoints> rest = {q, s.approach.back()};
  EXPECT_EQ(robot.RunArm({ArmStep::Path("approach", rest)}).status, ArmStatus::kDone);
}

std::size_t NaNs(const worldmodel::PointCloud& c) {
  std::size_t n = 0;
  for (const auto& pt : c.points) n += pt.allFinite() ? 0 : 1;
  return n;
}

TEST(SimulatedRobotFaultsTest, OneStereoFrameHasALargeHole) {
  SimulatedRobotParams p = Small();
  p.faults.stereo_hole_on_frame = 2;
  p.faults.hole_area_fraction = 0.3;
  p.faults.hole_u = 0.5;
  p.faults.hole_v = 0.5;
  SimulatedRobot robot(BoxScene(), p, 1);
  const pipeline::SensorFrame a = robot.Sense();
  EXPECT_TRUE(robot.fired_faults().empty());
  const pipeline::SensorFrame b = robot.Sense();
  const pipeline::SensorFrame c = robot.Sense();
  const std::size_t pixels = std::size_t{a.stereo.width} * a.stereo.height;
  // The centred rectangle of 30 % of the image (351 x 263 px) is NaN in frame 2 only.
  const int w = a.stereo.width, h = a.stereo.height;
  auto centre_nan = [&](const pipeline::SensorFrame& f) {
    std::size_t n = 0, all = 0;
    for (int v = h / 2 - 120; v < h / 2 + 120; ++v) {
      for (int u = w / 2 - 160; u < w / 2 + 160; ++u, ++all) {
        n += f.stereo.points[static_cast<std::size_t>(v) * w + u].allFinite() ? 0 : 1;
      }
    }
    return static_cast<double>(n) / all;
  };
  EXPECT_DOUBLE_EQ(centre_nan(b), 1.0);
  EXPECT_LT(centre_nan(a), 0.9);
  EXPECT_LT(centre_nan(c), 0.9);
  EXPECT_GE(NaNs(b.stereo), NaNs(a.stereo) + static_cast<std::size_t>(0.2 * pixels));
  ASSERT_EQ(robot.fired_faults().size(), 1u);
  EXPECT_EQ(robot.fired_faults()[0].kind, SimFault::kStereoHole);
  EXPECT_EQ(robot.fired_faults()[0].count, 2);
  EXPECT_EQ(robot.stereo_frames(), 3);
}

TEST(SimulatedRobotFaultsTest, OneLaserSweepNeverArrivesAndTheFrameSaysSo) {
  SimulatedRobotParams p = Small();
  p.faults.missing_sweep = 2;
  SimulatedRobot robot(BoxScene(), p, 1);
  const pipeline::SensorFrame a = robot.Scan();
  EXPECT_TRUE(a.laser.has_value());
  EXPECT_FALSE(a.laser_missing);
  const pipeline::SensorFrame b = robot.Scan();
  EXPECT_FALSE(b.laser.has_value());
  EXPECT_TRUE(b.laser_missing);
  EXPECT_GT(b.stereo.size(), 0u);  // the stereo frame still comes
  const pipeline::SensorFrame c = robot.Scan();
  EXPECT_TRUE(c.laser.has_value());
  EXPECT_FALSE(c.laser_missing);
  EXPECT_FALSE(robot.Sense().laser_missing);  // a sense never asks for a sweep
  ASSERT_EQ(robot.fired_faults().size(), 1u);
  EXPECT_EQ(robot.fired_faults()[0].kind, SimFault::kMissingSweep);
  EXPECT_EQ(robot.fired_faults()[0].count, 2);
  EXPECT_EQ(robot.laser_sweeps(), 3);
}

TEST(SimulatedRobotFaultsTest, NothingFiresWithoutASchedule) {
  PickSetup s = MakePick();
  SimulatedRobot robot(s.scene, Small(), 1);
  robot.Scan();
  const ArmResult r = robot.RunArm({ArmStep::Open("open"), ArmStep::Path("approach", s.approach),
                                    ArmStep::Close(), ArmStep::Path("lift", s.lift)});
  EXPECT_EQ(r.status, ArmStatus::kDone);
  EXPECT_TRUE(r.holding);
  EXPECT_TRUE(robot.fired_faults().empty());
  SimulatedRobotParams bad = Small();
  bad.faults.stop_fraction = 1.5;
  EXPECT_THROW(SimulatedRobot(s.scene, bad, 1), std::invalid_argument);
}

}  // namespace
}  // namespace pickplace::drivers::sim
