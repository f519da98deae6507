#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>

#include <yaml-cpp/yaml.h>

#include "worldmodel/pose.h"
#include "worldmodel/scene_yaml.h"
#include "worldmodel/scene_yaml_text.h"

namespace pickplace::worldmodel {
namespace {

using scene_yaml::FormatNumber;

void EmitNumber(YAML::Emitter& out, double x) { out << FormatNumber(x); }

void EmitVector(YAML::Emitter& out, const Eigen::Vector3d& v) {
  out << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < 3; ++i) EmitNumber(out, v[i]);
  out << YAML::EndSeq;
}

void EmitPose(YAML::Emitter& out, const Eigen::Isometry3d& X) {
  out << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "xyz" << YAML::Value;
  EmitVector(out, X.translation());
  if (!X.linear().isIdentity(0.0)) {
    const Eigen::Vector3d rpy = RpyFromRotation(X.linear());
    // 15 significant digits hide the last-bit noise of atan2 (0.30000000000000004) and still
    // reproduce the rotation to about 1e-15.
    out << YAML::Key << "rpy" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (int i = 0; i < 3; ++i) out << FormatNumber(rpy[i], 15);
    out << YAML::EndSeq;
  }
  out << YAML::EndMap;
}

void EmitColour(YAML::Emitter& out, const Rgb& c) {
  out << YAML::Flow << YAML::BeginSeq << static_cast<int>(c.r) << static_cast<int>(c.g)
      << static_cast<int>(c.b) << YAML::EndSeq;
}

template <std::size_t N>
void EmitNumbers(YAML::Emitter& out, const std::array<double, N>& values) {
  out << YAML::Flow << YAML::BeginSeq;
  for (double v : values) EmitNumber(out, v);
  out << YAML::EndSeq;
}

}  // namespace

std::string SceneToYaml(const Scene& scene) {
  using YAML::BeginMap;
  using YAML::BeginSeq;
  using YAML::EndMap;
  using YAML::EndSeq;
  using YAML::Key;
  using YAML::Value;
  YAML::Emitter out;
  out << YAML::Comment("pickplace scene; format: docs/scene_format.md") << BeginMap;
  out << Key << "name" << Value << scene.name;

  const TableSpec& table = scene.table;
  out << Key << "table" << Value << BeginMap;
  out << Key << "pose" << Value;
  EmitPose(out, table.X_world_table);
  out << Key << "size" << Value;
  EmitVector(out, table.size);
  out << Key << "leg_width" << Value;
  EmitNumber(out, table.leg_width_m);
  out << Key << "colour" << Value;
  EmitColour(out, table.colour);
  out << EndMap;

  if (scene.cabinet) {
    const CabinetSpec& cabinet = *scene.cabinet;
    out << Key << "cabinet" << Value << BeginMap;
    out << Key << "pose" << Value;
    EmitPose(out, cabinet.X_world_cabinet);
    out << Key << "outer_size" << Value;
    EmitVector(out, cabinet.outer_size);
    out << Key << "wall_thickness" << Value;
    EmitNumber(out, cabinet.wall_thickness_m);
    out << Key << "shelf_heights" << Value << YAML::Flow << BeginSeq;
    for (double s : cabinet.shelf_heights_m) EmitNumber(out, s);
    out << EndSeq;
    out << Key << "back" << Value << cabinet.has_back;
    out << Key << "colour" << Value;
    EmitColour(out, cabinet.colour);
    out << EndMap;
  }

  out << Key << "objects" << Value;
  if (scene.objects.empty()) out << YAML::Flow;
  out << BeginSeq;
  for (const SceneObject& o : scene.objects) {
    out << BeginMap;
    out << Key << "id" << Value << o.id;
    out << Key << "name" << Value << o.name;
    out << Key << "shape" << Value << ShapeKindName(o.shape);
    if (const auto* box = std::get_if<OrientedBox>(&o.shape)) {
      out << Key << "size" << Value;
      EmitVector(out, box->size());
    } else if (const auto* cylinder = std::get_if<Cylinder>(&o.shape)) {
      out << Key << "radius" << Value;
      EmitNumber(out, cylinder->radius());
      out << Key << "height" << Value;
      EmitNumber(out, cylinder->height());
    }
    out << Key << "pose" << Value;
    EmitPose(out, PoseOf(o.shape));
    out << Key << "colour" << Value;
    EmitColour(out, o.colour);
    out << Key << "movable" << Value << o.movable;
    out << EndMap;
  }
  out << EndSeq;

  out << Key << "regions" << Value;
  if (scene.regions.empty()) out << YAML::Flow;
  out << BeginSeq;
  for (const Region& r : scene.regions) {
    out << BeginMap;
    out << Key << "name" << Value << r.name;
    out << Key << "kind" << Value << RegionKindName(r.kind);
    out << Key << "pose" << Value;
    EmitPose(out, r.box.pose());
    out << Key << "size" << Value;
    EmitVector(out, r.box.size());
    out << EndMap;
  }
  out << EndSeq;

  const RobotSpec& robot = scene.robot;
  out << Key << "robot" << Value << BeginMap;
  out << Key << "base" << Value;
  EmitPose(out, robot.X_world_footprint);
  out << Key << "torso" << Value;
  EmitNumber(out, robot.torso_m);
  out << Key << "head" << Value << YAML::Flow << BeginMap;
  out << Key << "pan" << Value;
  EmitNumber(out, robot.head_pan);
  out << Key << "tilt" << Value;
  EmitNumber(out, robot.head_tilt);
  out << EndMap;
  out << Key << "right_arm" << Value;
  EmitNumbers(out, robot.right_arm);
  out << Key << "left_arm" << Value;
  EmitNumbers(out, robot.left_arm);
  out << Key << "right_gripper" << Value;
  EmitNumber(out, robot.right_gripper_m);
  out << EndMap;

  out << EndMap;
  if (!out.good()) throw SceneError("cannot write the scene as YAML: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

void SaveScene(const Scene& scene, const std::string& path) {
  const std::string text = SceneToYaml(scene);
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) {
    throw SceneError(path + ": cannot write the scene file (" + std::strerror(errno) + ")");
  }
  file << text;
  file.close();
  if (!file) throw SceneError(path + ": cannot write the scene file (write failed)");
}

}  // namespace pickplace::worldmodel
