#include "worldmodel/scene_yaml.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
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

#include "worldmodel/overlap.h"
#include "worldmodel/pose.h"
#include "worldmodel/robot/pr2_model.h"

namespace pickplace::worldmodel {
namespace {

// Each solid is shrunk by this much before the overlap test, so two solids are rejected only
// when they interpenetrate by more than twice this (1 mm): resting contact and rounding pass.
constexpr double kContactMargin_m = 0.0005;
constexpr double kAllowedPenetration_m = 2 * kContactMargin_m;
// Joint values are compared with this slack so that a value written at a limit stays valid.
constexpr double kLimitSlack = 1e-9;
// Longest "got ..." excerpt quoted in a message.
constexpr std::size_t kMaxExcerpt = 80;

constexpr const char* kPoseExpected = "a pose {xyz: [x, y, z], rpy: [roll, pitch, yaw]}";
constexpr const char* kXyzExpected = "3 finite numbers [x, y, z]";
constexpr const char* kRpyExpected = "3 finite numbers [roll, pitch, yaw]";
constexpr const char* kSizeExpected = "3 positive numbers";
constexpr const char* kColourExpected = "3 integers 0..255 [r, g, b]";
constexpr const char* kPositiveExpected = "a positive number";

// Where each field of a parsed file was, so that checks made after parsing can name the line.
using MarkMap = std::map<std::string, YAML::Mark>;

std::string Join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string Index(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

// Shortest text that reads back to the same double; YAML spellings for the non-finite values.
std::string FormatNumber(double x, int significant_digits = 0) {
  if (std::isnan(x)) return ".nan";
  if (std::isinf(x)) return x > 0 ? ".inf" : "-.inf";
  if (x == 0.0) x = 0.0;  // no "-0"
  char buf[64];
  const auto result =
      significant_digits > 0
          ? std::to_chars(buf, buf + sizeof(buf), x, std::chars_format::general, significant_digits)
          : std::to_chars(buf, buf + sizeof(buf), x);
  return std::string(buf, result.ptr);
}

std::string FormatMillimetres(double metres) {
  char buf[64];
  const auto result =
      std::to_chars(buf, buf + sizeof(buf), metres * 1000.0, std::chars_format::fixed, 1);
  return std::string(buf, result.ptr) + " mm";
}

std::string FormatVector(const Eigen::Vector3d& v) {
  return "[" + FormatNumber(v.x()) + ", " + FormatNumber(v.y()) + ", " + FormatNumber(v.z()) + "]";
}

std::string MarkSuffix(const YAML::Mark& mark) {
  if (mark.line < 0) return "";
  return " (line " + std::to_string(mark.line + 1) + ", column " + std::to_string(mark.column + 1) +
         ")";
}

// What the user wrote, for "got ..." in messages; quoted scalars keep their quotes because a
// quoted "0.5" is a string, not a number.
std::string Excerpt(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  std::string text;
  if (node.IsScalar()) {
    text = node.Tag() == "!" ? "\"" + node.Scalar() + "\"" : node.Scalar();
  } else {
    YAML::Emitter emitter;
    emitter.SetSeqFormat(YAML::Flow);
    emitter.SetMapFormat(YAML::Flow);
    emitter << node;
    text = emitter.c_str();
  }
  std::replace(text.begin(), text.end(), '\n', ' ');
  if (text.size() > kMaxExcerpt) text = text.substr(0, kMaxExcerpt - 3) + "...";
  return text;
}

std::string JoinKeys(const std::vector<std::string>& keys) {
  std::string out;
  for (const auto& k : keys) out += (out.empty() ? "" : ", ") + k;
  return out;
}

// ---------------------------------------------------------------------------------------------
// Parsing: structure, types and per-field values. Checks that span fields live in Validator.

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

// ---------------------------------------------------------------------------------------------
// Validation: rules that hold for scenes from files and scenes built in code alike.

class Validator {
 public:
  Validator(const std::string& origin, const MarkMap* marks) : origin_(origin), marks_(marks) {}

  void Validate(const Scene& scene);

 private:
  [[noreturn]] void Fail(const std::string& path, const std::string& expected,
                         const std::string& got) const {
    std::string suffix;
    // A field set by default has no mark of its own; the nearest enclosing field's line helps.
    for (std::string p = path; marks_ != nullptr && !p.empty();) {
      const auto it = marks_->find(p);
      if (it != marks_->end()) {
        suffix = MarkSuffix(it->second);
        break;
      }
      const std::size_t cut = p.find_last_of(".[");
      p = cut == std::string::npos ? "" : p.substr(0, cut);
    }
    throw SceneError(origin_ + ": " + path + ": expected " + expected + ", got " + got + suffix);
  }

  void CheckPose(const Eigen::Isometry3d& X, const std::string& path) const {
    if (!IsRigidTransform(X)) {
      Fail(path, "a rigid pose (finite, rotation orthonormal)", "a non-rigid transform");
    }
  }

  void CheckPositive(const Eigen::Vector3d& v, const std::string& path) const {
    if (!v.allFinite() || !(v.minCoeff() > 0.0)) Fail(path, kSizeExpected, FormatVector(v));
  }

  void CheckPositive(double x, const std::string& path) const {
    if (!std::isfinite(x) || !(x > 0.0)) Fail(path, kPositiveExpected, FormatNumber(x));
  }

  void CheckRange(double x, double lower, double upper, const std::string& path,
                  const std::string& what) const {
    if (!std::isfinite(x) || x < lower - kLimitSlack || x > upper + kLimitSlack) {
      Fail(path, what + " within " + FormatNumber(lower) + " .. " + FormatNumber(upper),
           FormatNumber(x));
    }
  }

  void CheckArm(const std::array<double, 7>& values, const std::array<JointSpec, 7>& joints,
                const std::string& path) const {
    for (std::size_t i = 0; i < 7; ++i) {
      const std::string joint_path = Index(path, i);
      if (!std::isfinite(values[i])) {
        Fail(joint_path, std::string("a finite angle for ") + joints[i].name,
             FormatNumber(values[i]));
      }
      if (!WithinLimits(joints[i], values[i], kLimitSlack)) {
        CheckRange(values[i], joints[i].lower, joints[i].upper, joint_path,
                   std::string(joints[i].name) + " (radians)");
      }
    }
  }

  void CheckTable(const TableSpec& table) const;
  void CheckCabinet(const CabinetSpec& cabinet) const;
  void CheckObjects(const Scene& scene, const std::set<std::string>& fixed_ids) const;
  void CheckRegions(const Scene& scene) const;
  void CheckRobot(const RobotSpec& robot) const;
  void CheckOverlaps(const Scene& scene, std::size_t table_count, std::size_t cabinet_count) const;

  std::string origin_;
  const MarkMap* marks_;
};

// scene.cc's solid builders start their messages with the part they name ("table: ..."); the
// SceneError adds the origin and the part again, so the builder's copy is dropped.
std::string WithoutPrefix(const std::string& message, const std::string& prefix) {
  return message.rfind(prefix, 0) == 0 ? message.substr(prefix.size()) : message;
}

void Validator::CheckTable(const TableSpec& table) const {
  CheckPose(table.X_world_table, "table.pose");
  CheckPositive(table.size, "table.size");
  CheckPositive(table.leg_width_m, "table.leg_width");
  // The same rules TableSolids enforces, checked here first to name the field.
  if (table.X_world_table.linear().col(2).z() < 1.0 - 1e-9) {
    Fail("table.pose.rpy", "a level table top (roll = pitch = 0)",
         FormatVector(RpyFromRotation(table.X_world_table.linear())));
  }
  const double z = table.X_world_table.translation().z();
  if (!(z - 0.5 * table.size.z() > 0.0)) {
    Fail("table.pose.xyz",
         "the top's underside above the floor (z > thickness / 2 = " +
             FormatNumber(0.5 * table.size.z()) + ")",
         "z = " + FormatNumber(z));
  }
  if (table.leg_width_m > table.size.x() || table.leg_width_m > table.size.y()) {
    Fail("table.leg_width",
         "a leg width that fits under the top (at most " +
             FormatNumber(std::min(table.size.x(), table.size.y())) + ")",
         FormatNumber(table.leg_width_m));
  }
}

void Validator::CheckCabinet(const CabinetSpec& cabinet) const {
  CheckPose(cabinet.X_world_cabinet, "cabinet.pose");
  CheckPositive(cabinet.outer_size, "cabinet.outer_size");
  CheckPositive(cabinet.wall_thickness_m, "cabinet.wall_thickness");
  const double t = cabinet.wall_thickness_m;
  const double h = cabinet.outer_size.z();
  // The rule CabinetSolids enforces, checked here first to name the field: two walls across the
  // width and the height (one across the depth, two with a back) must leave room inside.
  const Eigen::Vector3d& outer = cabinet.outer_size;
  const double max_wall =
      std::min({0.5 * outer.y(), 0.5 * outer.z(), cabinet.has_back ? 0.5 * outer.x() : outer.x()});
  if (!(t < max_wall)) {
    Fail("cabinet.wall_thickness",
         "walls that leave room inside: thinner than " + FormatNumber(max_wall) +
             " for outer_size " + FormatVector(outer),
         FormatNumber(t));
  }
  for (std::size_t i = 0; i < cabinet.shelf_heights_m.size(); ++i) {
    const double s = cabinet.shelf_heights_m[i];
    if (!std::isfinite(s) || s < t || s > h - t) {
      Fail(Index("cabinet.shelf_heights", i),
           "a shelf top between the wall thickness and the top's underside (" + FormatNumber(t) +
               " .. " + FormatNumber(h - t) + ")",
           FormatNumber(s));
    }
  }
}

void Validator::CheckObjects(const Scene& scene, const std::set<std::string>& fixed_ids) const {
  std::map<std::string, std::size_t> first_index;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& o = scene.objects[i];
    const std::string path = Index("objects", i);
    if (o.id.empty()) Fail(path + ".id", "a non-empty id", "an empty id");
    if (o.name.empty()) Fail(path + ".name", "a non-empty name", "an empty name");
    const auto [it, inserted] = first_index.emplace(o.id, i);
    if (!inserted) {
      Fail(path + ".id", "a unique id",
           "\"" + o.id + "\", the id of " + Index("objects", it->second));
    }
    if (fixed_ids.count(o.id) != 0) {
      Fail(path + ".id", "an id that no table or cabinet part uses", "\"" + o.id + "\"");
    }
    CheckPose(PoseOf(o.shape), path + ".pose");
    if (const auto* box = std::get_if<OrientedBox>(&o.shape)) {
      CheckPositive(box->size(), path + ".size");
    } else if (const auto* cylinder = std::get_if<Cylinder>(&o.shape)) {
      CheckPositive(cylinder->radius(), path + ".radius");
      CheckPositive(cylinder->height(), path + ".height");
    }
  }
}

void Validator::CheckRegions(const Scene& scene) const {
  std::map<std::string, std::size_t> first_index;
  for (std::size_t i = 0; i < scene.regions.size(); ++i) {
    const Region& r = scene.regions[i];
    const std::string path = Index("regions", i);
    if (r.name.empty()) Fail(path + ".name", "a non-empty name", "an empty name");
    const auto [it, inserted] = first_index.emplace(r.name, i);
    if (!inserted) {
      Fail(path + ".name", "a unique name",
           "\"" + r.name + "\", the name of " + Index("regions", it->second));
    }
    CheckPose(r.box.pose(), path + ".pose");
    CheckPositive(r.box.size(), path + ".size");
  }
}

void Validator::CheckRobot(const RobotSpec& robot) const {
  CheckPose(robot.X_world_footprint, "robot.base");
  CheckRange(robot.torso_m, kTorsoMin, kTorsoMax, "robot.torso", "torso_lift_joint (metres)");
  CheckRange(robot.head_pan, -kHeadPanLimit, kHeadPanLimit, "robot.head.pan",
             "head_pan_joint (radians)");
  CheckRange(robot.head_tilt, kHeadTiltMin, kHeadTiltMax, "robot.head.tilt",
             "head_tilt_joint (radians)");
  CheckArm(robot.right_arm, Pr2RightArmJoints(), "robot.right_arm");
  CheckArm(robot.left_arm, Pr2LeftArmJoints(), "robot.left_arm");
  CheckRange(robot.right_gripper_m, 0.0, kGripperMaxOpening, "robot.right_gripper",
             "a gripper opening (metres)");
}

// How deep two overlapping solids interpenetrate, approximately: both are shrunk by the same
// margin until they separate; for face contact the depth is twice that margin. nullopt when they
// still overlap once shrunk to nothing (one inside the other).
std::optional<double> ApproximateDepth(const Shape& a, const Shape& b) {
  double lo = kContactMargin_m;  // still overlapping at lo
  double hi = 1.0;
  if (Overlaps(Shrunk(a, hi), Shrunk(b, hi), 0.0)) return std::nullopt;
  for (int i = 0; i < 40 && hi - lo > 1e-6; ++i) {
    const double mid = 0.5 * (lo + hi);
    (Overlaps(Shrunk(a, mid), Shrunk(b, mid), 0.0) ? lo : hi) = mid;
  }
  return 2.0 * hi;
}

void Validator::CheckOverlaps(const Scene& scene, std::size_t table_count,
                              std::size_t cabinet_count) const {
  const std::vector<Solid> solids = SceneSolids(scene);
  const std::size_t fixed_count = table_count + cabinet_count;
  std::vector<Shape> shrunk;
  shrunk.reserve(solids.size());
  for (const Solid& s : solids) shrunk.push_back(Shrunk(s.shape, kContactMargin_m));

  auto check_pair = [&](std::size_t i, std::size_t j, const std::string& path) {
    if (!Overlaps(shrunk[i], shrunk[j], 0.0)) return;
    const std::optional<double> depth = ApproximateDepth(solids[i].shape, solids[j].shape);
    Fail(path,
         solids[i].id + " not to interpenetrate " + solids[j].id + " by more than " +
             FormatMillimetres(kAllowedPenetration_m) + " (resting contact is fine)",
         depth ? "about " + FormatMillimetres(*depth) + " of overlap"
               : "one solid inside the other");
  };
  // Table and cabinet parts are built touching each other; only the cabinet as a whole is
  // checked against the table it stands on.
  for (std::size_t i = table_count; i < fixed_count; ++i) {
    for (std::size_t j = 0; j < table_count; ++j) check_pair(i, j, "cabinet.pose");
  }
  for (std::size_t i = fixed_count; i < solids.size(); ++i) {
    const std::string path = Index("objects", i - fixed_count) + ".pose";
    for (std::size_t j = 0; j < i; ++j) check_pair(i, j, path);
  }
}

void Validator::Validate(const Scene& scene) {
  if (scene.name.empty()) Fail("name", "a non-empty scene name", "an empty name");

  CheckTable(scene.table);
  std::vector<Solid> fixed;
  try {
    fixed = TableSolids(scene.table);
  } catch (const std::invalid_argument& e) {
    throw SceneError(origin_ + ": table: " + WithoutPrefix(e.what(), "table: "));
  }
  const std::size_t table_count = fixed.size();
  if (scene.cabinet) {
    CheckCabinet(*scene.cabinet);
    try {
      for (auto& s : CabinetSolids(*scene.cabinet)) fixed.push_back(std::move(s));
    } catch (const std::invalid_argument& e) {
      throw SceneError(origin_ + ": cabinet: " + WithoutPrefix(e.what(), "cabinet: "));
    }
  }
  std::set<std::string> fixed_ids;
  for (const Solid& s : fixed) fixed_ids.insert(s.id);

  CheckObjects(scene, fixed_ids);
  CheckRegions(scene);
  CheckRobot(scene.robot);
  CheckOverlaps(scene, table_count, fixed.size() - table_count);
}

// ---------------------------------------------------------------------------------------------
// Writing.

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
  Validator(origin, &parser.marks()).Validate(scene);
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

void ValidateScene(const Scene& scene, const std::string& origin) {
  Validator(origin, nullptr).Validate(scene);
}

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
