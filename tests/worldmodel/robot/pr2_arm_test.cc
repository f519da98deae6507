#include "worldmodel/robot/pr2_arm.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>

namespace pickplace::worldmodel {
namespace {

// base_link -> r_shoulder_pan_joint origin at torso 0, hand-summed from shared PR2.md.
Eigen::Vector3d ShoulderPan(double torso) { return {-0.05, -0.188, 0.739675 + torso}; }

ArmJoints RandomJoints(std::mt19937& rng) {
  ArmJoints q{};
  const auto& joints = Pr2RightArmJoints();
  for (int i = 0; i < 7; ++i) {
    const double lo = joints[i].continuous ? -M_PI : joints[i].lower;
    const double hi = joints[i].continuous ? M_PI : joints[i].upper;
    q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

void ExpectPoseNear(const Eigen::Isometry3d& actual, const Eigen::Vector3d& p,
                    const Eigen::Matrix3d& R, double tol = 1e-12) {
  EXPECT_LT((actual.translation() - p).norm(), tol) << actual.translation().transpose();
  EXPECT_LT((actual.linear() - R).cwiseAbs().maxCoeff(), tol) << "\n" << actual.linear();
}

Eigen::Matrix3d Rot(const Eigen::Vector3d& axis, double a) {
  return Eigen::AngleAxisd(a, axis).toRotationMatrix();
}

TEST(Pr2ArmTest, ZeroConfigurationStretchesTheArmAlongX) {
  const double torso = 0.2;
  const ArmLinkPoses poses = RightArmForwardKinematics(torso, ArmJoints{});
  const Eigen::Vector3d s = ShoulderPan(torso);
  // Reach from the pan axis: 0.1 + 0.4 + 0.321 + 0.18 = 1.001 along base x.
  ExpectPoseNear(poses.X_base_tool, s + Eigen::Vector3d(1.001, 0, 0), Eigen::Matrix3d::Identity());
  EXPECT_LT((poses.X_base_link[kShoulderLiftLink].translation() - (s + Eigen::Vector3d(0.1, 0, 0)))
                .norm(),
            1e-12);
  EXPECT_LT(
      (poses.X_base_link[kElbowFlexLink].translation() - (s + Eigen::Vector3d(0.5, 0, 0))).norm(),
      1e-12);
  EXPECT_LT(
      (poses.X_base_link[kWristRollLink].translation() - (s + Eigen::Vector3d(0.821, 0, 0))).norm(),
      1e-12);
}

TEST(Pr2ArmTest, SingleJointRotationsMatchHandDerivedPoses) {
  const double torso = 0.05;
  const Eigen::Vector3d s = ShoulderPan(torso);
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(),
                        Z = Eigen::Vector3d::UnitZ();
  {  // Pan +pi/2: the whole arm swings to +y (left).
    ArmJoints q{};
    q[0] = M_PI / 2;
    ExpectPoseNear(RightArmToolPose(torso, q), s + Eigen::Vector3d(0, 1.001, 0), Rot(Z, M_PI / 2));
  }
  {  // Lift +0.5 (positive is down): 0.901 m rotated down about the lift axis 0.1 m out.
    ArmJoints q{};
    q[1] = 0.5;
    ExpectPoseNear(RightArmToolPose(torso, q),
                   s + Eigen::Vector3d(0.1 + 0.901 * std::cos(0.5), 0, -0.901 * std::sin(0.5)),
                   Rot(Y, 0.5));
  }
  {  // Elbow -pi/2: the forearm and gripper point straight up from the elbow.
    ArmJoints q{};
    q[3] = -M_PI / 2;
    ExpectPoseNear(RightArmToolPose(torso, q), s + Eigen::Vector3d(0.5, 0, 0.501),
                   Rot(Y, -M_PI / 2));
  }
  {  // Wrist flex -pi/2: only the 0.18 m tool offset points up.
    ArmJoints q{};
    q[5] = -M_PI / 2;
    ExpectPoseNear(RightArmToolPose(torso, q), s + Eigen::Vector3d(0.821, 0, 0.18),
                   Rot(Y, -M_PI / 2));
  }
  {  // Upper-arm roll +pi/2 then elbow -pi/2: the forearm's "up" is rolled to -y.
    ArmJoints q{};
    q[2] = M_PI / 2;
    q[3] = -M_PI / 2;
    ExpectPoseNear(RightArmToolPose(torso, q), s + Eigen::Vector3d(0.5, -0.501, 0),
                   Rot(X, M_PI / 2) * Rot(Y, -M_PI / 2));
  }
  {  // Roll joints alone turn the tool about its own x and do not move it.
    ArmJoints q{};
    q[4] = 0.7;
    q[6] = -0.2;
    ExpectPoseNear(RightArmToolPose(torso, q), s + Eigen::Vector3d(1.001, 0, 0), Rot(X, 0.5));
  }
}

// An independent chain built with KDL from the same published numbers.
KDL::Chain KdlRightArm(double torso) {
  KDL::Chain chain;
  using KDL::Frame;
  using KDL::Joint;
  using KDL::Segment;
  using KDL::Vector;
  chain.addSegment(Segment(Joint(Joint::None), Frame(Vector(-0.05, 0, 0.739675 + torso))));
  chain.addSegment(Segment(Joint(Joint::None), Frame(Vector(0, -0.188, 0))));
  chain.addSegment(Segment(Joint(Joint::RotZ), Frame(Vector(0.1, 0, 0))));
  chain.addSegment(Segment(Joint(Joint::RotY), Frame::Identity()));
  chain.addSegment(Segment(Joint(Joint::RotX), Frame(Vector(0.4, 0, 0))));
  chain.addSegment(Segment(Joint(Joint::RotY), Frame::Identity()));
  chain.addSegment(Segment(Joint(Joint::RotX), Frame(Vector(0.321, 0, 0))));
  chain.addSegment(Segment(Joint(Joint::RotY), Frame::Identity()));
  chain.addSegment(Segment(Joint(Joint::RotX), Frame(Vector(0.18, 0, 0))));
  return chain;
}

Eigen::Isometry3d FromKdl(const KDL::Frame& F) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = F.M(r, c);
    X.translation()(r) = F.p(r);
  }
  return X;
}

TEST(Pr2ArmTest, MatchesKdlOnRandomConfigurations) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 1000; ++trial) {
    const double torso = std::uniform_real_distribution<double>(kTorsoMin, kTorsoMax)(rng);
    const ArmJoints q = RandomJoints(rng);
    const KDL::Chain chain = KdlRightArm(torso);
    KDL::ChainFkSolverPos_recursive fk(chain);
    KDL::JntArray jq(7);
    for (int i = 0; i < 7; ++i) jq(i) = q[i];
    KDL::Frame F_tool;
    ASSERT_GE(fk.JntToCart(jq, F_tool), 0);
    const Eigen::Isometry3d X_kdl = FromKdl(F_tool);
    const Eigen::Isometry3d X_fast = RightArmToolPose(torso, q);
    const ArmLinkPoses poses = RightArmForwardKinematics(torso, q);
    EXPECT_LT((X_fast.matrix() - X_kdl.matrix()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((poses.X_base_tool.matrix() - X_kdl.matrix()).cwiseAbs().maxCoeff(), 1e-12);
    // Link frames: arm joint k is KDL segment k + 2 (after the two fixed offsets).
    const int kSegmentOfLink[kArmLinkCount] = {2, 3, 4, 5, 6, 7, 8};
    for (int link = 0; link < kArmLinkCount; ++link) {
      KDL::Frame F;
      // JntToCart up to segment n ends at that segment's tip (joint rotation, then its offset);
      // remove the offset to get the joint's (link's) frame.
      ASSERT_GE(fk.JntToCart(jq, F, kSegmentOfLink[link] + 1), 0);
      const KDL::Frame tip = chain.getSegment(kSegmentOfLink[link]).getFrameToTip();
      const KDL::Frame F_link = F * tip.Inverse();
      EXPECT_LT((poses.X_base_link[link].matrix() - FromKdl(F_link).matrix()).cwiseAbs().maxCoeff(),
                1e-12)
          << "link " << link;
    }
  }
}

TEST(Pr2ArmTest, LeftArmMirrorsTheRightArm) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 100; ++trial) {
    ArmJoints q = RandomJoints(rng);
    // Mirroring in y negates the z- and x-axis joint angles and keeps the y-axis ones.
    ArmJoints q_left = q;
    for (int i : {0, 2, 4, 6}) q_left[i] = -q[i];
    const Eigen::Isometry3d R = RightArmToolPose(0.1, q);
    const Eigen::Isometry3d L = LeftArmForwardKinematics(0.1, q_left).X_base_tool;
    const Eigen::Vector3d p = R.translation();
    EXPECT_LT((L.translation() - Eigen::Vector3d(p.x(), -p.y(), p.z())).norm(), 1e-12);
  }
}

TEST(Pr2ArmTest, ToolStaysWithinReachOfTheShoulder) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 1000; ++trial) {
    const ArmJoints q = RandomJoints(rng);
    const Eigen::Vector3d d = RightArmToolPose(0.0, q).translation() - ShoulderPan(0.0);
    EXPECT_LE(d.norm(), 1.001 + 1e-12);
  }
}

TEST(Pr2ArmTest, FingerAngleFollowsTheOpening) {
  EXPECT_DOUBLE_EQ(FingerAngleFromOpening(0.0), 0.0);
  // 0.09 m: asin(0.09 / (2 * 0.09137)) = 0.5150 rad, inside the URDF finger limit of 0.548.
  EXPECT_NEAR(FingerAngleFromOpening(0.09), std::asin(0.09 / 0.18274), 1e-12);
  EXPECT_LT(FingerAngleFromOpening(0.09), 0.548);
  EXPECT_DOUBLE_EQ(FingerAngleFromOpening(0.5), FingerAngleFromOpening(kGripperMaxOpening));
  EXPECT_DOUBLE_EQ(FingerAngleFromOpening(-0.1), 0.0);
  EXPECT_THROW(FingerAngleFromOpening(std::nan("")), std::invalid_argument);
}

TEST(Pr2ArmTest, SpheresMoveRigidlyWithTheirLinks) {
  std::mt19937 rng(5);
  const ArmJoints q0{};
  const ArmLinkPoses p0 = RightArmForwardKinematics(0.0, q0);
  const std::vector<RobotSphere> s0 = RightArmSpheres(0.0, q0);
  for (int trial = 0; trial < 200; ++trial) {
    const double torso = std::uniform_real_distribution<double>(0, 0.33)(rng);
    const ArmJoints q = RandomJoints(rng);
    const ArmLinkPoses p = RightArmForwardKinematics(torso, q);
    const std::vector<RobotSphere> s = RightArmSpheres(torso, q);
    ASSERT_EQ(s.size(), s0.size());
    for (size_t i = 0; i < s.size(); ++i) {
      ASSERT_EQ(s[i].link, s0[i].link);
      EXPECT_EQ(s[i].radius_m, s0[i].radius_m);
      // Finger spheres ride on the palm (the opening is fixed here).
      const int frame = s[i].link == kGripperFingerLink ? kWristRollLink : s[i].link;
      const Eigen::Vector3d local = p.X_base_link[frame].inverse() * s[i].centre;
      const Eigen::Vector3d local0 = p0.X_base_link[frame].inverse() * s0[i].centre;
      EXPECT_LT((local - local0).norm(), 1e-12) << "sphere " << i;
    }
  }
}

TEST(Pr2ArmTest, SpheresIncludeTheMoveItSetAtItsPublishedPlaces) {
  const ArmJoints q{};
  RobotCollisionParams params;
  params.padding_m = 0.0;
  const std::vector<RobotSphere> s = RightArmSpheres(0.0, q, params);
  const Eigen::Vector3d sh = ShoulderPan(0.0);
  auto has = [&](const Eigen::Vector3d& c, double r, int link) {
    for (const RobotSphere& x : s) {
      if (x.link == link && std::abs(x.radius_m - r) < 1e-12 && (x.centre - c).norm() < 1e-12) {
        return true;
      }
    }
    return false;
  };
  // At zero joints every link frame is axis-aligned: local offsets add to the joint origins.
  EXPECT_TRUE(has(sh + Eigen::Vector3d(0.09, 0, 0), 0.18, kShoulderPanLink));
  EXPECT_TRUE(has(sh + Eigen::Vector3d(0.1 + 0.3275, 0, 0), 0.08, kUpperArmRollLink));
  EXPECT_TRUE(has(sh + Eigen::Vector3d(0.5 + 0.13, 0, 0.005), 0.075, kForearmRollLink));
  EXPECT_TRUE(has(sh + Eigen::Vector3d(0.5 + 0.265, -0.0275, 0), 0.05, kForearmRollLink));
  EXPECT_TRUE(has(sh + Eigen::Vector3d(0.821 + 0.0725, 0.0175, 0), 0.04, kWristRollLink));
  // Fully open (0.09): finger joint at (0.07691, +-0.01) rotated by asin(0.09 / 0.18274).
  const double a = std::asin(0.09 / 0.18274);
  const Eigen::Vector3d finger = sh + Eigen::Vector3d(0.821 + 0.07691, 0.01, 0);
  EXPECT_TRUE(has(finger + Rot(Eigen::Vector3d::UnitZ(), a) * Eigen::Vector3d(0.03, 0.025, 0), 0.04,
                  kGripperFingerLink));
  const Eigen::Vector3d r_finger = sh + Eigen::Vector3d(0.821 + 0.07691, -0.01, 0);
  EXPECT_TRUE(has(r_finger + Rot(Eigen::Vector3d::UnitZ(), -a) * Eigen::Vector3d(0.03, -0.025, 0),
                  0.04, kGripperFingerLink));
  // Fingertip: tip joint (0.09137, 0.00495) out along the rotated finger; the tip stays parallel.
  const Eigen::Vector3d tip =
      finger + Rot(Eigen::Vector3d::UnitZ(), a) * Eigen::Vector3d(0.09137, 0.00495, 0);
  EXPECT_TRUE(has(tip + Eigen::Vector3d(0.015, -0.005, 0), 0.03, kGripperFingerLink));
}

TEST(Pr2ArmTest, PaddingGrowsRadiiAndBoxesOnly) {
  RobotCollisionParams thin, fat;
  thin.padding_m = 0.0;
  fat.padding_m = 0.03;
  const ArmJoints q = kRightArmUntucked;
  const auto a = RightArmSpheres(0.1, q, thin);
  const auto b = RightArmSpheres(0.1, q, fat);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(b[i].radius_m - a[i].radius_m, 0.03, 1e-15);
    EXPECT_LT((b[i].centre - a[i].centre).norm(), 1e-15);
  }
  const auto ba = RobotBodyBoxes(0.1, thin);
  const auto bb = RobotBodyBoxes(0.1, fat);
  ASSERT_EQ(ba.size(), bb.size());
  for (size_t i = 0; i < ba.size(); ++i) {
    EXPECT_LT((bb[i].half_extents() - ba[i].half_extents() - Eigen::Vector3d::Constant(0.03))
                  .cwiseAbs()
                  .maxCoeff(),
              1e-15);
    EXPECT_LT((bb[i].center() - ba[i].center()).norm(), 1e-15);
  }
}

// Points on the surface of a tube of radius rho around [a, b] (the surface of a convex tube is
// covered when its interior is, as the spheres are convex and the axis is covered too).
std::vector<Eigen::Vector3d> TubeSamples(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                         double rho) {
  std::vector<Eigen::Vector3d> out;
  const Eigen::Vector3d axis = (b - a).normalized();
  const Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.cross(u);
  for (int i = 0; i <= 40; ++i) {
    const Eigen::Vector3d c = a + (b - a) * (i / 40.0);
    out.push_back(c);
    for (int k = 0; k < 16; ++k) {
      const double phi = 2 * M_PI * k / 16;
      out.push_back(c + rho * (std::cos(phi) * u + std::sin(phi) * v));
    }
  }
  return out;
}

bool Covered(const Eigen::Vector3d& p, const std::vector<RobotSphere>& spheres) {
  for (const RobotSphere& s : spheres) {
    if ((p - s.centre).norm() <= s.radius_m) return true;
  }
  return false;
}

TEST(Pr2ArmTest, UnpaddedSpheresCoverTheLinkTubes) {
  // Nominal link cross-sections (see pr2_arm.cc): upper arm 0.06, forearm 0.04, wrist/palm 0.03,
  // fingers 0.01. Checked without padding so the padding is pure margin.
  std::mt19937 rng(21);
  RobotCollisionParams params;
  params.padding_m = 0.0;
  int uncovered = 0, samples = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const ArmJoints q = RandomJoints(rng);
    params.gripper_opening_m = std::uniform_real_distribution<double>(0, 0.09)(rng);
    const ArmLinkPoses p = RightArmForwardKinematics(0.1, q);
    const std::vector<RobotSphere> spheres = RightArmSpheres(0.1, q, params);
    const Eigen::Vector3d lift = p.X_base_link[kShoulderLiftLink].translation();
    const Eigen::Vector3d elbow = p.X_base_link[kElbowFlexLink].translation();
    const Eigen::Vector3d wrist = p.X_base_link[kWristFlexLink].translation();
    const Eigen::Isometry3d& palm = p.X_base_link[kWristRollLink];
    std::vector<std::pair<std::pair<Eigen::Vector3d, Eigen::Vector3d>, double>> tubes = {
        {{lift, elbow}, 0.06},
        {{elbow, wrist}, 0.04},
        {{wrist, palm * Eigen::Vector3d(0.11, 0, 0)}, 0.03}};
    // Fingers: joint -> tip joint, tip joint -> 0.04 m further along the (parallel) tip.
    const double angle = FingerAngleFromOpening(params.gripper_opening_m);
    for (const double side : {1.0, -1.0}) {
      const Eigen::Vector3d j = palm * Eigen::Vector3d(0.07691, side * 0.01, 0);
      const Eigen::Vector3d t = j + palm.linear() * Rot(Eigen::Vector3d::UnitZ(), side * angle) *
                                        Eigen::Vector3d(0.09137, side * 0.00495, 0);
      tubes.push_back({{j, t}, 0.01});
      tubes.push_back({{t, t + palm.linear() * Eigen::Vector3d(0.04, 0, 0)}, 0.01});
    }
    for (const auto& tube : tubes) {
      for (const Eigen::Vector3d& x :
           TubeSamples(tube.first.first, tube.first.second, tube.second)) {
        ++samples;
        if (!Covered(x, spheres)) ++uncovered;
      }
    }
  }
  EXPECT_EQ(uncovered, 0) << "of " << samples;
}

TEST(Pr2ArmTest, ClosedGripperCoversTheFingertipsAndToolFrame) {
  // Closed, the fingertips meet around the tool frame. (Between the palm and the tips the closed
  // fingers bow outwards and leave the centre line empty: nothing to cover there.)
  RobotCollisionParams params;
  params.padding_m = 0.0;
  params.gripper_opening_m = 0.0;
  const ArmJoints q = kRightArmUntucked;
  const ArmLinkPoses p = RightArmForwardKinematics(0.0, q);
  const auto spheres = RightArmSpheres(0.0, q, params);
  const Eigen::Isometry3d& palm = p.X_base_link[kWristRollLink];
  for (const Eigen::Vector3d& x :
       TubeSamples(palm * Eigen::Vector3d(0.165, 0, 0), palm * Eigen::Vector3d(0.2, 0, 0), 0.01)) {
    EXPECT_TRUE(Covered(x, spheres)) << (palm.inverse() * x).transpose();
  }
  EXPECT_TRUE(Covered(p.X_base_tool.translation(), spheres));
}

bool SphereOverlapsBox(const RobotSphere& s, const OrientedBox& box) {
  return box.SignedDistance(s.centre) < s.radius_m;
}

TEST(Pr2ArmTest, ShoulderPanSphereNeverTouchesTheBody) {
  // The pan link is mounted on the torso: the body boxes stay out of its sphere's sweep, so a
  // checker may test every arm sphere against every box (default padding).
  for (double torso = 0.0; torso <= 0.33; torso += 0.033) {
    const auto boxes = RobotBodyBoxes(torso);
    for (double pan = -2.2854; pan <= 0.7146; pan += 0.01) {
      ArmJoints q{};
      q[0] = pan;
      for (const RobotSphere& s : RightArmSpheres(torso, q)) {
        if (s.link != kShoulderPanLink) continue;
        for (size_t b = 0; b < boxes.size(); ++b) {
          EXPECT_FALSE(SphereOverlapsBox(s, boxes[b]))
              << "torso " << torso << " pan " << pan << " box " << b;
        }
      }
    }
  }
}

TEST(Pr2ArmTest, StandardSideConfigurationsAreFreeOfTheBody) {
  // The arm stretched forward, out to the side, raised, and pr2_tuck_arms' "untucked" pose: none
  // may touch the padded body. The untucked pose is checked against all but the tucked left hand:
  // that hand lies across the front of the base to y = -0.34 and the untucked right elbow passes
  // 0.146 m from its fingertips, 1 mm more than the two unpadded MoveIt spheres' radii, so any
  // padding makes them touch.
  struct Config {
    ArmJoints q;
    bool skip_left_hand;
  };
  const std::vector<Config> configs = {
      {kRightArmUntucked, true},
      {ArmJoints{}, false},
      {ArmJoints{-1.0, 0.0, 0.0, -0.5, 0.0, -0.5, 0.0}, false},
      {ArmJoints{-0.6, 0.5, 0.0, -1.0, 0.0, -0.5, 0.0}, false},
      {ArmJoints{-0.5, -0.4, -1.0, -1.0, 0.0, -1.0, 0.0}, false},
      {ArmJoints{-1.5, 0.3, 0.0, -0.2, 0.0, -0.2, 0.0}, false},
  };
  for (double torso : {0.0, 0.15, 0.3}) {
    const auto boxes = RobotBodyBoxes(torso);
    ASSERT_EQ(boxes.size(), static_cast<size_t>(kBodyBoxCount));
    for (size_t c = 0; c < configs.size(); ++c) {
      for (const RobotSphere& s : RightArmSpheres(torso, configs[c].q)) {
        for (int b = 0; b < kBodyBoxCount; ++b) {
          if (configs[c].skip_left_hand && b == kLeftGripperBox) continue;
          EXPECT_FALSE(SphereOverlapsBox(s, boxes[b]))
              << "torso " << torso << " config " << c << " link " << s.link << " box " << b;
        }
      }
    }
  }
}

TEST(Pr2ArmTest, ArmReachingIntoTheBodyCollides) {
  auto hits = [](double torso, const ArmJoints& q, int box) {
    const auto boxes = RobotBodyBoxes(torso);
    for (const RobotSphere& s : RightArmSpheres(torso, q)) {
      if (SphereOverlapsBox(s, boxes[box])) return true;
    }
    return false;
  };
  // Lift 1.3963 (80 deg down), elbow straight: the tool ends ~0.9 m below the shoulder, inside
  // the base at torso 0 (shoulder at 0.74, base top at 0.23).
  EXPECT_TRUE(hits(0.0, ArmJoints{0.0, 1.3963, 0.0, 0.0, 0.0, 0.0, 0.0}, kBaseBox));
  // Arm down in front, folded: reaches the tucked left forearm lying across the front.
  EXPECT_TRUE(hits(0.0, ArmJoints{0.0, 1.2, 0.0, -0.3, 0.0, -0.3, 0.0}, kLeftForearmBox));
  // Raised (lift -0.52) and panned inward, elbow folded up and back: the hand meets the head.
  EXPECT_TRUE(hits(0.0, ArmJoints{0.5, -0.5236, 0.0, -1.6, 0.0, 0.0, 0.0}, kHeadBox));
}

TEST(Pr2ArmTest, BodyBoxesCoverTheTorsoColumnAtEveryHeight) {
  for (double torso = 0.0; torso <= 0.33; torso += 0.03) {
    const auto boxes = RobotBodyBoxes(torso);
    const double shoulder_z = 0.739675 + torso;
    // Points of the spine behind the shoulders, from just above the base to below the shoulders.
    for (double z = 0.25; z < shoulder_z - 0.22; z += 0.02) {
      EXPECT_TRUE(boxes[kTorsoColumnBox].Contains({-0.2, 0.0, z})) << torso << " " << z;
    }
    // The head's centre (0.1 m above the pan joint) is in the head box.
    EXPECT_TRUE(boxes[kHeadBox].Contains({-0.05 - 0.01707, 0.0, shoulder_z + 0.38145 + 0.1}));
  }
}

TEST(Pr2ArmTest, BodyBoxesMatchThePublishedBaseAndFollowTheTorso) {
  RobotCollisionParams params;
  params.padding_m = 0.0;
  const auto low = RobotBodyBoxes(0.0, params);
  const auto high = RobotBodyBoxes(0.3, params);
  ASSERT_EQ(low.size(), high.size());
  // The base is box 0: 0.65 x 0.65, floor (-0.051) to base top (0.23).
  EXPECT_LT((low[kBaseBox].size() - Eigen::Vector3d(0.65, 0.65, 0.281)).norm(), 1e-12);
  EXPECT_NEAR(low[0].center().z() - low[0].half_extents().z(), -0.051, 1e-12);
  EXPECT_NEAR(low[0].center().z() + low[0].half_extents().z(), 0.23, 1e-12);
  // Base and base laser stay put; the head moves up with the torso.
  EXPECT_LT((low[kBaseBox].center() - high[0].center()).norm(), 1e-12);
  bool head_moved = false;
  for (size_t i = 2; i < low.size(); ++i) {
    const double dz = high[i].Corners()[7].z() - low[i].Corners()[7].z();
    if (std::abs(dz - 0.3) < 1e-9) head_moved = true;
  }
  EXPECT_TRUE(head_moved);
  // The torso column's top is 0.21 m below the shoulders and it reaches down to the base top.
  const OrientedBox& column = low[kTorsoColumnBox];
  EXPECT_NEAR(column.center().z() + column.half_extents().z(), 0.739675 - 0.21, 1e-12);
  EXPECT_NEAR(column.center().z() - column.half_extents().z(), 0.23, 1e-12);
}

TEST(Pr2ArmTest, TuckedLeftArmSpheresLieInsideItsBoxes) {
  // The left arm's own sphere model (mirrored) below the shoulder region must be inside the body
  // boxes: sample each sphere's surface and test containment in the union.
  RobotCollisionParams params;
  params.padding_m = 0.0;
  const auto boxes = RobotBodyBoxes(0.1, params);
  // Build the left arm's spheres by mirroring the right arm at the mirrored configuration.
  ArmJoints q_mirror = kLeftArmTucked;
  for (int i : {0, 2, 4, 6}) q_mirror[i] = -q_mirror[i];
  params.gripper_opening_m = 0.0;
  int outside = 0, total = 0;
  const double shoulder_z = 0.739675 + 0.1;
  for (const RobotSphere& s : RightArmSpheres(0.1, q_mirror, params)) {
    if (s.link == kShoulderPanLink) continue;
    const Eigen::Vector3d c(s.centre.x(), -s.centre.y(), s.centre.z());
    for (int i = 0; i < 200; ++i) {
      // Fibonacci sphere directions.
      const double z = 1 - 2 * (i + 0.5) / 200, r = std::sqrt(1 - z * z), phi = i * 2.39996323;
      const Eigen::Vector3d p =
          c + s.radius_m * Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z);
      if (p.z() > shoulder_z - 0.15) continue;  // the shoulder region (see pr2_arm.cc)
      ++total;
      bool in = false;
      for (const OrientedBox& b : boxes) in = in || b.Contains(p, 1e-9);
      if (!in) ++outside;
    }
  }
  EXPECT_GT(total, 1000);
  EXPECT_EQ(outside, 0) << "of " << total;
}

TEST(Pr2ArmTest, BadInputThrows) {
  ArmJoints q{};
  q[3] = std::nan("");
  EXPECT_THROW(RightArmSpheres(0.0, q), std::invalid_argument);
  EXPECT_THROW(RightArmSpheres(std::nan(""), ArmJoints{}), std::invalid_argument);
  RobotCollisionParams params;
  params.padding_m = -0.01;
  EXPECT_THROW(RightArmSpheres(0.0, ArmJoints{}, params), std::invalid_argument);
  EXPECT_THROW(RobotBodyBoxes(0.0, params), std::invalid_argument);
  EXPECT_THROW(RobotBodyBoxes(INFINITY), std::invalid_argument);
}

}  // namespace
}  // namespace pickplace::worldmodel
