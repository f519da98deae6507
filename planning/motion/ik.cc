#include "planning/motion/ik.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "worldmodel/pose.h"
#include "worldmodel/robot/pr2_model.h"

namespace pickplace::planning::motion {
namespace {

using worldmodel::ArmJoints;

constexpr double kA = worldmodel::kShoulderLiftX;    // pan axis -> lift axis
constexpr double kL1 = worldmodel::kUpperArmLength;  // lift/roll point -> elbow
constexpr double kL2 = worldmodel::kForearmLength;   // elbow -> wrist centre
constexpr double kTool = worldmodel::kToolOffsetX;   // wrist centre -> tool frame
constexpr int kFreeJoint = 2;                        // r_upper_arm_roll_joint

double WrapToPi(double a) {
  // (-pi, pi]
  a = std::remainder(a, 2.0 * M_PI);
  return a <= -M_PI ? a + 2.0 * M_PI : a;
}

// The target expressed in the shoulder frame S: the r_shoulder_pan_joint frame at zero pan
// (torso_lift_link translated to the pan axis), where the chain reads
//   Rz(q0) T(A) Ry(q1) Rx(q2) T(L1) Ry(q3) Rx(q4) T(L2) Ry(q5) Rx(q6) T(tool).
struct Target {
  Eigen::Matrix3d R;    // tool rotation in S
  Eigen::Vector3d p_w;  // wrist centre (wrist flex/roll axes and forearm roll meet there) in S
  double r2;            // |p_w.xy|^2: distance^2 of the wrist centre from the pan axis
  double r;
  double phi;  // azimuth of the wrist centre about the pan axis
  double K;    // |p_w|^2 + A^2 - L1^2 - L2^2
};

Target MakeTarget(double torso_m, const Eigen::Isometry3d& X_base_tool) {
  Target t;
  const Eigen::Vector3d p_shoulder = worldmodel::TorsoLiftPose(torso_m).translation() +
                                     Eigen::Vector3d(0, worldmodel::kRightShoulderY, 0);
  t.R = X_base_tool.linear();  // S is axis-aligned with base_link (the torso only translates)
  const Eigen::Vector3d p_tool = X_base_tool.translation() - p_shoulder;
  t.p_w = p_tool - kTool * t.R.col(0);
  t.r2 = t.p_w.x() * t.p_w.x() + t.p_w.y() * t.p_w.y();
  t.r = std::sqrt(t.r2);
  t.phi = std::atan2(t.p_w.y(), t.p_w.x());
  t.K = t.p_w.squaredNorm() + kA * kA - kL1 * kL1 - kL2 * kL2;
  return t;
}

struct Limits {
  std::array<double, 7> lo, hi;
  std::array<bool, 7> continuous;
};

Limits MakeLimits(double margin) {
  Limits l;
  const auto& joints = worldmodel::Pr2RightArmJoints();
  for (int i = 0; i < 7; ++i) {
    l.continuous[i] = joints[i].continuous;
    l.lo[i] = joints[i].lower + margin;
    l.hi[i] = joints[i].upper - margin;
  }
  return l;
}

bool InLimits(const Limits& l, int i, double v) {
  constexpr double kSlack = 1e-12;
  return l.continuous[i] || (v >= l.lo[i] - kSlack && v <= l.hi[i] + kSlack);
}

// The closed-form solutions for one value of the free joint q2 (up to two: the two elbow
// angles that put the wrist centre at its distance from the lift axis, which itself depends on
// the pan angle through the 0.1 m pan-lift offset). Appends the candidates that are within the
// limits; `wrist_hint` is used for the forearm roll at the wrist singularity (q5 = 0).
//
// Position. Write the wrist centre as Rz(q0) [A x + Ry(q1) Rx(q2) v(q3)], with
// v = (L1 + L2 cos q3, 0, -L2 sin q3). With alpha = phi - q0 (phi the wrist centre's azimuth),
// rotating back by the pan and comparing components gives
//   r sin(alpha) = L2 sin(q2) sin(q3)                          (pan link y)
//   |p|^2 - 2 A r cos(alpha) + A^2 = L1^2 + L2^2 + 2 L1 L2 cos(q3)  (|v| is kept by Ry Rx)
// and sin^2 + cos^2 = 1 turns these into a quadratic in C = cos(q3). Each root gives q3
// (q3 <= 0: sin q3 = -sqrt(1 - C^2)), then alpha and q0, then q1 from the remaining planar
// rotation. Orientation: Rx(q4) Ry(q5) Rx(q6) = (Rz(q0) Ry(q1) Rx(q2) Ry(q3))^T R, an X-Y-X
// Euler decomposition with q5 <= 0.
int SolveForFreeJoint(const Target& t, double q2, const Limits& lim, double wrist_hint,
                      ArmJoints out[2]) {
  if (t.r < 1e-9) return 0;  // wrist centre on the pan axis: the pan is undetermined (measure 0)
  const double s2 = std::sin(q2), c2 = std::cos(q2);
  const double P = (s2 * kL2) * (s2 * kL2);
  const double M = 2.0 * kL1 * kL2;
  const double inv4A2 = 1.0 / (4.0 * kA * kA);
  const double a = M * M * inv4A2 - P;  // > 0 always (M / 2A = 1.284 > L2)
  const double b = -t.K * M * 2.0 * inv4A2;
  const double c = P + t.K * t.K * inv4A2 - t.r2;
  double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) {
    // Tangent within rounding: keep the double root; otherwise out of reach for this q2.
    if (disc < -1e-12 * (b * b + std::abs(4.0 * a * c))) return 0;
    disc = 0.0;
  }
  const double sq = std::sqrt(disc);
  const double roots[2] = {(-b - sq) / (2.0 * a), (-b + sq) / (2.0 * a)};
  const int n_roots = sq == 0.0 ? 1 : 2;
  int n = 0;
  for (int k = 0; k < n_roots; ++k) {
    double C = roots[k];
    if (C > 1.0 + 1e-9 || C < -1.0 - 1e-9) continue;
    C = std::clamp(C, -1.0, 1.0);
    const double q3 = -std::acos(C);
    if (!InLimits(lim, 3, q3)) continue;
    const double S = -std::sqrt(std::max(0.0, 1.0 - C * C));
    // alpha from both equations; their (scaled) pair is a unit vector up to rounding.
    const double sin_alpha = s2 * kL2 * S / t.r;
    const double cos_alpha = (t.K - M * C) / (2.0 * kA * t.r);
    const double alpha = std::atan2(sin_alpha, cos_alpha);
    const double q0 = WrapToPi(t.phi - alpha);
    if (!InLimits(lim, 0, q0)) continue;
    // q1: (r cos(alpha) - A, p_z) is (wx, wz) of w = Rx(q2) v rotated by Ry(q1).
    const double vx = kL1 + kL2 * C, vz = -kL2 * S;
    const double wx = vx, wz = c2 * vz;
    const double a1 = t.r * std::cos(alpha) - kA, b1 = t.p_w.z();
    const double q1 = std::atan2(a1 * wz - b1 * wx, a1 * wx + b1 * wz);
    if (!InLimits(lim, 1, q1)) continue;
    // Orientation left for the wrist.
    const double c0 = std::cos(q0), s0 = std::sin(q0), c1 = std::cos(q1), s1 = std::sin(q1);
    const Eigen::Matrix3d R03 = (Eigen::Matrix3d() << c0, -s0, 0, s0, c0, 0, 0, 0, 1).finished() *
                                (Eigen::Matrix3d() << c1, 0, s1, 0, 1, 0, -s1, 0, c1).finished() *
                                (Eigen::Matrix3d() << 1, 0, 0, 0, c2, -s2, 0, s2, c2).finished() *
                                (Eigen::Matrix3d() << C, 0, S, 0, 1, 0, -S, 0, C).finished();
    const Eigen::Matrix3d W = R03.transpose() * t.R;
    // Rx(a) Ry(b) Rx(c): W00 = cos b, W10 = sin a sin b, W20 = -cos a sin b, W01 = sin b sin c,
    // W02 = sin b cos c.
    const double q5 = -std::acos(std::clamp(W(0, 0), -1.0, 1.0));
    if (!InLimits(lim, 5, q5)) continue;
    const double sb = std::sin(q5);
    double q4, q6;
    if (std::abs(sb) > 1e-9) {
      q4 = std::atan2(-W(1, 0), W(2, 0));
      q6 = std::atan2(-W(0, 1), -W(0, 2));
    } else {
      // Wrist straight: only q4 + q6 is determined (W = Rx(q4 + q6)); keep the hinted roll.
      q4 = wrist_hint;
      q6 = std::atan2(W(2, 1), W(1, 1)) - q4;
    }
    ArmJoints& q = out[n];
    q = {q0, q1, q2, q3, WrapToPi(q4), q5, WrapToPi(q6)};
    ++n;
  }
  return n;
}

bool VerifiedByFk(double torso_m, const ArmJoints& q, const Eigen::Isometry3d& X_base_tool,
                  const IkParams& params) {
  const Eigen::Isometry3d X = worldmodel::RightArmToolPose(torso_m, q);
  if ((X.translation() - X_base_tool.translation()).norm() > params.position_tolerance_m) {
    return false;
  }
  // For small errors the Frobenius norm of R_a - R_b is sqrt(2) times the rotation angle.
  return (X.linear() - X_base_tool.linear()).norm() <=
         std::sqrt(2.0) * params.orientation_tolerance_rad;
}

double JointDistanceSquared(const ArmJoints& a, const ArmJoints& b, const Limits& lim) {
  double d2 = 0.0;
  for (int i = 0; i < 7; ++i) {
    const double d = lim.continuous[i] ? WrapToPi(a[i] - b[i]) : a[i] - b[i];
    d2 += d * d;
  }
  return d2;
}

void CheckInput(double torso_m, const Eigen::Isometry3d& X_base_tool, const char* what) {
  if (!std::isfinite(torso_m)) {
    throw std::invalid_argument(std::string(what) + ": torso_m must be finite");
  }
  if (!X_base_tool.matrix().allFinite()) {
    throw std::invalid_argument(std::string(what) + ": the tool pose has non-finite entries");
  }
  if (!worldmodel::IsRigidTransform(X_base_tool, 1e-6)) {
    throw std::invalid_argument(std::string(what) +
                                ": the tool pose's rotation is not orthonormal with determinant 1");
  }
}

}  // namespace

RightArmIk::RightArmIk(IkParams params) : params_(params) {
  if (params_.free_joint_samples < 2) {
    throw std::invalid_argument("RightArmIk: free_joint_samples must be at least 2, got " +
                                std::to_string(params_.free_joint_samples));
  }
  if (params_.refine_factor < 1) {
    throw std::invalid_argument("RightArmIk: refine_factor must be at least 1");
  }
  if (!(params_.position_tolerance_m > 0.0) || !(params_.orientation_tolerance_rad > 0.0)) {
    throw std::invalid_argument("RightArmIk: tolerances must be positive");
  }
  const auto& roll = worldmodel::Pr2RightArmJoints()[kFreeJoint];
  if (!(params_.limit_margin_rad >= 0.0) ||
      2.0 * params_.limit_margin_rad >= roll.upper - roll.lower) {
    throw std::invalid_argument("RightArmIk: limit_margin_rad must be >= 0 and leave a range");
  }
}

std::vector<worldmodel::ArmJoints> RightArmIk::Solve(double torso_m,
                                                     const Eigen::Isometry3d& X_base_tool) const {
  CheckInput(torso_m, X_base_tool, "RightArmIk::Solve");
  const Target t = MakeTarget(torso_m, X_base_tool);
  const Limits lim = MakeLimits(params_.limit_margin_rad);
  std::vector<ArmJoints> out;
  const double lo = lim.lo[kFreeJoint], hi = lim.hi[kFreeJoint];
  ArmJoints cand[2];
  auto sweep = [&](int n) {
    for (int i = 0; i < n; ++i) {
      const double q2 = lo + (hi - lo) * i / (n - 1);
      const int m = SolveForFreeJoint(t, q2, lim, 0.0, cand);
      for (int k = 0; k < m; ++k) {
        if (!VerifiedByFk(torso_m, cand[k], X_base_tool, params_)) continue;
        // The two elbow roots of one q2 coincide at a double root; different q2 never coincide.
        if (k == 1 && m == 2 && JointDistanceSquared(cand[0], cand[1], lim) < 1e-18) continue;
        out.push_back(cand[k]);
      }
    }
  };
  sweep(params_.free_joint_samples);
  if (out.empty() && params_.refine_factor > 1) {
    sweep((params_.free_joint_samples - 1) * params_.refine_factor + 1);
  }
  return out;
}

std::optional<worldmodel::ArmJoints> RightArmIk::SolveNearest(
    double torso_m, const Eigen::Isometry3d& X_base_tool, const worldmodel::ArmJoints& seed) const {
  CheckInput(torso_m, X_base_tool, "RightArmIk::SolveNearest");
  for (const double v : seed) {
    if (!std::isfinite(v)) {
      throw std::invalid_argument("RightArmIk::SolveNearest: the seed has non-finite joints");
    }
  }
  const Target t = MakeTarget(torso_m, X_base_tool);
  const Limits lim = MakeLimits(params_.limit_margin_rad);
  const double lo = lim.lo[kFreeJoint], hi = lim.hi[kFreeJoint];
  const double coarse_step = (hi - lo) / (params_.free_joint_samples - 1);
  // Walk the free joint outwards from the seed's value, alternating sides. Every solution at a
  // free-joint value q2 is at least |q2 - seed q2| from the seed, so the walk stops as soon as that
  // exceeds the best distance found: the result is the nearest over all values visited, and a
  // seed near a solution (the previous waypoint of a path) is answered at its own q2.
  const double q2_seed = std::clamp(seed[kFreeJoint], lo, hi);
  double best_d2 = std::numeric_limits<double>::infinity();
  std::optional<ArmJoints> best;
  ArmJoints cand[2];
  auto visit = [&](double q2) {
    const int m = SolveForFreeJoint(t, q2, lim, seed[4], cand);
    for (int k = 0; k < m; ++k) {
      const double d2 = JointDistanceSquared(cand[k], seed, lim);
      if (d2 < best_d2 && VerifiedByFk(torso_m, cand[k], X_base_tool, params_)) {
        best_d2 = d2;
        best = cand[k];
      }
    }
  };
  auto walk = [&](double step) {
    visit(q2_seed);
    for (int k = 1;; ++k) {
      const double offset = k * step;
      // (The tolerance keeps a grid point that rounding puts just past a limit.)
      const bool up = q2_seed + offset <= hi + 1e-9, down = q2_seed - offset >= lo - 1e-9;
      if (!up && !down) break;
      if (offset * offset >= best_d2) break;
      if (up) visit(std::min(q2_seed + offset, hi));
      if (down) visit(std::max(q2_seed - offset, lo));
    }
  };
  walk(coarse_step);
  if (!best && params_.refine_factor > 1) walk(coarse_step / params_.refine_factor);
  return best;
}

}  // namespace pickplace::planning::motion
