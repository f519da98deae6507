#pragma once

#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "worldmodel/robot/pr2_arm.h"

namespace pickplace::planning::motion {

/// Parameters of the right-arm IK: the search over the free joint (r_upper_arm_roll_joint).
struct IkParams {
  int free_joint_samples = 64;  ///< values of the upper-arm roll tried across its range
  double position_tolerance_m = 1e-6;
  double orientation_tolerance_rad = 1e-5;
  double limit_margin_rad = 0.0;  ///< keep solutions this far inside the hard limits
  /// When a search over free_joint_samples values finds nothing, it is repeated once with this
  /// many times finer spacing (poses near the edge of the workspace or of the limits have narrow
  /// feasible free-joint intervals); 1 disables the second pass.
  int refine_factor = 16;
};

/// Inverse kinematics of the PR2 right arm: r_gripper_tool_frame pose in base_link -> joints,
/// within the joint limits. Analytic in the six other joints for each value of the free joint
/// (upper-arm roll), as the PR2's own analytic solvers do (pr2_arm_kinematics, IKFast with a free
/// joint): the wrist centre is 0.18 m behind the tool along its x axis; for each upper-arm roll a
/// quadratic gives the elbow, then pan and lift, then the wrist's X-Y-X Euler angles. Unreachable
/// poses give no solution, never an exception. Throws std::invalid_argument (constructor) on bad
/// params and (queries) on a non-finite torso, seed or pose, or a pose whose rotation is not a
/// rotation (IsRigidTransform, 1e-6). Stateless and const: safe to share between threads.
class RightArmIk {
 public:
  explicit RightArmIk(IkParams params = {});

  /// Every distinct solution found over the free-joint search (continuous joints wrapped to
  /// (-pi, pi]), each verified by forward kinematics. Empty when the pose is out of reach.
  /// torso_m is the torso_lift_joint value (m); the pose is r_gripper_tool_frame in base_link.
  std::vector<worldmodel::ArmJoints> Solve(double torso_m,
                                           const Eigen::Isometry3d& X_base_tool) const;

  /// The solution nearest `seed` (joint-space distance, continuous joints by their wrapped
  /// difference), or nullopt when there is none. The free joint is searched outwards from the
  /// seed's value (on a grid through it), so a seed that already solves the pose is returned
  /// unchanged and successive waypoints keep their upper-arm roll.
  std::optional<worldmodel::ArmJoints> SolveNearest(double torso_m,
                                                    const Eigen::Isometry3d& X_base_tool,
                                                    const worldmodel::ArmJoints& seed) const;

  const IkParams& params() const { return params_; }

 private:
  IkParams params_;
};

}  // namespace pickplace::planning::motion
