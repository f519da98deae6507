#include "drivers/sim/simulated_robot.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "planning/motion/motion_types.h"
#include "planning/motion/path_contact.h"
#include "worldmodel/overlap.h"
#include "worldmodel/robot/pr2_model.h"
#include "worldmodel/shape.h"

namespace pickplace::drivers::sim {
namespace {

using worldmodel::ArmJoints;
using worldmodel::Shape;

// Distinct stream for the settle errors, so that sensor noise does not depend on it.
constexpr std::uint64_t kSettleStream = 0x534554544c45ULL;

// How far beyond the tool frame a held object may reach, for the dense-check step bound.
constexpr double kHeldReachM = 0.3;

std::string Fmt(double v, int precision = 3) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(precision);
  s << v;
  return s.str();
}

bool Finite(const ArmJoints& q) {
  return std::all_of(q.begin(), q.end(), [](double v) { return std::isfinite(v); });
}

// Rotation about z by `yaw`.
Eigen::Matrix3d Rz(double yaw) { return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).matrix(); }

}  // namespace

const char* SimFaultName(SimFault fault) {
  switch (fault) {
    case SimFault::kSlip:
      return "slip";
    case SimFault::kStereoHole:
      return "stereo_hole";
    case SimFault::kMissingSweep:
      return "missing_sweep";
    case SimFault::kStop:
      return "stop";
  }
  return "unknown";
}

struct SimulatedRobot::Solids {
  std::vector<std::pair<std::string, Shape>> shapes;  // base_link; the held object left out
  std::vector<worldmodel::OrientedBox> body;          // the robot's own body, unpadded
  double floor_z_base = 0.0;
};

SimulatedRobot::SimulatedRobot(worldmodel::Scene scene, SimulatedRobotParams params,
                               std::uint64_t seed)
    : scene_(std::move(scene)),
      params_(params),
      sensors_(scene_, params.sensors, seed),
      rng_(seed ^ kSettleStream) {
  if (!(params_.check_resolution_m > 0) || !(params_.contact_tolerance_m >= 0)) {
    throw std::invalid_argument(
        "SimulatedRobot: check_resolution_m must be > 0 and contact_tolerance_m >= 0");
  }
  const SimulatedFaults& f = params_.faults;
  auto unit = [](double v) { return v >= 0 && v <= 1; };
  if (!unit(f.slip_fraction) || !unit(f.stop_fraction) || !unit(f.hole_u) || !unit(f.hole_v) ||
      !(f.hole_area_fraction > 0 && f.hole_area_fraction <= 1)) {
    throw std::invalid_argument(
        "SimulatedRobot: fault fractions must lie in 0 ... 1 (the hole's area above 0)");
  }
}

void SimulatedRobot::Fired(SimFault kind, int count, std::string detail) {
  fired_.push_back(FiredFault{kind, count, sensors_.now_s(), std::move(detail)});
}

Eigen::Isometry3d SimulatedRobot::ToolPose() const {
  return worldmodel::RightArmToolPose(scene_.robot.torso_m, scene_.robot.right_arm);
}

pipeline::JointState SimulatedRobot::Joints() const {
  const auto& r = scene_.robot;
  pipeline::JointState js;
  js.names = {"torso_lift_joint", "head_pan_joint", "head_tilt_joint"};
  js.positions = {r.torso_m, r.head_pan, r.head_tilt};
  const auto& right = worldmodel::Pr2RightArmJoints();
  const auto& left = worldmodel::Pr2LeftArmJoints();
  for (int i = 0; i < 7; ++i) {
    js.names.push_back(right[i].name);
    js.positions.push_back(r.right_arm[i]);
  }
  for (int i = 0; i < 7; ++i) {
    js.names.push_back(left[i].name);
    js.positions.push_back(r.left_arm[i]);
  }
  js.names.push_back("r_gripper_joint");
  js.positions.push_back(r.right_gripper_m);
  return js;
}

SimulatedRobot::Solids SimulatedRobot::SolidsInBase() const {
  Solids s;
  const Eigen::Isometry3d X_world_base = worldmodel::BaseLinkPose(scene_.robot);
  const Eigen::Isometry3d X_base_world = X_world_base.inverse();
  for (const auto& solid : worldmodel::SceneSolids(scene_)) {
    if (held_ && solid.id == *held_) continue;
    s.shapes.emplace_back(solid.id, worldmodel::TransformShape(solid.shape, X_base_world));
  }
  worldmodel::RobotCollisionParams body = params_.true_arm;
  s.body = worldmodel::RobotBodyBoxes(scene_.robot.torso_m, body);
  s.floor_z_base = (X_base_world * Eigen::Vector3d::Zero()).z();
  return s;
}

std::vector<RobotContact> SimulatedRobot::Check(const Solids& solids, const ArmJoints& q) const {
  if (!Finite(q)) throw std::invalid_argument("SimulatedRobot: non-finite joint value");
  std::vector<RobotContact> out;
  const double tol = params_.contact_tolerance_m;
  worldmodel::RobotCollisionParams arm = params_.true_arm;
  arm.gripper_opening_m = scene_.robot.right_gripper_m;
  const double torso = scene_.robot.torso_m;
  // Deepest penetration per (part, link, hit).
  std::map<std::tuple<std::string, int, std::string>, double> deepest;
  auto add = [&](const std::string& part, int link, const std::string& hit, double depth) {
    auto key = std::make_tuple(part, link, hit);
    auto it = deepest.find(key);
    if (it == deepest.end()) {
      deepest.emplace(key, depth);
    } else {
      it->second = std::max(it->second, depth);
    }
  };
  for (const auto& sphere : worldmodel::RightArmSpheres(torso, q, arm)) {
    const std::string part = sphere.link == worldmodel::kGripperFingerLink ? "gripper" : "arm";
    for (const auto& [id, shape] : solids.shapes) {
      const double depth = sphere.radius_m - worldmodel::SignedDistance(shape, sphere.centre);
      if (depth > tol) add(part, sphere.link, id, depth);
    }
    for (const auto& box : solids.body) {
      const double depth = sphere.radius_m - box.SignedDistance(sphere.centre);
      if (depth > tol) add(part, sphere.link, "robot_body", depth);
    }
    const double floor_depth = sphere.radius_m - (sphere.centre.z() - solids.floor_z_base);
    if (floor_depth > tol) add(part, sphere.link, "floor", floor_depth);
  }
  if (held_) {
    const auto* object = scene_.FindObject(*held_);
    if (object) {
      const Eigen::Isometry3d X_base_tool = worldmodel::RightArmToolPose(torso, q);
      const Shape held_base = worldmodel::WithPose(object->shape, X_base_tool * X_tool_held_);
      const Shape shrunk = worldmodel::Shrunk(held_base, tol);
      auto depth_of = [&](const Shape& other) {
        const auto* a = std::get_if<worldmodel::OrientedBox>(&held_base);
        const auto* b = std::get_if<worldmodel::OrientedBox>(&other);
        if (a && b) {
          if (auto p = worldmodel::PenetrationDepth(*a, *b)) return p->depth_m;
        }
        return 0.0;
      };
      for (const auto& [id, shape] : solids.shapes) {
        if (worldmodel::Overlaps(shrunk, shape)) add("held", -1, id, depth_of(shape));
      }
      for (const auto& box : solids.body) {
        if (worldmodel::Overlaps(shrunk, Shape(box))) add("held", -1, "robot_body", depth_of(box));
      }
      const double bottom = worldmodel::Support(held_base, -Eigen::Vector3d::UnitZ()).z();
      if (bottom < solids.floor_z_base - tol) {
        add("held", -1, "floor", solids.floor_z_base - bottom);
      }
    }
  }
  for (const auto& [key, depth] : deepest) {
    RobotContact c;
    c.part = std::get<0>(key);
    c.link = std::get<1>(key);
    c.hit = std::get<2>(key);
    c.depth_m = depth;
    c.samples = 1;
    out.push_back(c);
  }
  return out;
}

std::vector<RobotContact> SimulatedRobot::ContactsAt(const ArmJoints& q) const {
  return Check(SolidsInBase(), q);
}

void SimulatedRobot::MoveHeld() {
  if (!held_) return;
  for (auto& o : scene_.objects) {
    if (o.id != *held_) continue;
    const Eigen::Isometry3d X_world_tool = worldmodel::BaseLinkPose(scene_.robot) * ToolPose();
    o.shape = worldmodel::WithPose(o.shape, X_world_tool * X_tool_held_);
  }
}

bool SimulatedRobot::Grasp(std::string* message) {
  const double opening = scene_.robot.right_gripper_m;
  if (held_) {
    *message = "the gripper already holds " + *held_;
    return true;
  }
  const Eigen::Isometry3d X_world_tool = worldmodel::BaseLinkPose(scene_.robot) * ToolPose();
  const Eigen::Isometry3d X_tool_world = X_world_tool.inverse();
  Eigen::Isometry3d X_tool_pads = Eigen::Isometry3d::Identity();
  X_tool_pads.translation() = Eigen::Vector3d(params_.pad_centre_x_m, 0, 0);
  const worldmodel::OrientedBox pads(
      X_tool_pads,
      Eigen::Vector3d(0.5 * params_.pad_depth_m, 0.5 * opening, params_.pad_half_height_m));
  const worldmodel::SceneObject* best = nullptr;
  double best_d = std::numeric_limits<double>::infinity();
  for (const auto& o : scene_.objects) {
    if (!o.movable) continue;
    const Shape in_tool = worldmodel::TransformShape(o.shape, X_tool_world);
    if (!worldmodel::Overlaps(Shape(pads), in_tool)) continue;
    const double d = worldmodel::PoseOf(in_tool).translation().norm();
    if (d < best_d) {
      best_d = d;
      best = &o;
    }
  }
  if (best == nullptr || opening < 1e-3) {
    scene_.robot.right_gripper_m = 0.0;
    *message = "the gripper closed on nothing";
    return false;
  }
  const Shape in_tool = worldmodel::TransformShape(best->shape, X_tool_world);
  const double y_max = worldmodel::Support(in_tool, Eigen::Vector3d::UnitY()).y();
  const double y_min = worldmodel::Support(in_tool, -Eigen::Vector3d::UnitY()).y();
  const double width = y_max - y_min;
  if (width > opening + 1e-6) {
    scene_.robot.right_gripper_m = 0.0;
    *message = best->id + " is " + Fmt(width) + " m across the fingers, wider than their " +
               Fmt(opening) + " m opening";
    return false;
  }
  // The closing pads centre the object between them.
  Eigen::Isometry3d X_tool_object = worldmodel::PoseOf(in_tool);
  X_tool_object.translation().y() -= 0.5 * (y_max + y_min);
  X_tool_held_ = X_tool_object;
  held_ = best->id;
  scene_.robot.right_gripper_m = width;
  MoveHeld();
  *message = "grasped " + best->id + " (" + Fmt(width) + " m across, centred by " +
             Fmt(0.5 * (y_max + y_min)) + " m)";
  return true;
}

void SimulatedRobot::Release(std::string* message) {
  scene_.robot.right_gripper_m = worldmodel::kGripperMaxOpening;
  if (!held_) {
    message->clear();  // just opening
    return;
  }
  const std::string id = *held_;
  held_.reset();
  worldmodel::SceneObject* object = nullptr;
  for (auto& o : scene_.objects) {
    if (o.id == id) object = &o;
  }
  if (object == nullptr) return;
  const Eigen::Isometry3d X_world_object = worldmodel::PoseOf(object->shape);
  const Eigen::Matrix3d& R = X_world_object.linear();
  std::string note;
  if (std::abs(R(2, 2)) < 0.9) note = " (it was released tilted)";
  // Upright, its yaw kept, with the settle error.
  std::uniform_real_distribution<double> e_xy(-params_.settle_position_error_m,
                                              params_.settle_position_error_m);
  std::uniform_real_distribution<double> e_yaw(-params_.settle_yaw_error_rad,
                                               params_.settle_yaw_error_rad);
  const double yaw = std::atan2(R(1, 0), R(0, 0)) + e_yaw(rng_);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Rz(yaw);
  X.translation() = X_world_object.translation() + Eigen::Vector3d(e_xy(rng_), e_xy(rng_), 0);
  Shape upright = worldmodel::WithPose(object->shape, X);
  const double bottom = worldmodel::Support(upright, -Eigen::Vector3d::UnitZ()).z();
  // The highest top surface under its centre, not above its bottom (a few mm of overlap is the
  // object being set down on it).
  double support_top = 0.0;
  std::string support = "floor";
  for (const auto& solid : worldmodel::SceneSolids(scene_)) {
    if (solid.id == id) continue;
    const double top = worldmodel::Support(solid.shape, Eigen::Vector3d::UnitZ()).z();
    if (top > bottom + 0.005 || top <= support_top) continue;
    const Eigen::Vector3d probe(X.translation().x(), X.translation().y(), top - 1e-4);
    if (worldmodel::Contains(solid.shape, probe)) {
      support_top = top;
      support = solid.id;
    }
  }
  X.translation().z() += support_top - bottom;
  object->shape = worldmodel::WithPose(object->shape, X);
  const double fall = bottom - support_top;
  *message = "released " + id + " onto " + support + note;
  if (fall > params_.report_fall_m) *message += "; it fell " + Fmt(100 * fall, 1) + " cm";
}

pipeline::SensorFrame SimulatedRobot::Capture(bool laser) {
  if (sensors_stale_) {
    sensors_.SetScene(scene_);
    sensors_stale_ = false;
  }
  int held_solid = -1;
  if (held_ && params_.self_filter_held) {
    const auto& solids = sensors_.raycaster().solids();
    for (std::size_t i = 0; i < solids.size(); ++i) {
      if (solids[i].id == *held_) held_solid = static_cast<int>(i);
    }
  }
  auto filtered = [&](SimulatedCloud c) {
    if (held_solid >= 0) {
      const float nan = std::numeric_limits<float>::quiet_NaN();
      for (std::size_t i = 0; i < c.cloud.size(); ++i) {
        if (c.truth_solid[i] == held_solid) c.cloud.points[i] = Eigen::Vector3f(nan, nan, nan);
      }
    }
    return std::move(c.cloud);
  };
  pipeline::SensorFrame frame;
  if (laser) {
    ++laser_sweeps_;
    if (laser_sweeps_ == params_.faults.missing_sweep) {
      frame.laser_missing = true;
      Fired(SimFault::kMissingSweep, laser_sweeps_, "the laser sweep never arrived");
    } else {
      frame.laser = filtered(sensors_.CaptureLaserSweep());
    }
  }
  frame.stereo = filtered(sensors_.CaptureStereo());
  ++stereo_frames_;
  if (stereo_frames_ == params_.faults.stereo_hole_on_frame && frame.stereo.organized()) {
    // A rectangle of the image's aspect with the scheduled area, NaN.
    const SimulatedFaults& f = params_.faults;
    const int w = frame.stereo.width, h = frame.stereo.height;
    const double side = std::sqrt(f.hole_area_fraction);
    const int hw = std::clamp(static_cast<int>(std::lround(side * w)), 1, w);
    const int hh = std::clamp(static_cast<int>(std::lround(side * h)), 1, h);
    const int u0 = static_cast<int>(std::lround(f.hole_u * (w - hw)));
    const int v0 = static_cast<int>(std::lround(f.hole_v * (h - hh)));
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int v = v0; v < v0 + hh; ++v) {
      for (int u = u0; u < u0 + hw; ++u) {
        frame.stereo.points[static_cast<std::size_t>(v) * w + u] = Eigen::Vector3f(nan, nan, nan);
      }
    }
    Fired(SimFault::kStereoHole, stereo_frames_,
          "stereo frame " + std::to_string(stereo_frames_) + " has a hole of " +
              std::to_string(hw) + " x " + std::to_string(hh) + " px at (" + std::to_string(u0) +
              ", " + std::to_string(v0) + ")");
  }
  frame.joints = Joints();
  frame.stamp_s = sensors_.now_s();
  return frame;
}

void SimulatedRobot::Observe(const std::string& step) {
  if (observer_) observer_(SimulatedMoment{scene_, step, held_});
}

pipeline::SensorFrame SimulatedRobot::Sense() { return Capture(false); }

pipeline::SensorFrame SimulatedRobot::Scan() {
  Observe("scan");
  return Capture(true);
}

pipeline::SensorFrame SimulatedRobot::LookAt(const Eigen::Vector3d& p_base) {
  if (!p_base.allFinite()) throw std::invalid_argument("SimulatedRobot::LookAt: non-finite point");
  const auto [pan, tilt] = worldmodel::HeadAnglesToLookAt(scene_.robot.torso_m, p_base);
  scene_.robot.head_pan = std::clamp(pan, -worldmodel::kHeadPanLimit, worldmodel::kHeadPanLimit);
  scene_.robot.head_tilt = std::clamp(tilt, worldmodel::kHeadTiltMin, worldmodel::kHeadTiltMax);
  sensors_stale_ = true;
  sensors_.AdvanceClock(params_.head_time_s);
  Observe("look");
  return Capture(false);
}

void SimulatedRobot::ValidateSteps(const std::vector<ArmStep>& steps, ArmResult* result_out) const {
  ArmResult& result = *result_out;
  const auto& limits = worldmodel::Pr2RightArmJoints();
  bool first_path = true;
  for (const auto& step : steps) {
    if (step.kind != ArmStep::Kind::kPath) continue;
    for (std::size_t i = 0; i < step.path.size(); ++i) {
      const ArmJoints& q = step.path[i];
      if (!Finite(q)) {
        result.status = ArmStatus::kRejected;
        result.message = step.name + ": waypoint " + std::to_string(i) + " is not finite";
        break;
      }
      for (int j = 0; j < 7 && result.status == ArmStatus::kDone; ++j) {
        if (!worldmodel::WithinLimits(limits[j], q[j], 1e-6)) {
          result.status = ArmStatus::kRejected;
          result.message = step.name + ": waypoint " + std::to_string(i) + " puts " +
                           limits[j].name + " at " + Fmt(q[j]) + " rad, outside its limits";
        }
      }
      if (result.status != ArmStatus::kDone) break;
    }
    if (result.status != ArmStatus::kDone) break;
    if (first_path && !step.path.empty()) {
      const double gap = planning::motion::JointDistance(scene_.robot.right_arm, step.path.front());
      if (gap > params_.start_tolerance_rad) {
        result.status = ArmStatus::kRejected;
        result.message =
            step.name + " starts " + Fmt(gap, 4) + " rad (joint distance) from where the arm is";
        break;
      }
      first_path = false;
    }
  }
}

void SimulatedRobot::Slip(const ArmStep& step, int sample, int total, Solids* solids,
                          std::vector<std::string>* notes) {
  const std::string id = *held_;
  std::string released;
  Release(&released);
  scene_.robot.right_gripper_m = 0.0;  // the fingers close on nothing
  sensors_stale_ = true;
  *solids = SolidsInBase();  // the dropped object is an obstacle now
  const std::size_t onto = released.find(" onto ");
  const std::string what = id + " slipped out of the gripper at " +
                           std::to_string(static_cast<int>(std::lround(100.0 * sample / total))) +
                           " % of " + step.name + " and dropped" +
                           (onto == std::string::npos ? std::string() : released.substr(onto));
  notes->push_back(what);
  Fired(SimFault::kSlip, grasps_, what);
}

bool SimulatedRobot::RunPath(const ArmStep& step, ArmResult* result_out,
                             std::vector<std::string>* notes_out) {
  ArmResult& result = *result_out;
  std::vector<std::string>& notes = *notes_out;
  const auto& limits = worldmodel::Pr2RightArmJoints();
  ++path_steps_;
  const bool stops = path_steps_ == params_.faults.stop_on_path_step;
  const bool slips = slip_armed_ && held_.has_value();
  slip_armed_ = false;
  // The path from where the arm is through every waypoint, checked densely.
  planning::motion::ArmPath through;
  through.push_back(scene_.robot.right_arm);
  through.insert(through.end(), step.path.begin(), step.path.end());
  const planning::motion::PathResolution resolution{params_.check_resolution_m, kHeldReachM};
  int total = 0;
  for (const int n : planning::motion::PathStepCounts(through, resolution)) total += n;
  Solids solids = SolidsInBase();
  std::map<std::tuple<std::string, int, std::string>, std::size_t> index;
  int sample = 0;
  // The samples at which the scheduled faults strike (at least one sample in).
  const int stop_at =
      stops ? std::max(1, static_cast<int>(std::lround(params_.faults.stop_fraction * total))) : -1;
  const int slip_at =
      slips ? std::max(1, static_cast<int>(std::lround(params_.faults.slip_fraction * total))) : -1;
  bool stopped = false;
  Eigen::Vector3d last_observed = ToolPose().translation();
  double dt = 0.0;  // the segment's duration at the velocity limits
  planning::motion::WalkPath(through, resolution, [&](const planning::motion::PathStep& at) {
    if (at.step == 1) {
      const ArmJoints& a = through[at.segment];
      const ArmJoints& b = through[at.segment + 1];
      dt = 0.0;
      for (int j = 0; j < 7; ++j) {
        dt = std::max(dt,
                      std::abs(b[j] - a[j]) / (params_.velocity_fraction * limits[j].max_velocity));
      }
    }
    if (sample == stop_at) {
      stopped = true;
      return false;
    }
    ++sample;
    result.duration_s += dt / at.steps;
    if (sample == slip_at && held_) Slip(step, sample, total, &solids, &notes);
    const ArmJoints q = at.q;
    scene_.robot.right_arm = q;
    MoveHeld();
    for (RobotContact c : Check(solids, q)) {
      c.step = step.name;
      const auto key = std::make_tuple(c.part, c.link, c.hit);
      auto it = index.find(key);
      if (it == index.end()) {
        c.first_fraction = static_cast<double>(sample) / total;
        index.emplace(key, result.contacts.size());
        result.contacts.push_back(c);
      } else {
        RobotContact& seen = result.contacts[it->second];
        seen.depth_m = std::max(seen.depth_m, c.depth_m);
        ++seen.samples;
      }
    }
    const Eigen::Vector3d tool = ToolPose().translation();
    if ((tool - last_observed).norm() >= params_.observe_step_m) {
      last_observed = tool;
      Observe(step.name);
    }
    return true;
  });
  sensors_stale_ = true;
  Observe(step.name);
  if (stopped) {
    const std::string what = step.name + " stopped at " +
                             std::to_string(static_cast<int>(std::lround(100.0 * sample / total))) +
                             " % of the step; the remaining steps did not run";
    result.status = ArmStatus::kStopped;
    notes.push_back(what);
    Fired(SimFault::kStop, path_steps_, what);
    return false;
  }
  return true;
}

ArmResult SimulatedRobot::RunArm(const std::vector<ArmStep>& steps) {
  ArmResult result;
  // Validate before anything moves.
  ValidateSteps(steps, &result);
  if (result.status == ArmStatus::kRejected) {
    result.gripper_opening_m = scene_.robot.right_gripper_m;
    result.holding = held_.has_value();
    result.frame = Capture(false);
    return result;
  }

  std::vector<std::string> notes;
  for (const auto& step : steps) {
    if (step.kind == ArmStep::Kind::kOpenGripper) {
      std::string message;
      Release(&message);
      notes.push_back(message);
      result.duration_s += params_.gripper_time_s;
      sensors_stale_ = true;
      Observe(step.name);
      continue;
    }
    if (step.kind == ArmStep::Kind::kCloseGripper) {
      std::string message;
      const bool was_holding = held_.has_value();
      if (!Grasp(&message) && result.status == ArmStatus::kDone) {
        result.status = ArmStatus::kGraspFailed;
      } else if (!was_holding && held_) {
        ++grasps_;
        if (grasps_ == params_.faults.slip_on_grasp) slip_armed_ = true;
      }
      notes.push_back(message);
      result.duration_s += params_.gripper_time_s;
      sensors_stale_ = true;
      Observe(step.name);
      continue;
    }
    if (step.path.empty()) continue;
    if (!RunPath(step, &result, &notes)) break;
  }
  sensors_.AdvanceClock(result.duration_s);
  slip_armed_ = false;  // a slip belongs to the command that grasped
  for (const auto& n : notes) {
    if (n.empty()) continue;
    result.message += (result.message.empty() ? "" : "; ") + n;
  }
  result.gripper_opening_m = scene_.robot.right_gripper_m;
  result.holding = held_.has_value();
  result.frame = Capture(true);
  return result;
}

}  // namespace pickplace::drivers::sim
