#include "worldmodel/scene_yaml.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "worldmodel/pose.h"
#include "worldmodel/scene_yaml_text.h"
#include "worldmodel/scene_yaml_validate.h"

namespace pickplace::worldmodel {
namespace {

using scene_yaml::Excerpt;
using scene_yaml::Index;
using scene_yaml::Join;
using scene_yaml::JoinKeys;
using scene_yaml::kColourExpected;
using scene_yaml::kPoseExpected;
using scene_yaml::kPositiveExpected;
using scene_yaml::kRpyExpected;
using scene_yaml::kSizeExpected;
using scene_yaml::kXyzExpected;
using scene_yaml::MarkMap;
using scene_yaml::MarkSuffix;

// ---------------------------------------------------------------------------------------------
// Parsing: structure, types and per-field values. Checks that span fields live in
// scene_yaml_validate.cc.

class Parser {
 public:
  explicit Parser(const std::string& origin) : origin_(origin) {}

  Scene ParseRoot(const YAML::Node& root);
  const MarkMap& marks() const { return marks_; }

 private:
  [[noreturn]] void Fail(const std::string& path, const YAML::Node& node,
                         const std::string& expected) const {
    throw SceneError(origin_ + ": " + path + ": expected " + expected + ", got " + Excerpt(node) +
                     MarkSuffix(node.Mark()));
  }

  void ExpectMap(const YAML::Node& node, const std::string& path,
                 const std::string& expected) const {
    if (!node.IsMap()) Fail(path, node, expected);
  }

  // Rejects keys outside `allowed` (typos such as `colur`) and keys given twice.
  void CheckKeys(const YAML::Node& map, const std::string& path,
                 const std::vector<std::string>& allowed, const std::string& what) const {
    std::set<std::string> seen;
    for (auto it = map.begin(); it != map.end(); ++it) {
      if (!it->first.IsScalar()) {
        Fail(path.empty() ? "top level" : path, it->first,
             "a plain key (one of " + JoinKeys(allowed) + ")");
      }
      const std::string key = it->first.Scalar();
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        throw SceneError(origin_ + ": " + Join(path, key) + ": unknown key; expected one of " +
                         JoinKeys(allowed) + " in " + what + MarkSuffix(it->first.Mark()));
      }
      if (!seen.insert(key).second) {
        throw SceneError(origin_ + ": " + Join(path, key) +
                         ": given twice; expected each key once" + MarkSuffix(it->first.Mark()));
      }
    }
  }

  YAML::Node Required(const YAML::Node& map, const std::string& path, const std::string& key,
                      const std::string& expected) const {
    const YAML::Node node = map[key];
    if (!node.IsDefined()) {
      const YAML::Mark mark = map.Mark();
      const std::string where =
          mark.line < 0 ? ""
                        : " (in the map starting at line " + std::to_string(mark.line + 1) + ")";
      throw SceneError(origin_ + ": " + Join(path, key) + ": missing; expected " + expected +
                       where);
    }
    return node;
  }

  void Record(const std::string& path, const YAML::Node& node) { marks_[path] = node.Mark(); }

  // A plain (unquoted) scalar that converts to T.
  template <typename T>
  std::optional<T> Convert(const YAML::Node& node) const {
    if (!node.IsScalar() || node.Tag() == "!") return std::nullopt;
    try {
      return node.as<T>();
    } catch (const YAML::Exception&) {
      return std::nullopt;
    }
  }

  double Number(const YAML::Node& node, const std::string& path,
                const std::string& expected = "a finite number") {
    const std::optional<double> value = Convert<double>(node);
    if (!value || !std::isfinite(*value)) Fail(path, node, expected);
    Record(path, node);
    return *value;
  }

  double Positive(const YAML::Node& node, const std::string& path) {
    const double value = Number(node, path, kPositiveExpected);
    if (!(value > 0.0)) Fail(path, node, kPositiveExpected);
    return value;
  }

  bool Bool(const YAML::Node& node, const std::string& path) {
    const std::optional<bool> value = Convert<bool>(node);
    if (!value) Fail(path, node, "true or false");
    Record(path, node);
    return *value;
  }

  std::string String(const YAML::Node& node, const std::string& path, const std::string& expected) {
    if (!node.IsScalar() || node.Scalar().empty()) Fail(path, node, expected);
    Record(path, node);
    return node.Scalar();
  }

  // Three finite numbers; all positive when `positive`. The message names the whole list.
  Eigen::Vector3d Vector3(const YAML::Node& node, const std::string& path,
                          const std::string& expected, bool positive) {
    if (!node.IsSequence() || node.size() != 3) Fail(path, node, expected);
    Eigen::Vector3d v;
    for (std::size_t i = 0; i < 3; ++i) {
      const std::optional<double> value = Convert<double>(node[i]);
      if (!value || !std::isfinite(*value) || (positive && !(*value > 0.0))) {
        Fail(path, node, expected);
      }
      v[static_cast<Eigen::Index>(i)] = *value;
    }
    Record(path, node);
    return v;
  }

  Eigen::Isometry3d Pose(const YAML::Node& node, const std::string& path) {
    ExpectMap(node, path, kPoseExpected);
    CheckKeys(node, path, {"xyz", "rpy"}, "a pose");
    const Eigen::Vector3d xyz =
        Vector3(Required(node, path, "xyz", kXyzExpected), Join(path, "xyz"), kXyzExpected, false);
    Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
    if (const YAML::Node r = node["rpy"]) rpy = Vector3(r, Join(path, "rpy"), kRpyExpected, false);
    Record(path, node);
    return MakePose(xyz, rpy);
  }

  Rgb Colour(const YAML::Node& node, const std::string& path) {
    if (!node.IsSequence() || node.size() != 3) Fail(path, node, kColourExpected);
    std::array<std::uint8_t, 3> c{};
    for (std::size_t i = 0; i < 3; ++i) {
      const std::optional<long long> value = Convert<long long>(node[i]);
      if (!value || *value < 0 || *value > 255) Fail(path, node, kColourExpected);
      c[i] = static_cast<std::uint8_t>(*value);
    }
    Record(path, node);
    return Rgb{c[0], c[1], c[2]};
  }

  template <std::size_t N>
  std::array<double, N> Numbers(const YAML::Node& node, const std::string& path,
                                const std::string& expected) {
    if (!node.IsSequence() || node.size() != N) Fail(path, node, expected);
    std::array<double, N> values{};
    for (std::size_t i = 0; i < N; ++i) values[i] = Number(node[i], Index(path, i), expected);
    Record(path, node);
    return values;
  }

  TableSpec Table(const YAML::Node& node, const std::string& path);
  CabinetSpec Cabinet(const YAML::Node& node, const std::string& path);
  SceneObject Object(const YAML::Node& node, const std::string& path);
  Region ParseRegion(const YAML::Node& node, const std::string& path);
  RobotSpec Robot(const YAML::Node& node, const std::string& path);

  std::string origin_;
  MarkMap marks_;
};

Scene Parser::ParseRoot(const YAML::Node& root) {
  static const std::vector<std::string> kKeys = {"name",    "table",   "cabinet",
                                                 "objects", "regions", "robot"};
  if (!root.IsMap()) {
    throw SceneError(origin_ + ": top level: expected a map with keys " + JoinKeys(kKeys) +
                     ", got " + (root.IsNull() ? "an empty document" : Excerpt(root)) +
                     MarkSuffix(root.Mark()));
  }
  CheckKeys(root, "", kKeys, "the top level");
  Scene scene;
  scene.name = String(Required(root, "", "name", "a non-empty scene name"), "name",
                      "a non-empty scene name");
  scene.table = Table(Required(root, "", "table", "a map {pose, size, ...}"), "table");
  if (const YAML::Node c = root["cabinet"]) scene.cabinet = Cabinet(c, "cabinet");

  const std::string kObjectsExpected = "a list of objects (may be empty: [])";
  const YAML::Node objects = Required(root, "", "objects", kObjectsExpected);
  if (!objects.IsSequence()) Fail("objects", objects, kObjectsExpected);
  for (std::size_t i = 0; i < objects.size(); ++i) {
    scene.objects.push_back(Object(objects[i], Index("objects", i)));
  }

  if (const YAML::Node regions = root["regions"]) {
    if (!regions.IsSequence()) Fail("regions", regions, "a list of regions (may be empty: [])");
    for (std::size_t i = 0; i < regions.size(); ++i) {
      scene.regions.push_back(ParseRegion(regions[i], Index("regions", i)));
    }
  }
  scene.robot = Robot(Required(root, "", "robot", "a map {base, torso, head, ...}"), "robot");
  return scene;
}

TableSpec Parser::Table(const YAML::Node& node, const std::string& path) {
  ExpectMap(node, path, "a map {pose, size, leg_width, colour}");
  CheckKeys(node, path, {"pose", "size", "leg_width", "colour"}, "table");
  TableSpec table;
  table.X_world_table = Pose(Required(node, path, "pose", kPoseExpected), Join(path, "pose"));
  table.size =
      Vector3(Required(node, path, "size", kSizeExpected), Join(path, "size"), kSizeExpected, true);
  if (const YAML::Node n = node["leg_width"])
    table.leg_width_m = Positive(n, Join(path, "leg_width"));
  if (const YAML::Node n = node["colour"]) table.colour = Colour(n, Join(path, "colour"));
  return table;
}

CabinetSpec Parser::Cabinet(const YAML::Node& node, const std::string& path) {
  ExpectMap(node, path, "a map {pose, outer_size, wall_thickness, shelf_heights, back, colour}");
  CheckKeys(node, path, {"pose", "outer_size", "wall_thickness", "shelf_heights", "back", "colour"},
            "cabinet");
  CabinetSpec cabinet;
  cabinet.X_world_cabinet = Pose(Required(node, path, "pose", kPoseExpected), Join(path, "pose"));
  cabinet.outer_size = Vector3(Required(node, path, "outer_size", kSizeExpected),
                               Join(path, "outer_size"), kSizeExpected, true);
  cabinet.wall_thickness_m = Positive(Required(node, path, "wall_thickness", kPositiveExpected),
                                      Join(path, "wall_thickness"));
  const std::string kShelvesExpected = "a list of shelf heights (finite numbers, may be empty)";
  const std::string shelves_path = Join(path, "shelf_heights");
  const YAML::Node shelves = Required(node, path, "shelf_heights", kShelvesExpected);
  if (!shelves.IsSequence()) Fail(shelves_path, shelves, kShelvesExpected);
  cabinet.shelf_heights_m.clear();
  for (std::size_t i = 0; i < shelves.size(); ++i) {
    cabinet.shelf_heights_m.push_back(Number(shelves[i], Index(shelves_path, i)));
  }
  Record(shelves_path, shelves);
  if (const YAML::Node n = node["back"]) cabinet.has_back = Bool(n, Join(path, "back"));
  if (const YAML::Node n = node["colour"]) cabinet.colour = Colour(n, Join(path, "colour"));
  return cabinet;
}

SceneObject Parser::Object(const YAML::Node& node, const std::string& path) {
  const std::vector<std::string> kCommon = {"id", "name", "shape", "pose", "colour", "movable"};
  std::vector<std::string> all = kCommon;
  for (const char* k : {"size", "radius", "height"}) all.push_back(k);
  ExpectMap(node, path, "an object {id, shape, pose, colour, ...}");
  CheckKeys(node, path, all, "an object");

  const std::string id =
      String(Required(node, path, "id", "a non-empty id"), Join(path, "id"), "a non-empty id");
  const std::string kShapeExpected = "box or cylinder";
  const std::string shape_path = Join(path, "shape");
  const YAML::Node shape_node = Required(node, path, "shape", kShapeExpected);
  const std::string shape_name = String(shape_node, shape_path, kShapeExpected);
  if (shape_name != "box" && shape_name != "cylinder") Fail(shape_path, shape_node, kShapeExpected);
  std::vector<std::string> allowed = kCommon;
  if (shape_name == "box") {
    allowed.push_back("size");
  } else {
    allowed.push_back("radius");
    allowed.push_back("height");
  }
  CheckKeys(node, path, allowed, "a " + shape_name);

  const Eigen::Isometry3d X_world_shape =
      Pose(Required(node, path, "pose", kPoseExpected), Join(path, "pose"));
  std::optional<Shape> shape;
  try {
    if (shape_name == "box") {
      const Eigen::Vector3d size = Vector3(Required(node, path, "size", kSizeExpected),
                                           Join(path, "size"), kSizeExpected, true);
      shape = OrientedBox(X_world_shape, 0.5 * size);
    } else {
      const double radius =
          Positive(Required(node, path, "radius", kPositiveExpected), Join(path, "radius"));
      const double height =
          Positive(Required(node, path, "height", kPositiveExpected), Join(path, "height"));
      shape = Cylinder(X_world_shape, radius, height);
    }
  } catch (const std::invalid_argument& e) {
    Fail(path, node, "a valid " + shape_name + " (" + e.what() + ")");
  }
  const Rgb colour = Colour(Required(node, path, "colour", kColourExpected), Join(path, "colour"));
  std::string name = id;
  if (const YAML::Node n = node["name"]) name = String(n, Join(path, "name"), "a non-empty name");
  bool movable = true;
  if (const YAML::Node n = node["movable"]) movable = Bool(n, Join(path, "movable"));
  Record(path, node);
  return SceneObject{id, name, *shape, colour, movable};
}

Region Parser::ParseRegion(const YAML::Node& node, const std::string& path) {
  ExpectMap(node, path, "a region {name, kind, pose, size}");
  CheckKeys(node, path, {"name", "kind", "pose", "size"}, "a region");
  const std::string name = String(Required(node, path, "name", "a non-empty name"),
                                  Join(path, "name"), "a non-empty name");
  RegionKind kind = RegionKind::kOther;
  if (const YAML::Node n = node["kind"]) {
    const std::string kKindExpected = "goal, parking or other";
    const std::string text = String(n, Join(path, "kind"), kKindExpected);
    if (text == "goal") {
      kind = RegionKind::kGoal;
    } else if (text == "parking") {
      kind = RegionKind::kParking;
    } else if (text != "other") {
      Fail(Join(path, "kind"), n, kKindExpected);
    }
  }
  const Eigen::Isometry3d X_world_region =
      Pose(Required(node, path, "pose", kPoseExpected), Join(path, "pose"));
  const Eigen::Vector3d size =
      Vector3(Required(node, path, "size", kSizeExpected), Join(path, "size"), kSizeExpected, true);
  Record(path, node);
  try {
    return Region{name, kind, OrientedBox(X_world_region, 0.5 * size)};
  } catch (const std::invalid_argument& e) {
    Fail(path, node, std::string("a valid region box (") + e.what() + ")");
  }
}

RobotSpec Parser::Robot(const YAML::Node& node, const std::string& path) {
  ExpectMap(node, path, "a map {base, torso, head, right_arm, left_arm, right_gripper}");
  CheckKeys(node, path, {"base", "torso", "head", "right_arm", "left_arm", "right_gripper"},
            "robot");
  RobotSpec robot;
  robot.X_world_footprint = Pose(Required(node, path, "base", kPoseExpected), Join(path, "base"));
  robot.torso_m = Number(Required(node, path, "torso", "a finite number"), Join(path, "torso"));
  const std::string head_path = Join(path, "head");
  const YAML::Node head = Required(node, path, "head", "a map {pan, tilt}");
  ExpectMap(head, head_path, "a map {pan, tilt}");
  CheckKeys(head, head_path, {"pan", "tilt"}, "robot.head");
  robot.head_pan =
      Number(Required(head, head_path, "pan", "a finite number"), Join(head_path, "pan"));
  robot.head_tilt =
      Number(Required(head, head_path, "tilt", "a finite number"), Join(head_path, "tilt"));
  const std::string kArmExpected = "7 finite numbers (joint angles, shoulder pan to wrist roll)";
  if (const YAML::Node n = node["right_arm"]) {
    robot.right_arm = Numbers<7>(n, Join(path, "right_arm"), kArmExpected);
  }
  if (const YAML::Node n = node["left_arm"]) {
    robot.left_arm = Numbers<7>(n, Join(path, "left_arm"), kArmExpected);
  }
  if (const YAML::Node n = node["right_gripper"]) {
    robot.right_gripper_m = Number(n, Join(path, "right_gripper"));
  }
  return robot;
}

}  // namespace

Scene ParseScene(const std::string& yaml_text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw SceneError(origin + ": YAML syntax error at line " + std::to_string(e.mark.line + 1) +
                     ", column " + std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  Parser parser(origin);
  Scene scene;
  try {
    scene = parser.ParseRoot(root);
  } catch (const YAML::Exception& e) {
    // Every conversion above is checked; this only guards against yaml-cpp surprises.
    throw SceneError(origin + ": cannot read the scene: " + e.what());
  }
  scene_yaml::Validate(scene, origin, &parser.marks());
  return scene;
}

Scene LoadScene(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw SceneError(path + ": no such scene file");
  }
  if (std::filesystem::is_directory(path, ec)) {
    throw SceneError(path + ": is a directory; expected a scene file (.yaml)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw SceneError(path + ": cannot open the scene file (" + std::strerror(errno) + ")");
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw SceneError(path + ": cannot read the scene file");
  return ParseScene(text.str(), path);
}

}  // namespace pickplace::worldmodel
