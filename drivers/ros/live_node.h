#pragma once

// `pickplace live`: the perception pipeline as a ROS node. No ROS types in this header (apps/
// includes it); call InitRos (ros_init.h) first.

#include <cstddef>
#include <functional>
#include <string>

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
  std::size_t max_updates = 0;        ///< stop after this many updates (0: until shutdown)
  pipeline::PerceptionParams perception;
  bool quiet = false;
};

/// Latency and throughput the node measured, printed on shutdown and returned.
struct LiveNodeStats {
  std::size_t stereo_received = 0;
  std::size_t updates = 0;
  std::size_t stereo_dropped = 0;  ///< arrived while the previous one was still being processed
  std::size_t tf_failures = 0;
  std::size_t sweeps = 0;
  double median_latency_ms = 0.0;  ///< cloud arrival -> collision map published
  double p90_latency_ms = 0.0;
  /// Header stamp (when the sensor took it) -> collision map published: includes transport and
  /// deserialisation; on one host both ends share the clock.
  double median_age_ms = 0.0;
  double median_update_ms = 0.0;  ///< Perception::Update alone
};

/// What apps/ wires into the node (drivers/ros cannot depend on apps/).
struct LiveNodeHooks {
  /// The world model JSON published on /pickplace/world (apps::WorldJson). Required.
  std::function<std::string(const pipeline::PerceptionResult&)> world_json;
  /// Writes the outputs of ~dump_collision_map into a folder that exists (apps::WriteWorldOutputs).
  /// Required. May throw std::exception: the service then answers success = false, the reason.
  std::function<void(const pipeline::PerceptionResult&, const worldmodel::PointCloud& stereo,
                     const std::string& dir)>
      dump;
  /// PLANNING HOOK (not wired yet: the HPN planner is a later issue). Called for every goal on
  /// /pickplace/goal (std_msgs/String) with the latest world; returns the plan tree text that is
  /// published on /pickplace/plan. Unset: the node answers on /pickplace/plan_status that
  /// planning is not available, and plans nothing.
  std::function<std::string(const std::string& goal, const pipeline::PerceptionResult& world)>
      plan_goal;
};

/// Runs the live node until ROS shuts down (SIGINT, rosnode kill) or max_updates updates:
/// subscribes to the stereo cloud, the tilt laser (scans assembled into sweeps with tf, or an
/// assembled cloud), joint states and tf; for every stereo cloud (the newest, when the node is
/// busy) runs Perception::Update with the latest sweep and publishes /pickplace/collision_map
/// (PointCloud2: x, y, z, layer), /pickplace/objects (MarkerArray) and /pickplace/world
/// (std_msgs/String, latched); offers ~dump_collision_map and ~reset (std_srvs/Trigger).
/// Returns the stats. Throws std::runtime_error when the master cannot be reached.
LiveNodeStats RunLiveNode(const LiveNodeOptions& options, const LiveNodeHooks& hooks);

}  // namespace pickplace::drivers::ros1
