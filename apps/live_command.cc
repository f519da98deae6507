// `pickplace live`: the ROS node that keeps the world model and collision map up to date.
#include <cstdio>
#include <fstream>
#include <iostream>

#include "apps/cli.h"
#include "apps/commands.h"
#include "apps/profile_option.h"
#include "drivers/ros/live_node.h"
#include "drivers/ros/ros_init.h"
#include "executive/json_writer.h"
#include "executive/live_planning.h"
#include "executive/world_outputs.h"
#include "worldmodel/scene_yaml.h"
#include "worldmodel/world_from_scene.h"

namespace pickplace::apps {

using executive::JsonWriter;
using executive::LivePlanningOptions;
using executive::PlanLiveGoal;
using executive::WorldJson;
using executive::WriteWorldOutputs;

int RunLive(const std::vector<std::string>& args) {
  const std::vector<std::string> rest = drivers::ros1::InitRos(args, "pickplace_live");
  ArgParser p(
      "live",
      "A ROS node: subscribes to the PR2's narrow-stereo cloud, tilting laser (scans assembled\n"
      "with tf, or an assembled cloud), joint states and tf; keeps the world model and the\n"
      "collision map up to date and publishes /pickplace/collision_map (PointCloud2 with a\n"
      "`layer` field: 1 known objects, 2 stereo points, 3 laser points), /pickplace/objects\n"
      "(MarkerArray) and /pickplace/world (the world.json document, std_msgs/String).\n"
      "Services (std_srvs/Trigger): ~dump_collision_map (writes the process outputs into\n"
      "--dump-dir), ~reset. ROS arguments work as usual: __name:=NAME, from:=to remappings,\n"
      "_dump_dir:=DIR.\n"
      "Planning on request: a goal (std_msgs/String, e.g. 'KIn(thing1, park_a)') on\n"
      "/pickplace/goal is planned with HPN against the newest clouds, one goal at a time (a goal\n"
      "while one is worked on is refused); the plan tree (Graphviz dot) is published on\n"
      "/pickplace/plan_tree and status lines on /pickplace/plan_status (planning, planned,\n"
      "no plan, bad goal, busy, done, failed). Without --execute planning stops at the first\n"
      "primitive that would move the robot, which is published (trajectory_msgs/JointTrajectory)\n"
      "on /pickplace/planned_trajectory; with --execute every primitive is sent to the PR2's\n"
      "controllers (/r_arm_controller/command, /head_traj_controller/command,\n"
      "/r_gripper_controller/command as JointTrajectory) and the node waits for /joint_states\n"
      "to reach each command's end, re-perceiving from the clouds that follow.");
  p.AddOption("stereo-topic", "TOPIC", "narrow-stereo PointCloud2",
              "/narrow_stereo_textured/points2");
  p.AddOption("scan-topic", "TOPIC", "tilting-laser LaserScan ('' for none)", "/tilt_scan");
  p.AddOption("laser-cloud-topic", "TOPIC", "an assembled laser PointCloud2 topic (default none)");
  p.AddOption("dump-dir", "DIR", "where ~dump_collision_map writes", "out/live");
  p.AddOption("max-updates", "N", "exit after N world-model updates (0: until SIGINT)", "0");
  p.AddOption("stats", "FILE", "write the latency and throughput figures as JSON on exit");
  p.AddOption("scene", "FILE", "scene file whose named regions goals refer to", DefaultScenePath());
  p.AddFlag("execute", "send planned primitives to the controllers (default: only publish them)");
  p.AddOption("max-replans", "N",
              "replans allowed while executing a goal (default: the profile's, 5)");
  AddProfileOption(p);
  p.AddOption("seed", "N", "seed of the motion planner", "1");
  p.AddOption("time-scale", "F",
              "multiply the motion planners' time limits and the waits for controllers, "
              "fresh sensor data and laser scans' transforms by F (for slow builds such as the "
              "sanitizers)",
              "1");
  p.AddFlag("quiet", "print nothing but errors");
  p.Parse(rest);
  if (p.help_requested()) {
    std::cout << p.Help();
    return 0;
  }
  drivers::ros1::LiveNodeOptions options;
  options.stereo_topic = p.Get("stereo-topic");
  options.scan_topic = p.Get("scan-topic");
  if (p.Has("laser-cloud-topic")) options.laser_cloud_topic = p.Get("laser-cloud-topic");
  options.dump_dir = p.Get("dump-dir");
  options.max_updates = p.GetUint("max-updates");
  options.quiet = p.Flag("quiet");
  options.execute = p.Flag("execute");
  const double time_scale = p.GetDouble("time-scale");
  if (!(time_scale >= 1.0 && time_scale <= 1000.0)) {
    throw UsageError("--time-scale must be between 1 and 1000");
  }
  options.command_timeout_s *= time_scale;
  options.sensor_timeout_s *= time_scale;
  // Under a sanitizer the simulator's scans come this many times slower: each waits as many
  // times longer for its transform before the sweep assembly drops it.
  options.scan_tf_timeout_s *= time_scale;

  LivePlanningOptions planning;
  planning.regions_base = worldmodel::RegionsInBase(worldmodel::LoadScene(p.Get("scene")));
  planning.profile = ProfileOption(p);
  if (p.Has("max-replans")) {
    planning.profile.hpn.max_replans = static_cast<int>(p.GetUint("max-replans"));
  }
  planning.profile.domain.motion.move.seed = static_cast<unsigned>(p.GetUint("seed"));
  options.perception = planning.profile.runner.perception;
  options.tracker = planning.profile.runner.tracker;
  planning.time_scale = time_scale;

  drivers::ros1::LiveNodeHooks hooks;
  const std::string source = "ros:" + drivers::ros1::NodeName();
  hooks.world_json = [source](const pipeline::PerceptionResult& r) { return WorldJson(r, source); };
  hooks.dump = [source, profile = planning.profile](
                   const pipeline::PerceptionResult& r, const worldmodel::PointCloud& stereo,
                   const std::string& dir) { WriteWorldOutputs(r, stereo, source, dir, &profile); };
  hooks.plan_goal = [planning](drivers::ros1::LivePlanRequest& request) {
    return PlanLiveGoal(request, planning);
  };

  const drivers::ros1::LiveNodeStats s = drivers::ros1::RunLiveNode(options, hooks);
  if (!options.quiet) {
    std::printf(
        "live: %zu stereo clouds received, %zu updates, %zu dropped while busy, %zu tf failures, "
        "%zu laser sweeps (%zu scans, %zu dropped); latency cloud -> collision map: median %.1f "
        "ms, p90 %.1f ms "
        "(from the cloud's stamp %.1f ms); Perception::Update median %.1f ms; the rest: queue "
        "%.1f, conversion %.1f, tf %.1f, map publishing %.1f ms (then markers and JSON %.1f ms)\n",
        s.stereo_received, s.updates, s.stereo_dropped, s.tf_failures, s.sweeps, s.scans_used,
        s.scans_dropped, s.median_latency_ms, s.p90_latency_ms, s.median_age_ms, s.median_update_ms,
        s.median_queue_ms, s.median_convert_ms, s.median_tf_ms, s.median_publish_ms,
        s.median_after_ms);
  }
  if (p.Has("stats")) {
    JsonWriter j;
    j.BeginObject();
    j.Value("stereo_received", s.stereo_received);
    j.Value("updates", s.updates);
    j.Value("stereo_dropped", s.stereo_dropped);
    j.Value("tf_failures", s.tf_failures);
    j.Value("sweeps", s.sweeps);
    j.Value("scans_used", s.scans_used);
    j.Value("scans_dropped", s.scans_dropped);
    j.Value("median_latency_ms", s.median_latency_ms);
    j.Value("p90_latency_ms", s.p90_latency_ms);
    j.Value("median_update_ms", s.median_update_ms);
    j.Value("median_age_ms", s.median_age_ms);
    j.Value("median_queue_ms", s.median_queue_ms);
    j.Value("median_convert_ms", s.median_convert_ms);
    j.Value("median_tf_ms", s.median_tf_ms);
    j.Value("median_publish_ms", s.median_publish_ms);
    j.Value("median_after_ms", s.median_after_ms);
    j.EndObject();
    std::ofstream(p.Get("stats")) << j.str();
  }
  return 0;
}

}  // namespace pickplace::apps
