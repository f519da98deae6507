#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "apps/cli.h"
#include "apps/commands.h"
#include "apps/profile_option.h"
#include "drivers/pcd/pcd_io.h"
#include "drivers/pcd/recording.h"
#include "executive/world_outputs.h"
#include "pipeline/perception.h"
#include "pipeline/scene_comparison.h"
#include "worldmodel/pose.h"
#include "worldmodel/scene_yaml.h"
#ifdef PICKPLACE_WITH_ROS
#include "drivers/ros/bag_recording.h"
#endif

namespace pickplace::apps {

using executive::WriteWorldOutputs;
namespace {

namespace fs = std::filesystem;

bool IsBag(const std::string& path) {
  return fs::path(path).extension() == ".bag" && !fs::is_directory(path);
}

}  // namespace

int RunProcess(const std::vector<std::string>& args) {
  ArgParser p(
      "process",
      "Builds the world model and the three-layer collision map from recorded clouds: a\n"
      "recording folder (as `simulate` writes), a rosbag (FILE.bag: the PR2's stereo,\n"
      "tilting-laser, joint-state and tf topics), or a stereo and a laser PCD. Writes\n"
      "world.json, collision_map.pcd (PointXYZL, label = layer 1/2/3), laser.bt (OctoMap),\n"
      "collision_map.png and known_objects.png into the output folder.");
  p.AddPositional("RECORDING", "a recording folder (with manifest.yaml) or a rosbag (.bag)", false);
  p.AddOption("stereo-topic", "TOPIC", "bag: the narrow-stereo PointCloud2 topic",
              "/narrow_stereo_textured/points2");
  p.AddOption("scan-topic", "TOPIC", "bag: the tilting laser's LaserScan topic", "/tilt_scan");
  p.AddOption("laser-cloud-topic", "TOPIC",
              "bag: an assembled laser PointCloud2 topic (used instead of the scans when present)",
              "/tilt_scan_cloud");
  p.AddOption("stereo", "FILE", "a narrow-stereo PCD (instead of a recording)");
  p.AddOption("laser", "FILE", "an assembled laser-sweep PCD (with --stereo)");
  p.AddOption("out", "DIR", "output folder (created)", "out/process");
  AddProfileOption(p);
  p.AddFlag("quiet", "print nothing but errors");
  p.Parse(args);
  if (p.help_requested()) {
    std::cout << p.Help();
    return 0;
  }
  const bool quiet = p.Flag("quiet");
  std::vector<pipeline::SensorFrame> frames;
  std::string source;
  std::optional<worldmodel::Scene> truth;
  if (p.Has("RECORDING")) {
    if (p.Has("stereo") || p.Has("laser")) {
      throw UsageError("give a RECORDING or --stereo/--laser, not both");
    }
    source = p.Get("RECORDING");
  }
  if (p.Has("RECORDING") && IsBag(source)) {
#ifdef PICKPLACE_WITH_ROS
    drivers::ros1::BagReadOptions options;
    options.topics.stereo = p.Get("stereo-topic");
    options.topics.scan = p.Get("scan-topic");
    options.topics.laser_cloud = p.Get("laser-cloud-topic");
    drivers::ros1::BagRecording bag = drivers::ros1::ReadBag(source, options);
    if (!quiet) {
      std::cerr << "process: " << bag.frames.size() << " stereo frame(s), " << bag.sweeps
                << " laser sweep(s)"
                << (bag.laser_source.empty() ? "" : " from " + bag.laser_source) << "\n";
      for (const auto& n : bag.notes) std::cerr << "process: note: " << n << "\n";
    }
    frames = std::move(bag.frames);
#else
    throw std::runtime_error(source + ": reading rosbags needs a pickplace built with ROS");
#endif
  } else if (p.Has("RECORDING")) {
    const drivers::Recording rec = drivers::ReadRecording(source);
    frames = rec.frames;
    if (!rec.manifest.scene_file.empty()) {
      truth = worldmodel::LoadScene((fs::path(source) / rec.manifest.scene_file).string());
    }
  } else if (p.Has("stereo")) {
    source = p.Get("stereo");
    pipeline::SensorFrame f;
    f.stereo = drivers::ReadPcd(source).cloud;
    f.stereo.frame_id = "narrow_stereo_optical_frame";
    if (p.Has("laser")) f.laser = drivers::ReadPcd(p.Get("laser")).cloud;
    frames.push_back(std::move(f));
  } else {
    throw UsageError("missing RECORDING or --stereo FILE (see 'pickplace process --help')");
  }
  if (!frames.front().stereo.organized() && !quiet) {
    std::cerr << "process: warning: the stereo cloud is not organized; segmentation is slower\n";
  }

  const fs::path out = p.Get("out");
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw std::runtime_error(out.string() + ": cannot create folder: " + ec.message());

  const executive::Profile profile = ProfileOption(p);
  pipeline::Perception perception(profile.runner.perception);
  pipeline::PerceptionResult r;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (!quiet) std::cerr << "process: frame " << i + 1 << "/" << frames.size() << " ...\n";
    r = perception.Update(frames[i]);
  }
  const auto& w = r.world;

  WriteWorldOutputs(r, frames.back().stereo, source, out.string(), &profile);

  if (!quiet) {
    if (w.table) {
      std::printf(
          "table: top at z %.3f m (base_link), front edge at x %.3f, extent %.2f x %.2f m\n",
          w.table->height_m, w.table->front_edge[0].x(), w.table->top.size().x(),
          w.table->top.size().y());
    }
    if (w.cabinet) {
      std::string measured, assumed;
      for (const auto& part : w.cabinet->parts)
        (part.measured ? measured : assumed) += " " + part.id;
      std::printf("cabinet: %zu parts; measured:%s; assumed:%s\n", w.cabinet->parts.size(),
                  measured.empty() ? " none" : measured.c_str(),
                  assumed.empty() ? " none" : assumed.c_str());
    }
    for (const auto& o : w.objects) {
      const Eigen::Vector3d c = o.cylinder ? o.cylinder->center() : o.box.center();
      if (o.cylinder) {
        std::printf("  %-8s cylinder r %.3f h %.3f at (%.3f, %.3f, %.3f)\n", o.id.c_str(),
                    o.cylinder->radius(), o.cylinder->height(), c.x(), c.y(), c.z());
      } else {
        std::printf("  %-8s box %.3f x %.3f x %.3f at (%.3f, %.3f, %.3f)\n", o.id.c_str(),
                    o.box.size().x(), o.box.size().y(), o.box.size().z(), c.x(), c.y(), c.z());
      }
    }
    for (const auto& n : w.notes) std::printf("note: %s\n", n.c_str());
    std::printf("collision map: %zu known objects, %zu stereo voxels, %zu laser cells\n",
                w.collision_map.known_objects().size(), w.collision_map.stereo_voxel_count(),
                w.collision_map.laser_cell_count());
    std::printf("time: crop %.1f ms, segmentation %.1f ms, collision map %.1f ms\n",
                r.timings.crop_ms, r.timings.segmentation_ms, r.timings.collision_map_ms);
    if (truth) {
      const auto c = pipeline::CompareWithScene(w, *truth);
      std::printf("against the ground truth (%s):", truth->name.c_str());
      if (c.table_height_error) std::printf(" table height %.1f mm,", 1e3 * *c.table_height_error);
      if (c.front_edge_error) std::printf(" front edge %.1f mm", 1e3 * *c.front_edge_error);
      std::printf("\n");
      for (const auto& part : c.cabinet_parts) {
        std::printf("  %-15s faces within %.1f mm\n", part.id.c_str(), 1e3 * part.error);
      }
      for (const auto& o : c.objects) {
        if (o.found_id.empty()) {
          std::printf("  %-15s not found\n", o.true_id.c_str());
        } else {
          std::printf("  %-15s found as %s, centre off by %.1f mm, %s shape\n", o.true_id.c_str(),
                      o.found_id.c_str(), 1e3 * o.centre_error, o.same_shape ? "same" : "WRONG");
        }
      }
    }
    std::printf(
        "wrote %s: world.json collision_map.pcd laser.bt collision_map.png known_objects.png\n",
        out.string().c_str());
  }
  if (!w.table) {
    std::fprintf(stderr, "pickplace process: no table found%s\n",
                 w.notes.empty() ? "" : (": " + w.notes.front()).c_str());
    return 1;
  }
  return 0;
}

}  // namespace pickplace::apps
