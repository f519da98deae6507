#pragma once

// `pickplace live`: the perception pipeline as a ROS node. No ROS types in this header (apps/
// includes it); call InitRos (ros_init.h) first.

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "drivers/robot.h"
#include "pipeline/object_tracker.h"
#include "pipeline/perception.h"
#include "worldmodel/point_cloud.h"

namespace pickplace::drivers::ros1 {

/// Topics, folders and limits of the live node. Private ROS parameters (~dump_dir,
/// ~laser_cloud_topic, ~tf_wait) override these when set.
struct LiveNodeOptions {
  std::string stereo_topic = "/narrow_stereo_textured/points2";
  std::string scan_topic = "/tilt_scan";  ///< empty: no raw scans
  /// An already assembled laser PointCloud2 topic; empty: none (scans are assembled instead).
  std::string laser_cloud_topic;
  std::string joint_states_topic = "/joint_states";
  std::string dump_dir = "out/live";  ///< where ~dump_collision_map writes
  double tf_wait_s = 0.3;             ///< how long a cloud waits for its transform
  /// How long a tilting-laser scan waits for its transform, in scan time against the newest scan
  /// (SweepAssemblerParams::tf_timeout_s). A scan's end needs the transform of the next tick, so
  /// this must exceed the scan period: a slow build (`live --time-scale`) scales it.
  double scan_tf_timeout_s = 0.5;
  std::size_t max_updates = 0;  ///< stop after this many updates (0: until shutdown)
  /// Send the planned primitives to the controllers (LiveRobot::executes); otherwise they are
  /// only published on /pickplace/planned_trajectory.
  bool execute = false;
  /// How long a controller command may take beyond its planned duration before it counts as
  /// not reached (seconds), and how long sensing waits for a fresh sweep or stereo cloud.
  double command_timeout_s = 10.0;
  double sensor_timeout_s = 20.0;
  pipeline::PerceptionParams perception;
  /// The object tracker's, whose ids the node publishes and planning uses.
  pipeline::ObjectTrackerParams tracker;
  bool quiet = false;
};

/// Latency and throughput the node measured, printed on shutdown and returned.
struct LiveNodeStats {
  std::size_t stereo_received = 0;
  std::size_t updates = 0;
  std::size_t stereo_dropped = 0;  ///< arrived while the previous one was still being processed
  std::size_t tf_failures = 0;
  std::size_t sweeps = 0;
  /// Tilting-laser scans that went into sweeps, and scans dropped (out of order, or no
  /// transform in time: SweepAssemblerParams::tf_timeout_s).
  std::size_t scans_used = 0;
  std::size_t scans_dropped = 0;
  double median_latency_ms = 0.0;  ///< cloud arrival -> collision map published
  double p90_latency_ms = 0.0;
  /// Header stamp (when the sensor took it) -> collision map published: includes transport and
  /// deserialisation; on one host both ends share the clock.
  double median_age_ms = 0.0;
  double median_update_ms = 0.0;  ///< Perception::Update alone
  /// The rest of the latency, by stage (medians): waiting for the processing loop, PointCloud2
  /// to PointCloud, the tf lookup (with its wait for the transform), the collision map's
  /// conversion and publishing; and, after the map, the markers and the world JSON.
  double median_queue_ms = 0.0;
  double median_convert_ms = 0.0;
  double median_tf_ms = 0.0;
  double median_publish_ms = 0.0;
  double median_after_ms = 0.0;
};

/// The robot as the planning hook reaches it over ROS (a drivers::Robot). Sensing (Scan, Sense)
/// returns the node's newest narrow-stereo cloud and laser sweep (in base_link through tf) that
/// arrived after the last command the robot finished, waiting for them when needed: the closed
/// loop through the sensor topics. With LiveNodeOptions::execute, LookAt and RunArm send
/// trajectory_msgs/JointTrajectory commands (the head on /head_traj_controller/command, arm paths
/// on /r_arm_controller/command, r_* joints, timed at half the joints' velocity limits; the
/// gripper on /r_gripper_controller/command, joint r_gripper_joint, the opening in metres) and
/// wait until /joint_states reaches each command's end before the next one; without it they
/// throw std::logic_error (use the Preview calls). Every wait throws std::runtime_error when ROS
/// shuts down or a timeout passes. No contacts are reported (a real robot does not know them).
class LiveRobot : public drivers::Robot {
 public:
  /// Whether LookAt and RunArm move the robot (LiveNodeOptions::execute).
  virtual bool executes() const = 0;
  /// Publishes on /pickplace/planned_trajectory the commands RunArm(steps) would send, one
  /// JointTrajectory per step, without sending them to the controllers.
  virtual void PreviewArm(const std::vector<drivers::ArmStep>& steps) = 0;
  /// Publishes on /pickplace/planned_trajectory the head command LookAt(p_base) would send.
  virtual void PreviewLookAt(const Eigen::Vector3d& p_base) = 0;

 protected:
  LiveRobot() = default;
};

/// What the planning hook gets for one goal; it runs on the node's planning thread.
struct LivePlanRequest {
  std::string goal;  ///< as received on /pickplace/goal
  LiveRobot& robot;
  /// Publishes a plan tree (Graphviz dot) on /pickplace/plan_tree (latched).
  std::function<void(const std::string& dot)> publish_tree;
  /// Publishes a status line on /pickplace/plan_status (latched).
  std::function<void(const std::string& status)> publish_status;
  /// The node's object tracker: planning tracks the robot's frames with it too
  /// (executive::PrimitiveRunner::ShareTracker), so that the ids the node publishes are planning's.
  pipeline::ObjectTracker& tracker;
};

/// What apps/ wires into the node (drivers/ros cannot depend on apps/).
struct LiveNodeHooks {
  /// The world model JSON published on /pickplace/world (executive::WorldJson). Required.
  std::function<std::string(const pipeline::PerceptionResult&)> world_json;
  /// Writes the outputs of ~dump_collision_map into a folder that exists
  /// (executive::WriteWorldOutputs). Required. May throw std::exception: the service then answers
  /// success = false, the reason.
  std::function<void(const pipeline::PerceptionResult&, const worldmodel::PointCloud& stereo,
                     const std::string& dir)>
      dump;
  /// Planning on request (executive::PlanLiveGoal): called on the node's planning thread for a goal
  /// on /pickplace/goal (std_msgs/String), one goal at a time (a goal that arrives while one is
  /// planned or executed is refused with a "busy" status, one while the node shuts down with
  /// "shutting down"); publishes its plan tree and progress lines through the request and
  /// returns the final status line, which the node publishes once it takes the next goal (a
  /// client may send one as soon as it hears it). An exception it throws gives the final status
  /// "planning failed: ...".
  /// Unset: the node answers on /pickplace/plan_status that planning is not available.
  std::function<std::string(LivePlanRequest& request)> plan_goal;
};

/// Runs the live node until ROS shuts down (SIGINT, rosnode kill) or max_updates updates:
/// subscribes to the stereo cloud, the tilt laser (scans assembled into sweeps with tf, or an
/// assembled cloud), joint states and tf; for every stereo cloud (the newest, when the node is
/// busy) runs Perception::Update with the latest sweep, tracks the objects
/// (pipeline::ObjectTracker, shared with planning) and publishes /pickplace/collision_map
/// (PointCloud2: x, y, z, layer), /pickplace/objects (MarkerArray) and /pickplace/world
/// (std_msgs/String, latched); offers ~dump_collision_map and ~reset (std_srvs/Trigger); plans
/// goals from /pickplace/goal off the callback threads (LiveNodeHooks::plan_goal), publishing
/// /pickplace/plan_tree, /pickplace/plan_status and /pickplace/planned_trajectory.
/// Returns the stats. Throws std::runtime_error when the master cannot be reached.
LiveNodeStats RunLiveNode(const LiveNodeOptions& options, const LiveNodeHooks& hooks);

}  // namespace pickplace::drivers::ros1
