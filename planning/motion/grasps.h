#pragma once

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "worldmodel/world_model.h"

namespace pickplace::planning::motion {

/// Parameters of grasp suggestion; printed in reports.
struct GraspParams {
  /// Forward grasps point the gripper down by these pitches, best first: along the approach
  /// direction (0.8x - 0.6z, atan2(0.6, 0.8)), then flatter, which keeps the wrist and forearm
  /// low when the object stands deep in a compartment under a shelf (the approach still runs
  /// along 0.8x - 0.6z).
  std::vector<double> forward_pitches_rad = {0.6435011087932844, 0.35, 0.15};
  std::vector<double> height_offsets_m = {0.0, 0.015, -0.015};  ///< from the object's middle
  std::vector<double> yaw_offsets_rad = {0.0, 0.25, -0.25, 0.5, -0.5};
  /// Forward grasps of a round object point away from the right shoulder (its pan axis) rather
  /// than straight ahead: out to the right of the robot only such a grasp reaches.
  bool round_objects_face_shoulder = true;
  /// A box whose faces all turn more than this from the way away from the right shoulder (one
  /// set down turned about 45 degrees, out to the right) also gets forward grasps on the face
  /// nearest that way, at offset yaws 0 and +-0.25 and a little dearer: the faces nearest
  /// straight ahead are then out of reach. Radians.
  double box_turned_face_min_rad = 0.75;
  bool top_grasps = true;
  /// A top grasp needs this much free height above the object (gripper and wrist).
  double top_clearance_m = 0.28;
  /// Objects wider than this across the fingers cannot be grasped (opening 0.09 less margin).
  double max_width_m = 0.085;
};

/// A grasp: the tool frame in base_link and the object's pose relative to it (what the held
/// object is while carried).
struct Grasp {
  std::string name;  ///< "forward", "forward+1.5cm", "forward yaw+0.25", "top", ...
  Eigen::Isometry3d X_base_tool = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_tool_object = Eigen::Isometry3d::Identity();
  double width_m = 0.0;  ///< across the fingers
  double cost = 0.0;     ///< ranking: lower first
};

/// Grasps of an object, best first: the forward grasp at its middle, then other heights and yaw
/// offsets, then top grasps where nothing of the world model (a shelf, the cabinet's top) lies
/// within top_clearance_m above it. Grasps wider than the gripper opens are left out.
std::vector<Grasp> SuggestGrasps(const worldmodel::ObjectModel& object,
                                 const worldmodel::WorldModel& world,
                                 const GraspParams& params = {});

/// The object's pose (box pose, or the cylinder's when round) in base_link.
Eigen::Isometry3d ObjectPose(const worldmodel::ObjectModel& object);
/// ObjectPose turned by the smallest rotation that makes its z axis vertical: where a held object
/// tilted in the hand (an arm stopped part-way through a move) is set down, standing as it stood
/// when it was picked. ObjectPose itself when it is upright.
Eigen::Isometry3d UprightObjectPose(const worldmodel::ObjectModel& object);

}  // namespace pickplace::planning::motion
