// ik_bench: the PR2 right arm's analytic IK (planning/motion/ik.h) side by side with KDL's
// joint-limited Newton-Raphson solver on the same poses (issue 4, "IK").
//
// Poses: forward kinematics of seeded random joint vectors within the limits (continuous joints in
// [-pi, pi]) and a random torso height, so every pose is reachable. Each solver is timed per query
// with a steady clock; times are over all queries, failed ones included. A query succeeds when the
// solver reports a solution whose forward kinematics (ours, checked against KDL in
// tests/worldmodel) is within 1e-5 m and 1e-4 rad of the pose and whose joints are within limits.
//
//   ik_bench [poses=10000] [seed=1]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>

#include "planning/motion/ik.h"
#include "worldmodel/robot/pr2_arm.h"
#include "worldmodel/robot/pr2_model.h"

namespace {

using pickplace::planning::motion::RightArmIk;
using pickplace::worldmodel::ArmJoints;
using pickplace::worldmodel::Pr2RightArmJoints;
using pickplace::worldmodel::RightArmToolPose;
using Clock = std::chrono::steady_clock;

constexpr double kPositionTolerance = 1e-5;
constexpr double kOrientationTolerance = 1e-4;
constexpr double kRestartBudgetS = 5e-3;

// The chain from torso_lift_link's pan-joint origin (the torso only translates, so poses are
// passed to KDL relative to the shoulder).
KDL::Chain KdlArm() {
  using KDL::Frame;
  using KDL::Joint;
  using KDL::Segment;
  using KDL::Vector;
  KDL::Chain chain;
  chain.addSegment(Segment(Joint(Joint::RotZ), Frame(Vector(0.1, 0, 0))));
  chain.addSegment(Segment(Joint(Joint::RotY), Frame::Identity()));
  chain.addSegment(Segment(Joint(Joint::RotX), Frame(Vector(0.4, 0, 0))));
  chain.addSegment(Segment(Joint(Joint::RotY), Frame::Identity()));
  chain.addSegment(Segment(Joint(Joint::RotX), Frame(Vector(0.321, 0, 0))));
  chain.addSegment(Segment(Joint(Joint::RotY), Frame::Identity()));
  chain.addSegment(Segment(Joint(Joint::RotX), Frame(Vector(0.18, 0, 0))));
  return chain;
}

double Lower(int i) {
  const auto& j = Pr2RightArmJoints()[i];
  return j.continuous ? -M_PI : j.lower;
}
double Upper(int i) {
  const auto& j = Pr2RightArmJoints()[i];
  return j.continuous ? M_PI : j.upper;
}

ArmJoints RandomJoints(std::mt19937& rng) {
  ArmJoints q{};
  for (int i = 0; i < 7; ++i)
    q[i] = std::uniform_real_distribution<double>(Lower(i), Upper(i))(rng);
  return q;
}

Eigen::Vector3d ShoulderInBase(double torso) {
  return pickplace::worldmodel::TorsoLiftPose(torso).translation() +
         Eigen::Vector3d(0, pickplace::worldmodel::kRightShoulderY, 0);
}

bool Accept(double torso, const ArmJoints& q, const Eigen::Isometry3d& X) {
  for (int i = 0; i < 7; ++i) {
    if (!pickplace::worldmodel::WithinLimits(Pr2RightArmJoints()[i], q[i], 1e-9)) return false;
  }
  const Eigen::Isometry3d Y = RightArmToolPose(torso, q);
  if ((Y.translation() - X.translation()).norm() > kPositionTolerance) return false;
  return Eigen::AngleAxisd(Y.linear().transpose() * X.linear()).angle() <= kOrientationTolerance;
}

struct Row {
  std::string name;
  int success = 0;
  std::vector<double> us;
};

void Print(const Row& r, int n) {
  std::vector<double> t = r.us;
  std::sort(t.begin(), t.end());
  const auto pct = [&](double p) { return t[std::min(t.size() - 1, size_t(p * t.size()))]; };
  std::printf("%-44s %8.2f %% %11.1f %11.1f %11.1f\n", r.name.c_str(), 100.0 * r.success / n,
              pct(0.5), pct(0.95), t.back());
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 10000;
  const unsigned seed = argc > 2 ? static_cast<unsigned>(std::atoi(argv[2])) : 1u;
  if (n <= 0) {
    std::fprintf(stderr, "ik_bench: the number of poses must be positive\n");
    return 2;
  }
  std::mt19937 rng(seed);
  std::vector<double> torsos(n);
  std::vector<Eigen::Isometry3d> poses(n);
  for (int k = 0; k < n; ++k) {
    torsos[k] = std::uniform_real_distribution<double>(0.0, 0.33)(rng);
    poses[k] = RightArmToolPose(torsos[k], RandomJoints(rng));
  }
  ArmJoints mid{};
  for (int i = 0; i < 7; ++i) mid[i] = 0.5 * (Lower(i) + Upper(i));

  // Forward kinematics speed (the IK and the collision checker call it constantly).
  {
    std::vector<ArmJoints> qs(1000);
    for (auto& q : qs) q = RandomJoints(rng);
    double sink = 0;
    const int reps = 2000;
    const auto t0 = Clock::now();
    for (int r = 0; r < reps; ++r) {
      for (const auto& q : qs) sink += RightArmToolPose(0.1, q).translation().x();
    }
    const double ns = std::chrono::duration<double, std::nano>(Clock::now() - t0).count() /
                      (reps * double(qs.size()));
    const KDL::Chain chain = KdlArm();
    KDL::ChainFkSolverPos_recursive fk(chain);
    KDL::JntArray jq(7);
    KDL::Frame F;
    const auto t1 = Clock::now();
    for (int r = 0; r < reps / 10; ++r) {
      for (const auto& q : qs) {
        for (int i = 0; i < 7; ++i) jq(i) = q[i];
        fk.JntToCart(jq, F);
        sink += F.p.x();
      }
    }
    const double ns_kdl = std::chrono::duration<double, std::nano>(Clock::now() - t1).count() /
                          (reps / 10 * double(qs.size()));
    std::printf(
        "forward kinematics (tool pose): ours %.0f ns, KDL ChainFkSolverPos_recursive %.0f "
        "ns   (checksum %.3f)\n\n",
        ns, ns_kdl, sink);
  }

  const RightArmIk ik;
  Row nearest{"ours SolveNearest (mid-limit seed)", 0, {}},
      all{"ours Solve (all solutions)", 0, {}};
  double solutions = 0;
  for (int k = 0; k < n; ++k) {
    auto t0 = Clock::now();
    const auto s = ik.SolveNearest(torsos[k], poses[k], mid);
    auto t1 = Clock::now();
    nearest.us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    if (s && Accept(torsos[k], *s, poses[k])) ++nearest.success;
    t0 = Clock::now();
    const auto v = ik.Solve(torsos[k], poses[k]);
    t1 = Clock::now();
    all.us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    bool ok = !v.empty();
    for (const auto& q : v) ok = ok && Accept(torsos[k], q, poses[k]);
    if (ok) ++all.success;
    solutions += v.size();
  }

  const KDL::Chain chain = KdlArm();
  KDL::JntArray q_min(7), q_max(7);
  for (int i = 0; i < 7; ++i) {
    q_min(i) = Lower(i);
    q_max(i) = Upper(i);
  }
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainIkSolverVel_pinv ik_vel(chain);
  KDL::ChainIkSolverPos_NR_JL kdl(chain, q_min, q_max, fk, ik_vel, 100, 1e-6);
  Row kdl_mid{"KDL NR_JL (mid-limit seed)", 0, {}},
      kdl_restart{"KDL NR_JL + random restarts (<= 5 ms)", 0, {}};
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d p = poses[k].translation() - ShoulderInBase(torsos[k]);
    const Eigen::Matrix3d& R = poses[k].linear();
    const KDL::Frame target(KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2),
                                          R(2, 0), R(2, 1), R(2, 2)),
                            KDL::Vector(p.x(), p.y(), p.z()));
    KDL::JntArray init(7), out(7);
    for (int i = 0; i < 7; ++i) init(i) = mid[i];
    auto solved = [&](const KDL::JntArray& qk) {
      ArmJoints q;
      for (int i = 0; i < 7; ++i) q[i] = qk(i);
      return Accept(torsos[k], q, poses[k]);
    };
    const auto t0 = Clock::now();
    bool ok = kdl.CartToJnt(init, target, out) >= 0 && solved(out);
    const double first_us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    kdl_mid.us.push_back(first_us);
    if (ok) ++kdl_mid.success;
    // Restarts from random seeds within the limits until solved or the budget is spent.
    while (!ok && std::chrono::duration<double>(Clock::now() - t0).count() < kRestartBudgetS) {
      for (int i = 0; i < 7; ++i) init(i) = Lower(i) + unit(rng) * (Upper(i) - Lower(i));
      ok = kdl.CartToJnt(init, target, out) >= 0 && solved(out);
    }
    kdl_restart.us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    if (ok) ++kdl_restart.success;
  }

  std::printf(
      "%d random reachable poses (seed %u), torso 0 ... 0.33 m; times per query, all "
      "queries\n",
      n, seed);
  std::printf("%-44s %10s %11s %11s %11s\n", "solver", "success", "median us", "p95 us", "max us");
  Print(nearest, n);
  Print(all, n);
  Print(kdl_mid, n);
  Print(kdl_restart, n);
  std::printf("\nours Solve: %.1f solutions per pose on average (64 free-joint samples)\n",
              solutions / n);
  std::vector<double> t = nearest.us;
  std::sort(t.begin(), t.end());
  const double rate = 100.0 * nearest.success / n, median = t[t.size() / 2];
  std::printf(
      "targets (SolveNearest): success >= 99.5 %% -> %.2f %% %s; median <= 50 us -> %.1f us "
      "%s\n",
      rate, rate >= 99.5 ? "MET" : "MISSED", median, median <= 50.0 ? "MET" : "MISSED");
  return 0;
}
