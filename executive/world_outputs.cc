#include "executive/world_outputs.h"

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "drivers/pcd/pcd_io.h"
#include "drivers/pictures/map_pictures.h"
#include "executive/json_writer.h"
#include "worldmodel/pose.h"

namespace pickplace::executive {
namespace {

namespace fs = std::filesystem;
using worldmodel::OrientedBox;

void WriteBox(JsonWriter& j, const OrientedBox& b) {
  j.Value("centre", b.center());
  j.Value("size", b.size());
  j.Value("yaw", worldmodel::YawOf(b.pose()));
}

}  // namespace

std::string WorldJson(const pipeline::PerceptionResult& r, const std::string& source,
                      const Profile* profile) {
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
  if (profile) WriteProfileJson(j, "profile", *profile);
  j.EndObject();
  return j.str();
}

void WriteCollisionMapPcd(const worldmodel::CollisionMap& map, const std::string& path) {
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

void WriteWorldOutputs(const pipeline::PerceptionResult& r, const worldmodel::PointCloud& stereo,
                       const std::string& source, const std::string& out_dir,
                       const Profile* profile) {
  const fs::path out = out_dir;
  const auto& w = r.world;
  {
    std::ofstream json(out / "world.json");
    json << WorldJson(r, source, profile);
    if (!json) throw std::runtime_error((out / "world.json").string() + ": cannot write");
  }
  WriteCollisionMapPcd(w.collision_map, (out / "collision_map.pcd").string());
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
  for (std::size_t i = 0; i < stereo.size(); ++i) {
    if (!stereo.points[i].allFinite()) continue;
    stereo_base.push_back(stereo.PointInBase(i));
    if (stereo.has_colours()) colours.push_back(stereo.colours[i]);
  }
  drivers::WriteKnownObjectsPicture(w.collision_map.known_objects(), stereo_base, colours, view,
                                    (out / "known_objects.png").string());
}

}  // namespace pickplace::executive
