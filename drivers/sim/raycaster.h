#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "worldmodel/scene.h"

namespace pickplace::drivers::sim {

/// Where a ray first meets a solid.
struct RayHit {
  double range_m = 0.0;    ///< distance along the (unit) ray
  Eigen::Vector3d normal;  ///< outward unit surface normal at the hit, world frame
  int solid = -1;          ///< index into the solids the caster was built from; -1 = floor
};

/// Exact ray casting against a scene's boxes and cylinders (slab test in each box's frame,
/// quadratic and caps in each cylinder's frame) plus an optional floor: the square
/// |x|, |y| <= floor_half_size_m at z = 0 of the world frame. Immutable after construction, so
/// it may be shared by threads.
class Raycaster {
 public:
  explicit Raycaster(std::vector<worldmodel::Solid> solids, bool with_floor = true,
                     double floor_half_size_m = 6.0);

  /// The first hit along origin + t * direction_unit for t in [min_range_m, max_range_m], world
  /// frame.
  std::optional<RayHit> Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction_unit,
                             double max_range_m, double min_range_m = 0.0) const;

  /// True when the open segment from `from` to `to` passes through a solid, ignoring the last
  /// `end_slack_m` metres before `to` (so that a point on a surface does not occlude itself).
  bool SegmentBlocked(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                      double end_slack_m = 1e-3) const;

  const std::vector<worldmodel::Solid>& solids() const { return solids_; }

 private:
  struct BoxData {
    Eigen::Matrix3d R_world_box;
    Eigen::Vector3d center;
    Eigen::Vector3d half;
    int solid;
  };
  struct CylinderData {
    Eigen::Matrix3d R_world_cyl;
    Eigen::Vector3d center;
    double radius;
    double half_height;
    int solid;
  };

  std::vector<worldmodel::Solid> solids_;
  std::vector<BoxData> boxes_;
  std::vector<CylinderData> cylinders_;
  bool with_floor_;
  double floor_half_size_m_;
};

}  // namespace pickplace::drivers::sim
