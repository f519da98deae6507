#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

#include "apps/cli.h"
#include "apps/commands.h"
#include "drivers/pcd/recording.h"
#include "drivers/pictures/cloud_image.h"
#include "drivers/sim/simulated_pr2.h"
#include "executive/json_writer.h"
#include "worldmodel/scene_yaml.h"
#ifdef PICKPLACE_WITH_ROS
#include "drivers/ros/bag_recording.h"
#endif

namespace pickplace::apps {

using executive::JsonWriter;
namespace {

namespace fs = std::filesystem;
using drivers::sim::SimulatedCloud;

struct CloudStats {
  std::size_t points = 0;                         // finite points
  std::size_t pixels = 0;                         // all points, NaN included
  std::size_t floor = 0;                          // on the floor
  std::size_t stray = 0;                          // stereo strays above the table
  std::map<std::string, std::size_t> per_object;  // movable objects' ids
};

CloudStats Stats(const SimulatedCloud& c, const worldmodel::Scene& scene,
                 const std::vector<worldmodel::Solid>& solids) {
  CloudStats s;
  s.pixels = c.cloud.size();
  for (const auto& o : scene.objects) s.per_object[o.id] = 0;
  for (std::size_t i = 0; i < c.cloud.size(); ++i) {
    const int t = c.truth_solid[i];
    if (t == drivers::sim::kNoReturn) continue;
    ++s.points;
    if (t == drivers::sim::kFloorHit) ++s.floor;
    if (c.truth_stray[i]) ++s.stray;
    if (t >= 0 && solids[t].kind == worldmodel::SolidKind::kObject) ++s.per_object[solids[t].id];
  }
  return s;
}

void WriteObjects(JsonWriter& j, const CloudStats& s) {
  j.BeginObject("objects");
  for (const auto& [id, n] : s.per_object) j.Value(id.c_str(), n);
  j.EndObject();
}

std::uintmax_t FolderBytes(const fs::path& dir, const std::vector<std::string>& files) {
  std::uintmax_t total = 0;
  for (const auto& f : files) total += fs::file_size(dir / f);
  return total;
}

}  // namespace

std::string DefaultScenePath() {
  return (fs::path(PICKPLACE_SOURCE_DIR) / "datasets" / "scenes" / "swap.yaml").string();
}

int RunSimulate(const std::vector<std::string>& args) {
  ArgParser p("simulate",
              "Simulates the PR2 in a scene: one tilting-laser sweep and one narrow-stereo frame\n"
              "from the head pose the scene gives, written as a recording folder: stereo.pcd and\n"
              "laser.pcd (points in the sensor frame, the sensor pose in base_link as VIEWPOINT),\n"
              "scene.yaml (the ground truth), manifest.yaml, and report.json.");
  p.AddOption("scene", "FILE", "scene file", DefaultScenePath());
  p.AddOption("out", "DIR", "recording folder to write (created)", "out/swap");
  p.AddOption("seed", "N", "seed of the sensor noise", "1");
  p.AddOption("bag", "FILE", "also write the capture as a rosbag (PR2 topics, tf; needs ROS)");
  p.AddOption("bag-laser", "scans|cloud|both",
              "laser in the bag: /tilt_scan lines, the assembled sweep, or both", "scans");
  p.AddOption("laser-cloud-topic", "TOPIC", "topic of the assembled sweep in the bag",
              "/tilt_scan_cloud");
  p.AddFlag("quiet", "print nothing but errors");
  p.Parse(args);
  if (p.help_requested()) {
    std::cout << p.Help();
    return 0;
  }
  const std::string scene_path = p.Get("scene");
  const fs::path out = p.Get("out");
  const std::uint64_t seed = p.GetUint("seed");
  const bool quiet = p.Flag("quiet");

#ifndef PICKPLACE_WITH_ROS
  if (p.Has("bag")) throw std::runtime_error("--bag: this pickplace was built without ROS");
#endif

  const auto t0 = std::chrono::steady_clock::now();
  worldmodel::Scene scene = worldmodel::LoadScene(scene_path);
  drivers::sim::SimulatedPr2 robot(scene, drivers::sim::SensorSimParams{}, seed);
  [[maybe_unused]] const double sweep_start_s = robot.now_s();  // the bag's first scan time
  if (!quiet) std::cerr << "simulate: tilting-laser sweep ...\n";
  SimulatedCloud laser = robot.CaptureLaserSweep();
  if (!quiet) std::cerr << "simulate: narrow-stereo frame ...\n";
  SimulatedCloud stereo = robot.CaptureStereo();
  const auto t1 = std::chrono::steady_clock::now();

  pipeline::SensorFrame frame;
  frame.stereo = stereo.cloud;
  frame.laser = laser.cloud;
  frame.joints = robot.Joints();
  frame.stamp_s = robot.now_s();
  if (!quiet) std::cerr << "simulate: writing " << out.string() << " ...\n";
  drivers::WriteRecording(out.string(), {frame}, "scene.yaml", seed);
  worldmodel::SaveScene(scene, (out / "scene.yaml").string());
  drivers::WriteCameraPicture(stereo.cloud, (out / "stereo.png").string());
  std::size_t bag_messages = 0;
#ifdef PICKPLACE_WITH_ROS
  if (p.Has("bag")) {
    if (!quiet) std::cerr << "simulate: writing " << p.Get("bag") << " ...\n";
    drivers::ros1::BagTopics topics;
    topics.laser_cloud = p.Get("laser-cloud-topic");
    drivers::ros1::SimulatedCapture capture{stereo.cloud, laser.cloud, sweep_start_s,
                                            robot.params().laser, frame.joints};
    bag_messages = drivers::ros1::WriteSimulatedBag(
        p.Get("bag"), capture, drivers::ros1::ParseBagLaser(p.Get("bag-laser")), topics);
  }
#endif
  const auto t2 = std::chrono::steady_clock::now();

  const auto& solids = robot.raycaster().solids();
  const CloudStats ss = Stats(stereo, scene, solids);
  const CloudStats ls = Stats(laser, scene, solids);
  const double sim_s = std::chrono::duration<double>(t1 - t0).count();
  const double write_s = std::chrono::duration<double>(t2 - t1).count();
  const std::vector<std::string> files = {"stereo.pcd", "laser.pcd", "scene.yaml",
                                          drivers::kManifestName, "stereo.png"};
  const std::uintmax_t bytes = FolderBytes(out, files);

  JsonWriter j;
  j.BeginObject();
  j.Value("command", "simulate");
  j.Value("scene", scene.name);
  j.Value("scene_file", scene_path);
  j.Value("seed", static_cast<long long>(seed));
  j.BeginObject("stereo");
  j.Value("width", static_cast<int>(stereo.cloud.width));
  j.Value("height", static_cast<int>(stereo.cloud.height));
  j.Value("points", ss.points);
  j.Value("stray", ss.stray);
  WriteObjects(j, ss);
  j.EndObject();
  j.BeginObject("laser");
  j.Value("points", ls.points);
  j.Value("floor", ls.floor);
  WriteObjects(j, ls);
  j.EndObject();
  j.Value("bytes", static_cast<long long>(bytes));
  if (p.Has("bag")) {
    j.Value("bag", p.Get("bag"));
    j.Value("bag_messages", bag_messages);
  }
  j.Value("simulate_s", sim_s);
  j.Value("write_s", write_s);
  j.EndObject();
  std::ofstream report(out / "report.json");
  report << j.str();
  if (!report) throw std::runtime_error((out / "report.json").string() + ": cannot write");

  if (!quiet) {
    std::printf("scene '%s': %zu objects, %zu regions (%s)\n", scene.name.c_str(),
                scene.objects.size(), scene.regions.size(), scene_path.c_str());
    std::printf("narrow stereo %ux%u: %zu points (%.1f %% of pixels), %zu stray above the table\n",
                stereo.cloud.width, stereo.cloud.height, ss.points,
                100.0 * ss.points / std::max<std::size_t>(1, ss.pixels), ss.stray);
    for (const auto& o : scene.objects) {
      std::printf("  %-10s %-12s stereo %6zu points, laser %5zu points\n", o.id.c_str(),
                  o.name.c_str(), ss.per_object.at(o.id), ls.per_object.at(o.id));
    }
    std::printf("tilting laser: %zu points, %zu on the floor\n", ls.points, ls.floor);
    std::printf(
        "wrote %s: stereo.pcd laser.pcd scene.yaml manifest.yaml stereo.png report.json "
        "(%.2f MB) in %.2f s (simulation %.2f s)\n",
        out.string().c_str(), bytes / 1e6, sim_s + write_s, sim_s);
    if (p.Has("bag")) {
      std::printf("wrote %s: %zu messages (%.2f MB)\n", p.Get("bag").c_str(), bag_messages,
                  fs::file_size(p.Get("bag")) / 1e6);
    }
  }
  return 0;
}

int RunCheckScene(const std::vector<std::string>& args) {
  ArgParser p("check-scene",
              "Reads a scene file, applies every rule of the format (docs/scene_format.md) and\n"
              "prints what it holds. Exit status 1 and a one-line reason when it is invalid.");
  p.AddPositional("FILE", "the scene file", true);
  p.Parse(args);
  if (p.help_requested()) {
    std::cout << p.Help();
    return 0;
  }
  const worldmodel::Scene scene = worldmodel::LoadScene(p.Get("FILE"));
  const auto solids = worldmodel::SceneSolids(scene);
  std::printf("scene '%s' is valid: %zu solids, %zu objects, %zu regions\n", scene.name.c_str(),
              solids.size(), scene.objects.size(), scene.regions.size());
  std::printf("table top at %.3f m, cabinet %s\n", scene.table.TopHeight(),
              scene.cabinet ? "yes" : "no");
  for (const auto& o : scene.objects) {
    const Eigen::Vector3d c = worldmodel::PoseOf(o.shape).translation();
    std::printf("  %-10s %-12s %-8s at (%.3f, %.3f, %.3f)%s\n", o.id.c_str(), o.name.c_str(),
                worldmodel::ShapeKindName(o.shape).c_str(), c.x(), c.y(), c.z(),
                o.movable ? " movable" : "");
  }
  for (const auto& r : scene.regions) {
    const Eigen::Vector3d c = r.box.center();
    std::printf("  region %-10s %-8s at (%.3f, %.3f, %.3f)\n", r.name.c_str(),
                worldmodel::RegionKindName(r.kind), c.x(), c.y(), c.z());
  }
  return 0;
}

}  // namespace pickplace::apps
