// `pickplace sim-node`: the simulated PR2 as a ROS node.
#include <cstdio>
#include <iostream>

#include "apps/cli.h"
#include "apps/commands.h"
#include "drivers/ros/ros_init.h"
#include "drivers/ros/sim_node.h"
#include "worldmodel/scene_yaml.h"

namespace pickplace::apps {

int RunSimNode(const std::vector<std::string>& args) {
  const std::vector<std::string> rest = drivers::ros1::InitRos(args, "pickplace_sim");
  ArgParser p(
      "sim-node",
      "A ROS node: the simulated PR2 in a scene. Publishes /narrow_stereo_textured/points2,\n"
      "/tilt_scan (a sweep up or down each second), /joint_states, /tf and /tf_static; follows\n"
      "trajectory_msgs/JointTrajectory on /r_arm_controller/command,\n"
      "/head_traj_controller/command (the head moves the stereo viewpoint) and\n"
      "/r_gripper_controller/command (r_gripper_joint, the opening in metres: closing on an\n"
      "object holds it, opening sets it down; the clouds are re-simulated). ROS arguments work\n"
      "as usual (__name:=NAME, from:=to remappings).");
  p.AddOption("scene", "FILE", "scene file", DefaultScenePath());
  p.AddOption("stereo-rate", "HZ", "narrow-stereo clouds per second", "10");
  p.AddOption("laser-cloud-topic", "TOPIC", "also publish each assembled sweep here (default no)");
  p.AddFlag("no-scans", "do not publish /tilt_scan");
  p.AddOption("seed", "N", "seed of the sensor noise", "1");
  p.AddOption("duration", "S", "exit after S seconds (0: until SIGINT)", "0");
  p.AddFlag("quiet", "print nothing but errors");
  p.Parse(rest);
  if (p.help_requested()) {
    std::cout << p.Help();
    return 0;
  }
  drivers::ros1::SimNodeOptions options;
  options.stereo_rate_hz = p.GetDouble("stereo-rate");
  if (!(options.stereo_rate_hz > 0)) throw UsageError("--stereo-rate must be positive");
  if (p.Has("laser-cloud-topic")) options.laser_cloud_topic = p.Get("laser-cloud-topic");
  options.publish_scans = !p.Flag("no-scans");
  options.seed = p.GetUint("seed");
  options.duration_s = p.GetDouble("duration");
  options.quiet = p.Flag("quiet");
  const worldmodel::Scene scene = worldmodel::LoadScene(p.Get("scene"));
  const drivers::ros1::SimNodeStats s = drivers::ros1::RunSimNode(scene, options);
  if (!options.quiet) {
    std::printf(
        "sim-node: published %zu stereo clouds (%zu simulated), %zu scans, %zu sweeps; followed "
        "%zu arm, %zu head and %zu gripper commands\n",
        s.stereo_published, s.stereo_captures, s.scans_published, s.sweeps_published,
        s.arm_commands, s.head_commands, s.gripper_commands);
  }
  return 0;
}

}  // namespace pickplace::apps
