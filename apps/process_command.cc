#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "apps/cli.h"
#include "apps/commands.h"
#include "apps/json_writer.h"
#include "drivers/pcd/pcd_io.h"
#include "drivers/pcd/recording.h"
#include "drivers/pictures/map_pictures.h"
#include "pipeline/perception.h"
#include "pipeline/scene_comparison.h"
#include "worldmodel/pose.h"
#include "worldmodel/scene_yaml.h"

namespace pickplace::apps {
namespace {

namespace fs = std::filesystem;
using worldmodel::OrientedBox;

void WriteBox(JsonWriter& j, const OrientedBox& b) {
  j.Value("centre", b.center());
  j.Value("size", b.size());
  j.Value("yaw", worldmodel::YawOf(b.pose()));
}

std::string WorldJson(const pipeline::PerceptionResult& r, const std::string& source) {
  const auto& w = r.world;
  JsonWriter j;
  j.BeginObject();
  j.Value("source", source);
  j.Value("frame", "base_link");
  if (w.table) {
    j.BeginObject("table");
    j.Value("height", w.table->height_m);
    j.BeginArray("front_edge");
    j.Value(nullptr, w.table->front_edge[0]);
    j.Value(nullptr, w.table->front_edge[1]);
    j.EndArray();
    j.BeginObject("extent");
    WriteBox(j, w.table->top);
    j.EndObject();
    j.EndObject();
  }
  if (w.cabinet) {
    j.BeginObject("cabinet");
    j.Value("centre", w.cabinet->X_base_cabinet.translation());
    j.Value("outer_size", w.cabinet->outer_size);
    j.Value("yaw", worldmodel::YawOf(w.cabinet->X_base_cabinet));
    j.BeginArray("parts");
    for (const auto& p : w.cabinet->parts) {
      j.BeginObject();
      j.Value("id", p.id);
      WriteBox(j, p.box);
      j.Value("measured", p.measured);
      j.Value("points", p.supporting_points);
      j.EndObject();
    }
    j.EndArray();
    j.EndObject();
  }
  j.BeginArray("horizontal_planes");
  for (const auto& pl : r.segmentation.planes) {
    j.BeginObject();
    j.Value("height", pl.height_m);
    j.Value("samples", pl.samples);
    j.Value("in_table_height_band", pl.in_height_band);
    j.EndObject();
  }
  j.EndArray();
  j.BeginArray("objects");
  for (const auto& o : w.objects) {
    j.BeginObject();
    j.Value("id", o.id);
    j.Value("shape", o.cylinder ? "cylinder" : "box");
    if (o.cylinder) {
      j.Value("centre", o.cylinder->center());
      j.Value("radius", o.cylinder->radius());
      j.Value("height", o.cylinder->height());
    } else {
      j.Value("centre", o.box.center());
    }
    j.Value("size", o.box.size());
    j.Value("yaw", worldmodel::YawOf(o.box.pose()));
    j.BeginArray("colour");
    for (int c : {o.colour.r, o.colour.g, o.colour.b}) j.Value(nullptr, c);
    j.EndArray();
    j.Value("support", o.support);
    j.Value("top_above_support", o.top_above_support_m);
    j.Value("points", o.points);
    j.EndObject();
  }
  j.EndArray();
  j.BeginObject("collision_map");
  j.Value("known_objects", w.collision_map.known_objects().size());
  j.Value("stereo_voxels", w.collision_map.stereo_voxel_count());
  j.Value("laser_cells", w.collision_map.laser_cell_count());
  j.Value("stereo_voxel_m", w.collision_map.params().stereo_voxel_m);
  j.Value("laser_resolution_m", w.collision_map.params().laser_resolution_m);
  j.EndObject();
  j.BeginArray("notes");
  for (const auto& n : w.notes) j.Value(nullptr, n);
  j.EndArray();
  j.BeginObject("timings_ms");
  j.Value("crop", r.timings.crop_ms);
  j.Value("segmentation", r.timings.segmentation_ms);
  j.Value("collision_map", r.timings.collision_map_ms);
  j.Value("total", r.timings.total_ms);
  j.EndObject();
  j.EndObject();
  return j.str();
}

void WriteDump(const worldmodel::CollisionMap& map, const std::string& path) {
  worldmodel::PointCloud cloud;
  std::vector<std::uint32_t> labels;
  for (const auto& d : map.DumpPoints(0.01)) {
    cloud.points.push_back(d.p_base.cast<float>());
    labels.push_back(static_cast<std::uint32_t>(d.layer));
  }
  cloud.width = static_cast<std::uint32_t>(cloud.points.size());
  cloud.height = 1;
  cloud.frame_id = "base_link";
  drivers::WriteLabelledPcd(cloud, labels, path);
}

}  // namespace

int RunProcess(const std::vector<std::string>& args) {
  ArgParser p(
      "process",
      "Builds the world model and the three-layer collision map from recorded clouds: a\n"
      "recording folder (as `simulate` writes), or a stereo and a laser PCD. Writes\n"
      "world.json, collision_map.pcd (PointXYZL, label = layer 1/2/3), laser.bt (OctoMap),\n"
      "collision_map.png and known_objects.png into the output folder.");
  p.AddPositional("RECORDING", "a recording folder (with manifest.yaml)", false);
  p.AddOption("stereo", "FILE", "a narrow-stereo PCD (instead of a recording)");
  p.AddOption("laser", "FILE", "an assembled laser-sweep PCD (with --stereo)");
  p.AddOption("out", "DIR", "output folder (created)", "out/process");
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

  pipeline::Perception perception;
  pipeline::PerceptionResult r;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (!quiet) std::cerr << "process: frame " << i + 1 << "/" << frames.size() << " ...\n";
    r = perception.Update(frames[i]);
  }
  const auto& w = r.world;

  std::ofstream(out / "world.json") << WorldJson(r, source);
  WriteDump(w.collision_map, (out / "collision_map.pcd").string());
  w.collision_map.WriteLaserOctree((out / "laser.bt").string());
  const Eigen::Vector3d look_at =
      w.table ? Eigen::Vector3d(w.table->front_edge[0].x() + 0.2,
                                0.5 * (w.table->front_edge[0].y() + w.table->front_edge[1].y()),
                                w.table->height_m)
              : Eigen::Vector3d(0.8, 0, 0.7);
  const drivers::PictureView view = drivers::ViewFromRobotSide(look_at);
  drivers::WriteCollisionMapPicture(w.collision_map, view, (out / "collision_map.png").string());
  std::vector<Eigen::Vector3d> stereo_base;
  std::vector<worldmodel::Rgb> colours;
  const auto& stereo = frames.back().stereo;
  for (std::size_t i = 0; i < stereo.size(); ++i) {
    if (!stereo.points[i].allFinite()) continue;
    stereo_base.push_back(stereo.PointInBase(i));
    if (stereo.has_colours()) colours.push_back(stereo.colours[i]);
  }
  drivers::WriteKnownObjectsPicture(w.collision_map.known_objects(), stereo_base, colours, view,
                                    (out / "known_objects.png").string());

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
