#include "worldmodel/scene_yaml_validate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "worldmodel/overlap.h"
#include "worldmodel/pose.h"
#include "worldmodel/robot/pr2_model.h"
#include "worldmodel/scene_yaml.h"

namespace pickplace::worldmodel::scene_yaml {
namespace {

// Each solid is shrunk by this much before the overlap test, so two solids are rejected only
// when they interpenetrate by more than twice this (1 mm): resting contact and rounding pass.
constexpr double kContactMargin_m = 0.0005;
constexpr double kAllowedPenetration_m = 2 * kContactMargin_m;
// Joint values are compared with this slack so that a value written at a limit stays valid.
constexpr double kLimitSlack = 1e-9;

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

}  // namespace

void Validate(const Scene& scene, const std::string& origin, const MarkMap* marks) {
  Validator(origin, marks).Validate(scene);
}

}  // namespace pickplace::worldmodel::scene_yaml

namespace pickplace::worldmodel {

void ValidateScene(const Scene& scene, const std::string& origin) {
  scene_yaml::Validate(scene, origin, nullptr);
}

}  // namespace pickplace::worldmodel
