#pragma once

// `pickplace sim-node`: the simulated PR2 as a ROS node. No ROS types in this header (apps/
// includes it); call InitRos (ros_init.h) first.

#include <cstddef>
#include <cstdint>
#include <string>

#include "drivers/ros/bag_recording.h"
#include "worldmodel/scene.h"

namespace pickplace::drivers::ros1 {

/// What the simulator node publishes and how fast.
struct SimNodeOptions {
  double stereo_rate_hz = 10.0;   ///< narrow-stereo clouds per second
  bool publish_scans = true;      ///< /tilt_scan lines (a sweep each LaserParams::sweep_duration_s)
  std::string laser_cloud_topic;  ///< also publish each assembled sweep here; empty: no
  BagTopics topics;
  std::uint64_t seed = 1;
  double duration_s = 0.0;  ///< stop after this long (0: until shutdown)
  bool quiet = false;
};

/// What the node did, returned on shutdown.
struct SimNodeStats {
  std::size_t stereo_published = 0;
  std::size_t scans_published = 0;
  std::size_t sweeps_published = 0;
  std::size_t arm_commands = 0;
  std::size_t head_commands = 0;
  std::size_t gripper_commands = 0;
  std::size_t stereo_captures = 0;  ///< stereo frames simulated (one per head pose)
};

/// Runs the simulated PR2 until ROS shuts down (SIGINT) or duration_s: publishes /tf_static
/// (latched), /tf and /joint_states at the scan rate, the tilting laser's scan lines sweeping up
/// and down (laser_tilt_mount_joint moving), the narrow-stereo cloud at stereo_rate_hz from the
/// current head pose (re-simulated when the head has moved; none while it moves); follows
/// trajectory_msgs/JointTrajectory on /r_arm_controller/command (r_* arm joints) and
/// /head_traj_controller/command (head_pan_joint, head_tilt_joint), interpolating between the
/// points' time_from_start and clamping to the joint limits; and r_gripper_joint (the opening,
/// metres) on /r_gripper_controller/command (a JointTrajectory: its last point is reached at its
/// time_from_start; the PR2's own gripper controller takes pr2_controllers_msgs, which Debian does
/// not ship): closing on a movable object between the pads holds it (the opening its width), it
/// moves with the tool and is cut from the clouds, opening releases it upright onto the support
/// below; every such change re-simulates the laser sweep (no scans meanwhile; the next sweep
/// starts from the top) and the stereo frame. Throws std::runtime_error when the
/// master cannot be reached, std::invalid_argument for a scene the simulator cannot build.
SimNodeStats RunSimNode(const worldmodel::Scene& scene, const SimNodeOptions& options);

}  // namespace pickplace::drivers::ros1
