#include "planning/motion/ik.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "worldmodel/robot/pr2_model.h"

namespace pickplace::planning::motion {
namespace {

using worldmodel::ArmJoints;
using worldmodel::Pr2RightArmJoints;
using worldmodel::RightArmToolPose;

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

ArmJoints MidLimits() {
  ArmJoints q{};
  const auto& joints = Pr2RightArmJoints();
  for (int i = 0; i < 7; ++i)
    q[i] = joints[i].continuous ? 0.0 : 0.5 * (joints[i].lower + joints[i].upper);
  return q;
}

double Wrapped(double a) { return std::remainder(a, 2 * M_PI); }

// Largest joint difference, continuous joints by their wrapped difference.
double MaxJointDifference(const ArmJoints& a, const ArmJoints& b) {
  double d = 0;
  const auto& joints = Pr2RightArmJoints();
  for (int i = 0; i < 7; ++i) {
    const double di = joints[i].continuous ? Wrapped(a[i] - b[i]) : a[i] - b[i];
    d = std::max(d, std::abs(di));
  }
  return d;
}

double JointDistance(const ArmJoints& a, const ArmJoints& b) {
  double d2 = 0;
  const auto& joints = Pr2RightArmJoints();
  for (int i = 0; i < 7; ++i) {
    const double di = joints[i].continuous ? Wrapped(a[i] - b[i]) : a[i] - b[i];
    d2 += di * di;
  }
  return std::sqrt(d2);
}

// Position (m) and rotation (rad) error between two poses, computed independently of ik.cc.
std::pair<double, double> PoseError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const double dp = (a.translation() - b.translation()).norm();
  const double dr = Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
  return {dp, dr};
}

void ExpectWithinLimits(const ArmJoints& q, double margin = 0.0) {
  const auto& joints = Pr2RightArmJoints();
  for (int i = 0; i < 7; ++i) {
    if (joints[i].continuous) {
      EXPECT_GT(q[i], -M_PI - 1e-12);
      EXPECT_LE(q[i], M_PI + 1e-12);
    } else {
      EXPECT_GE(q[i], joints[i].lower + margin - 1e-9) << joints[i].name;
      EXPECT_LE(q[i], joints[i].upper - margin + 1e-9) << joints[i].name;
    }
  }
}

TEST(RightArmIkTest, RoundTripsOnTenThousandRandomConfigurations) {
  const RightArmIk ik;
  std::mt19937 rng(2024);
  const int kTrials = 10000;
  int solved = 0, nearest_back = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const double torso = std::uniform_real_distribution<double>(0.0, 0.33)(rng);
    const ArmJoints q = RandomJoints(rng);
    const Eigen::Isometry3d X = RightArmToolPose(torso, q);
    const std::vector<ArmJoints> all = ik.Solve(torso, X);
    if (!all.empty()) ++solved;
    for (const ArmJoints& s : all) {
      const auto [dp, dr] = PoseError(RightArmToolPose(torso, s), X);
      ASSERT_LT(dp, 1e-6) << "trial " << trial;
      ASSERT_LT(dr, 1e-5) << "trial " << trial;
      ExpectWithinLimits(s);
    }
    // Seeded with the original configuration, the nearest solution is the original.
    const std::optional<ArmJoints> back = ik.SolveNearest(torso, X, q);
    ASSERT_TRUE(back.has_value()) << "trial " << trial;
    if (MaxJointDifference(*back, q) < 1e-6) ++nearest_back;
  }
  const double rate = static_cast<double>(solved) / kTrials;
  std::printf("[ ik ] Solve found the pose of %d / %d random configurations (%.2f %%)\n", solved,
              kTrials, 100.0 * rate);
  EXPECT_GE(rate, 0.995);
  EXPECT_EQ(nearest_back, kTrials);
}

TEST(RightArmIkTest, SolutionsAreDistinctAndContinuousJointsWrapped) {
  const RightArmIk ik;
  std::mt19937 rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    const ArmJoints q = RandomJoints(rng);
    const auto all = ik.Solve(0.1, RightArmToolPose(0.1, q));
    for (size_t i = 0; i < all.size(); ++i) {
      for (size_t j = i + 1; j < all.size(); ++j) {
        EXPECT_GT(MaxJointDifference(all[i], all[j]), 1e-9);
      }
    }
  }
}

TEST(RightArmIkTest, NearestFromAGridSeedIsTheNearestOfAllSolutions) {
  // With the seed's upper-arm roll on Solve's grid, the outward walk visits the same free-joint
  // values, so its answer must be at least as near the seed as every solution Solve returns
  // (brute force over Solve's set).
  const RightArmIk ik;
  const auto& roll = Pr2RightArmJoints()[2];
  const double step = (roll.upper - roll.lower) / (ik.params().free_joint_samples - 1);
  std::mt19937 rng(17);
  int compared = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const ArmJoints q = RandomJoints(rng);
    const Eigen::Isometry3d X = RightArmToolPose(0.2, q);
    ArmJoints seed = RandomJoints(rng);
    seed[2] = roll.lower + step * std::uniform_int_distribution<int>(0, 63)(rng);
    const auto all = ik.Solve(0.2, X);
    const auto nearest = ik.SolveNearest(0.2, X, seed);
    ASSERT_EQ(all.empty(), !nearest.has_value());
    if (all.empty()) continue;
    double best = 1e9;
    for (const ArmJoints& s : all) best = std::min(best, JointDistance(s, seed));
    EXPECT_LE(JointDistance(*nearest, seed), best + 1e-9) << "trial " << trial;
    const auto [dp, dr] = PoseError(RightArmToolPose(0.2, *nearest), X);
    EXPECT_LT(dp, 1e-6);
    EXPECT_LT(dr, 1e-5);
    ++compared;
  }
  EXPECT_GT(compared, 490);
}

TEST(RightArmIkTest, MidLimitSeedSolvesNearlyEveryReachablePose) {
  const RightArmIk ik;
  std::mt19937 rng(99);
  int solved = 0;
  const int kTrials = 2000;
  for (int trial = 0; trial < kTrials; ++trial) {
    const ArmJoints q = RandomJoints(rng);
    const Eigen::Isometry3d X = RightArmToolPose(0.0, q);
    const auto s = ik.SolveNearest(0.0, X, MidLimits());
    if (!s) continue;
    ++solved;
    ExpectWithinLimits(*s);
    const auto [dp, dr] = PoseError(RightArmToolPose(0.0, *s), X);
    EXPECT_LT(dp, 1e-6);
    EXPECT_LT(dr, 1e-5);
  }
  EXPECT_GE(solved, 0.995 * kTrials);
}

TEST(RightArmIkTest, SeededSolutionsFollowAStraightLineSmoothly) {
  // Consecutive waypoints 1 mm apart along base x, each seeded with the previous solution: the
  // upper-arm roll stays at the seed's value and no joint jumps.
  const RightArmIk ik;
  ArmJoints q = worldmodel::kRightArmUntucked;
  q[1] = 0.3;
  q[3] = -1.2;
  Eigen::Isometry3d X = RightArmToolPose(0.1, q);
  for (int i = 0; i < 100; ++i) {
    X.translation().x() += 0.001;
    const auto next = ik.SolveNearest(0.1, X, q);
    ASSERT_TRUE(next.has_value()) << "step " << i;
    EXPECT_EQ((*next)[2], q[2]);
    EXPECT_LT(MaxJointDifference(*next, q), 0.02) << "step " << i;
    q = *next;
  }
}

TEST(RightArmIkTest, LimitMarginKeepsSolutionsInside) {
  IkParams params;
  params.limit_margin_rad = 0.1;
  const RightArmIk ik(params);
  std::mt19937 rng(8);
  int found = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const ArmJoints q = RandomJoints(rng);
    for (const ArmJoints& s : ik.Solve(0.0, RightArmToolPose(0.0, q))) {
      ExpectWithinLimits(s, 0.1);
      ++found;
    }
  }
  EXPECT_GT(found, 1000);
}

TEST(RightArmIkTest, WristAndElbowSingularitiesAreSolved) {
  const RightArmIk ik;
  // Wrist straight (q5 = 0: forearm and wrist roll align) and elbow straight (q3 = 0), each at
  // its upper limit; the pose must still be found and reproduced.
  for (const ArmJoints& q : {ArmJoints{-0.5, 0.2, -1.0, -1.0, 0.3, 0.0, 0.4},
                             ArmJoints{-0.5, 0.2, -1.0, -1e-10, 0.3, -0.7, 0.4},
                             ArmJoints{-0.5, 0.2, -1.0, -0.8, 0.3, -1e-10, 0.4}}) {
    const Eigen::Isometry3d X = RightArmToolPose(0.0, q);
    const auto s = ik.SolveNearest(0.0, X, q);
    ASSERT_TRUE(s.has_value());
    const auto [dp, dr] = PoseError(RightArmToolPose(0.0, *s), X);
    EXPECT_LT(dp, 1e-6);
    EXPECT_LT(dr, 1e-5);
    EXPECT_FALSE(ik.Solve(0.0, X).empty());
  }
}

TEST(RightArmIkTest, UnreachablePosesGiveNothing) {
  const RightArmIk ik;
  // 2 m in front of the shoulder, far beyond the 1.001 m reach.
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(2.0, -0.188, 0.8);
  EXPECT_TRUE(ik.Solve(0.0, X).empty());
  EXPECT_FALSE(ik.SolveNearest(0.0, X, MidLimits()).has_value());
  X = RightArmToolPose(0.0, ArmJoints{});
  X.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_TRUE(ik.Solve(0.0, X).empty());
}

TEST(RightArmIkTest, BadInputThrows) {
  const RightArmIk ik;
  Eigen::Isometry3d X = RightArmToolPose(0.0, MidLimits());
  Eigen::Isometry3d nan_pose = X;
  nan_pose.translation().x() = std::nan("");
  EXPECT_THROW(ik.Solve(0.0, nan_pose), std::invalid_argument);
  EXPECT_THROW(ik.SolveNearest(0.0, nan_pose, MidLimits()), std::invalid_argument);
  Eigen::Isometry3d scaled = X;
  scaled.linear() *= 1.1;
  EXPECT_THROW(ik.Solve(0.0, scaled), std::invalid_argument);
  Eigen::Isometry3d mirrored = X;
  mirrored.linear().col(0) *= -1.0;
  EXPECT_THROW(ik.Solve(0.0, mirrored), std::invalid_argument);
  EXPECT_THROW(ik.Solve(std::nan(""), X), std::invalid_argument);
  ArmJoints bad_seed = MidLimits();
  bad_seed[4] = INFINITY;
  EXPECT_THROW(ik.SolveNearest(0.0, X, bad_seed), std::invalid_argument);
  IkParams params;
  params.free_joint_samples = 1;
  EXPECT_THROW(RightArmIk{params}, std::invalid_argument);
  params = IkParams{};
  params.position_tolerance_m = 0.0;
  EXPECT_THROW(RightArmIk{params}, std::invalid_argument);
  params = IkParams{};
  params.limit_margin_rad = 3.0;
  EXPECT_THROW(RightArmIk{params}, std::invalid_argument);
}

}  // namespace
}  // namespace pickplace::planning::motion
