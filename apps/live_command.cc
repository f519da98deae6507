// `pickplace live`: the ROS node that keeps the world model and collision map up to date.
#include <cstdio>
#include <fstream>
#include <iostream>

#include "apps/cli.h"
#include "apps/commands.h"
#include "apps/json_writer.h"
#include "apps/world_outputs.h"
#include "drivers/ros/live_node.h"
#include "drivers/ros/ros_init.h"

namespace pickplace::apps {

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
      "_dump_dir:=DIR. Planning on request (/pickplace/goal) is not wired yet: the node\n"
      "answers on /pickplace/plan_status that no planner is available.");
  p.AddOption("stereo-topic", "TOPIC", "narrow-stereo PointCloud2",
              "/narrow_stereo_textured/points2");
  p.AddOption("scan-topic", "TOPIC", "tilting-laser LaserScan ('' for none)", "/tilt_scan");
  p.AddOption("laser-cloud-topic", "TOPIC", "an assembled laser PointCloud2 topic (default none)");
  p.AddOption("dump-dir", "DIR", "where ~dump_collision_map writes", "out/live");
  p.AddOption("max-updates", "N", "exit after N world-model updates (0: until SIGINT)", "0");
  p.AddOption("stats", "FILE", "write the latency and throughput figures as JSON on exit");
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

  drivers::ros1::LiveNodeHooks hooks;
  const std::string source = "ros:" + drivers::ros1::NodeName();
  hooks.world_json = [source](const pipeline::PerceptionResult& r) { return WorldJson(r, source); };
  hooks.dump = [source](const pipeline::PerceptionResult& r, const worldmodel::PointCloud& stereo,
                        const std::string& dir) { WriteWorldOutputs(r, stereo, source, dir); };
  // hooks.plan_goal stays unset until the HPN planner lands (see live_node.h).

  const drivers::ros1::LiveNodeStats s = drivers::ros1::RunLiveNode(options, hooks);
  if (!options.quiet) {
    std::printf(
        "live: %zu stereo clouds received, %zu updates, %zu dropped while busy, %zu tf failures, "
        "%zu laser sweeps; latency cloud -> collision map: median %.1f ms, p90 %.1f ms "
        "(from the cloud's stamp %.1f ms); Perception::Update median %.1f ms\n",
        s.stereo_received, s.updates, s.stereo_dropped, s.tf_failures, s.sweeps,
        s.median_latency_ms, s.p90_latency_ms, s.median_age_ms, s.median_update_ms);
  }
  if (p.Has("stats")) {
    JsonWriter j;
    j.BeginObject();
    j.Value("stereo_received", s.stereo_received);
    j.Value("updates", s.updates);
    j.Value("stereo_dropped", s.stereo_dropped);
    j.Value("tf_failures", s.tf_failures);
    j.Value("sweeps", s.sweeps);
    j.Value("median_latency_ms", s.median_latency_ms);
    j.Value("p90_latency_ms", s.p90_latency_ms);
    j.Value("median_update_ms", s.median_update_ms);
    j.Value("median_age_ms", s.median_age_ms);
    j.EndObject();
    std::ofstream(p.Get("stats")) << j.str();
  }
  return 0;
}

}  // namespace pickplace::apps
