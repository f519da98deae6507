#include "executive/primitive_runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <stdexcept>

#include "planning/motion/path_contact.h"
#include "planning/pickplace/domain_world.h"
#include "worldmodel/robot/pr2_model.h"
#include "worldmodel/shape.h"

namespace pickplace::executive {
namespace {

namespace pm = planning::motion;
namespace pp = planning::pickplace;
using Clock = std::chrono::steady_clock;

// Points of a cloud in base_link inside the perception crop box (as Perception crops them).
std::vector<Eigen::Vector3d> CroppedBase(const worldmodel::PointCloud& cloud,
                                         const pipeline::PerceptionParams& p) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.points[i].allFinite()) continue;
    const Eigen::Vector3d b = cloud.PointInBase(i);
    if ((b.array() < p.crop_min.array()).any() || (b.array() > p.crop_max.array()).any()) continue;
    out.push_back(b);
  }
  return out;
}

std::string ContactSummary(const std::vector<drivers::RobotContact>& contacts) {
  std::string s;
  for (const auto& c : contacts) {
    char buf[160];
    std::snprintf(buf, sizeof(buf), "%s%s %s touched %s (%.1f cm deep)", s.empty() ? "" : ", ",
                  c.step.c_str(), c.part.c_str(), c.hit.c_str(), 100 * c.depth_m);
    s += buf;
  }
  return s;
}

template <class T>
const T& Binding(const planning::hpn::Primitive& primitive, const char* suggestor) {
  try {
    return primitive.bindings.Get<T>(suggestor);
  } catch (const std::exception& e) {
    throw std::invalid_argument(primitive.name + ": no motion bound by " + suggestor + " (" +
                                e.what() + ")");
  }
}

// "table", "stereo points", "the robot's body" for a contact.
std::string ContactName(const pm::CollisionContact& c) {
  std::string n = c.self ? "the robot's body"
                  : c.hit.layer == worldmodel::CollisionLayer::kKnownObjects
                      ? c.hit.object_id
                      : worldmodel::CollisionLayerName(c.hit.layer);
  if (c.part == pm::CollisionContact::Part::kHeldObject) n += " (held object)";
  return n;
}

}  // namespace

std::optional<std::string> GateMotion(const pm::CollisionChecker& checker,
                                      const pm::RobotState& arm, const pm::ArmMotion& motion,
                                      const std::set<std::string>& movable, double resolution_m) {
  for (const auto& seg : motion.segments) {
    if (seg.name != "move" || seg.path.empty()) continue;
    pm::RobotState state = arm;
    if (!seg.holding) state.held.reset();
    pm::CollisionQuery q;
    q.arm.ignore_objects = movable;
    q.held.ignore_objects = movable;
    if (state.held) q.arm.ignore_objects.insert(state.held->id);
    const double reach = pm::HeldReachM(state);
    auto contacts_at = [&](const worldmodel::ArmJoints& joints) {
      pm::RobotState at = state;
      at.q = joints;
      std::set<std::string> names;
      for (const auto& c : checker.Contacts(at, q)) names.insert(ContactName(c));
      return names;
    };
    auto refuse = [&](const std::set<std::string>& names, std::size_t i) {
      // Known objects (the table, a cabinet part, ...) first, then the layers and the body.
      std::vector<std::string> ordered(names.begin(), names.end());
      std::stable_partition(ordered.begin(), ordered.end(), [](const std::string& n) {
        return n.rfind("stereo", 0) != 0 && n.rfind("laser", 0) != 0 &&
               n.rfind("the robot", 0) != 0;
      });
      std::string what;
      for (const auto& n : ordered) what += (what.empty() ? "" : ", ") + n;
      if (what.empty()) what = "the collision map";
      return "planned path collides with " + what + " (" + seg.name + ", between waypoints " +
             std::to_string(i) + " and " + std::to_string(i + 1) + " of " +
             std::to_string(seg.path.size()) + ")";
    };
    // The planner's departure (planning/pickplace: StartOfMotion): an arm that starts touching
    // something (its padding in a shelf refitted by the latest perception, the object it just
    // set down) may leave it, touching nothing else, up to the first free waypoint; from there
    // on the move must be free.
    const std::set<std::string> at_start = contacts_at(seg.path.front());
    std::size_t free_from = 0;
    if (!at_start.empty()) {
      while (free_from < seg.path.size() && !contacts_at(seg.path[free_from]).empty()) {
        ++free_from;
      }
      const pm::ArmPath head(
          seg.path.begin(),
          seg.path.begin() + static_cast<long>(std::min(free_from, seg.path.size() - 1)) + 1);
      const auto touch = pm::FirstPathContact(head, {resolution_m, reach, false},
                                              [&](const worldmodel::ArmJoints& at) {
                                                std::set<std::string> names = contacts_at(at);
                                                for (const auto& s : at_start) names.erase(s);
                                                return names;
                                              });
      if (touch) return refuse(touch->hits, touch->at.segment);
      if (free_from >= seg.path.size()) return refuse(at_start, seg.path.size() - 1);
    }
    const pm::ArmPath rest(seg.path.begin() + static_cast<long>(free_from), seg.path.end());
    int bad = -1;
    if (pm::PathIsValid(checker, state, rest, q, resolution_m, &bad)) continue;
    // Name everything the failing stretch touches.
    const std::size_t i = bad < 0 ? 0 : static_cast<std::size_t>(bad);
    std::set<std::string> names;
    if (i + 1 < rest.size()) {
      pm::WalkPath({rest[i], rest[i + 1]}, {0.5 * resolution_m, reach, true},
                   [&](const pm::PathStep& at) {
                     for (const auto& name : contacts_at(at.q)) names.insert(name);
                     return true;
                   });
    } else {
      names = contacts_at(rest[i]);
    }
    return refuse(names, free_from + i);
  }
  return std::nullopt;
}

std::vector<drivers::ArmStep> ArmStepsOf(const pm::ArmMotion& motion, bool open_first) {
  std::vector<drivers::ArmStep> steps;
  bool holding = !motion.segments.empty() && motion.segments.front().holding;
  // A pick (a motion that starts holding) opens the gripper where its approach starts: the move
  // there runs with the gripper as it is, as the planner plans it (closed on nothing after a
  // slip, the fingers open wider than planned would reach out of the padding).
  std::size_t open_before = motion.segments.size();
  for (std::size_t i = 0; i < motion.segments.size(); ++i) {
    const bool next_holds = i + 1 < motion.segments.size() && motion.segments[i + 1].holding;
    if (!holding && !motion.segments[i].holding && next_holds) {
      open_before = i;
      break;
    }
  }
  for (std::size_t i = 0; i < motion.segments.size(); ++i) {
    const auto& s = motion.segments[i];
    if (open_first && i == open_before) steps.push_back(drivers::ArmStep::Open("open"));
    if (s.holding && !holding) steps.push_back(drivers::ArmStep::Close("grasp"));
    if (!s.holding && holding) steps.push_back(drivers::ArmStep::Open("release"));
    holding = s.holding;
    steps.push_back(drivers::ArmStep::Path(s.name, s.path));
  }
  return steps;
}

PrimitiveRunner::PrimitiveRunner(drivers::Robot& robot, PrimitiveRunnerParams params)
    : robot_(robot),
      params_(std::move(params)),
      perception_(params_.perception),
      own_tracker_(params_.tracker) {
  ReadJoints(robot_.Joints());
}

void PrimitiveRunner::ReadJoints(const pipeline::JointState& joints) {
  arm_.q = drivers::RightArmFromJoints(joints);
  arm_.torso_m = drivers::JointOr(joints, "torso_lift_joint", arm_.torso_m);
  arm_.gripper_opening_m = drivers::JointOr(joints, "r_gripper_joint", arm_.gripper_opening_m);
  head_pan_ = drivers::JointOr(joints, "head_pan_joint", head_pan_);
  head_tilt_ = drivers::JointOr(joints, "head_tilt_joint", head_tilt_);
}

const worldmodel::ObjectModel* PrimitiveRunner::FindObject(const std::string& id) const {
  for (const auto& o : objects_) {
    if (o.id == id) return &o;
  }
  return nullptr;
}

bool PrimitiveRunner::NoteMissingSweep(const pipeline::SensorFrame& frame,
                                       std::vector<std::string>* notes) {
  if (frame.laser) have_sweep_ = true;
  if (!frame.laser_missing) return true;
  const std::string note = have_sweep_
                               ? "the laser sweep did not arrive: the previous sweep is kept"
                               : "the laser sweep did not arrive and there is no earlier one";
  frame_notes_.push_back(note);
  if (notes) notes->push_back(note);
  return have_sweep_;
}

worldmodel::WorldModel PrimitiveRunner::Perceive(const pipeline::SensorFrame& frame,
                                                 double* seconds) {
  const auto t0 = Clock::now();
  const std::clock_t cpu0 = std::clock();
  pipeline::PerceptionResult r = perception_.Update(frame);
  if (frame.laser) {
    laser_base_ = CroppedBase(*frame.laser, params_.perception);
    laser_origin_base_ = frame.laser->X_base_sensor.translation();
  }
  // Which object is which, and the known ones not perceived: the tracker's.
  const pipeline::TrackResult tracked =
      tracker_->Track(r.world.objects, pipeline::TrackerView(frame.stereo, looking_at_));
  r.world.notes.insert(r.world.notes.end(), tracked.notes.begin(), tracked.notes.end());
  for (std::size_t i = 0; i < r.segmentation.objects.size() && i < r.world.objects.size(); ++i) {
    r.segmentation.objects[i].id = r.world.objects[i].id;
  }
  CarveKeptSweep(frame, r.world);
  auto& map = r.world.collision_map;
  if (tracked.renamed || tracked.remembered) {
    std::vector<worldmodel::KnownObject> objects = worldmodel::KnownObjectsOf(r.world);
    const double m = params_.set_down_margin_m;
    for (auto& k : objects) {
      if (m <= 0 || !tracked.set_down.count(k.id)) continue;
      if (const auto* b = std::get_if<worldmodel::OrientedBox>(&k.shape)) {
        k.shape = worldmodel::OrientedBox(b->pose(), b->half_extents().array() + m);
      } else if (const auto* c = std::get_if<worldmodel::Cylinder>(&k.shape)) {
        k.shape = worldmodel::Cylinder(c->pose(), c->radius() + m, c->height() + 2 * m);
      }
    }
    map.SetKnownObjects(objects);
  }
  if (tracked.remembered || tracked.dropped) {
    // The remembered objects' cells belong to them, not to layers 2 and 3.
    map.SetStereoPoints(CroppedBase(frame.stereo, params_.perception));
  }
  if ((tracked.remembered || laser_carved_) && !laser_base_.empty()) {
    map.SetLaserPoints(laser_base_, laser_origin_base_);
  }
  r.world.notes.insert(r.world.notes.end(), frame_notes_.begin(), frame_notes_.end());
  frame_notes_.clear();
  objects_ = r.world.objects;
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  perception_time_s_ += s;
  perception_cpu_s_ += static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  ++perception_updates_;
  if (seconds) *seconds = s;
  if (perceived_) perceived_(r, frame);
  return std::move(r.world);
}

void PrimitiveRunner::CarveKeptSweep(const pipeline::SensorFrame& frame,
                                     worldmodel::WorldModel& world) {
  // A kept sweep: the returns of objects that have moved since it was taken are phantoms.
  if (frame.laser) {
    sweep_objects_ = world.objects;
    laser_carved_ = false;
  } else if (!laser_base_.empty() && params_.drop_moved_from_kept_sweep) {
    std::vector<worldmodel::Shape> moved;
    for (auto it = sweep_objects_.begin(); it != sweep_objects_.end();) {
      bool stayed = false;
      for (const auto& o : world.objects) {
        if (o.id == it->id && (o.box.center() - it->box.center()).norm() <= params_.sweep_moved_m) {
          stayed = true;
        }
      }
      if (stayed) {
        ++it;
        continue;
      }
      moved.push_back(it->shape());
      world.notes.push_back("the kept laser sweep still showed " + it->id +
                            " where it was: those returns are dropped");
      it = sweep_objects_.erase(it);
    }
    if (!moved.empty()) {
      const double margin = params_.perception.collision_map.laser_known_margin_m;
      laser_base_.erase(std::remove_if(laser_base_.begin(), laser_base_.end(),
                                       [&](const Eigen::Vector3d& p) {
                                         for (const auto& shape : moved) {
                                           if (worldmodel::SignedDistance(shape, p) <= margin) {
                                             return true;
                                           }
                                         }
                                         return false;
                                       }),
                        laser_base_.end());
      laser_carved_ = true;
    }
  }
}

std::optional<Eigen::Isometry3d> PrimitiveRunner::X_base_picked_from() const {
  if (!arm_.held || !picked_ || picked_->id != arm_.held->id) return std::nullopt;
  return pm::ObjectPose(*picked_);
}

worldmodel::WorldModel PrimitiveRunner::Start(bool full_scan) {
  const pipeline::SensorFrame frame = full_scan ? robot_.Scan() : robot_.Sense();
  NoteMissingSweep(frame, nullptr);
  ReadJoints(frame.joints);
  return Perceive(frame, nullptr);
}

worldmodel::WorldModel PrimitiveRunner::Rescan() {
  const pipeline::SensorFrame frame = robot_.Scan();
  NoteMissingSweep(frame, nullptr);
  ReadJoints(frame.joints);
  return Perceive(frame, nullptr);
}

bool PrimitiveRunner::RunArmPrimitive(const planning::hpn::Primitive& primitive,
                                      const pm::CollisionChecker* gate, PrimitiveRecord& rec,
                                      pipeline::SensorFrame& frame) {
  bool sensed = false;
  auto fail = [&](std::string why) {
    rec.success = false;
    rec.message = std::move(why);
  };
  const std::string& name = primitive.name;
  const bool pick = name == pp::kPickPrimitive;
  const pm::ArmMotion& motion = Binding<pm::ArmMotion>(
      primitive, pick ? pp::kPickMotionSuggestor : pp::kPlaceMotionSuggestor);
  const std::string id = primitive.args.empty() ? "" : primitive.args[0];
  rec.handled = id;
  const worldmodel::ObjectModel* object = pick ? FindObject(id) : nullptr;
  pm::ArmMotion sent;  // what goes to the robot
  if (motion.status != pm::MotionStatus::kSolved) {
    fail(std::string("the motion is not solved (") + pm::MotionStatusName(motion.status) + ")");
  } else if (pick && arm_.held) {
    fail("the gripper already holds " + arm_.held->id);
  } else if (pick && object == nullptr) {
    fail("no object '" + id + "' in the world model to pick");
  } else if (!pick && (!arm_.held || arm_.held->id != id)) {
    fail("the gripper does not hold " + id);
  } else {
    sent = motion;
    if (motion_fault_ && motion_fault_(primitive, &sent)) rec.motion_corrupted = true;
    std::set<std::string> movable;
    for (const auto& o : objects_) {
      if (o.movable) movable.insert(o.id);
    }
    if (arm_.held) movable.erase(arm_.held->id);
    const std::optional<std::string> refused =
        gate ? GateMotion(*gate, arm_, sent, movable, gate_resolution_m_) : std::nullopt;
    if (refused) {
      rec.gate_rejected = true;
      fail("the safety gate refused the motion: " + *refused);
    }
  }
  if (rec.success) {
    const worldmodel::ObjectModel picked = object ? *object : worldmodel::ObjectModel{};
    const bool open_first = arm_.gripper_opening_m < worldmodel::kGripperMaxOpening - 1e-3;
    drivers::ArmResult result = robot_.RunArm(ArmStepsOf(sent, open_first));
    frame = std::move(result.frame);
    sensed = true;
    rec.contacts = result.contacts;
    rec.robot_s = result.duration_s;
    rec.message = result.message;
    rec.arm_status = result.status;
    NoteMissingSweep(frame, &rec.notes);
    const bool stopped = result.status == drivers::ArmStatus::kStopped;
    if (stopped) rec.notes.push_back("the arm stopped part-way: its state read from the joints");
    if (result.status == drivers::ArmStatus::kRejected) {
      fail("the robot rejected the motion: " + result.message);
    } else if (pick) {
      if (result.holding) {
        picked_ = picked;
        tracker_->Picked(id);
        if (motion.grasp) {
          arm_.held = pm::PickPlacePlanner::Held(picked, *motion.grasp);
        } else {
          const Eigen::Isometry3d X_base_tool =
              worldmodel::RightArmToolPose(arm_.torso_m, drivers::RightArmFromJoints(frame.joints));
          arm_.held =
              pm::HeldObject{id, worldmodel::TransformShape(picked.shape(), X_base_tool.inverse())};
        }
        if (stopped) fail("the arm stopped holding " + id + ": " + result.message);
      } else if (stopped) {
        fail("the arm stopped before grasping " + id + ": " + result.message);
      } else {
        if (result.status == drivers::ArmStatus::kDone) {
          // The gripper closed on the object and lost it: it slipped and fell.
          rec.notes.push_back(tracker_->Slipped(id));
        }
        fail("the grasp of " + id + " failed: " + result.message);
      }
    } else {
      if (result.holding) {
        fail(stopped ? "the arm stopped before releasing " + id + ": " + result.message
                     : "the gripper still holds " + id + " after the place");
      } else {
        if (stopped) fail("the arm stopped after releasing " + id + ": " + result.message);
        if (picked_ && picked_->id == id) {
          // The model as picked, moved to where the place set it down.
          worldmodel::ObjectModel moved = *picked_;
          const Eigen::Isometry3d X_new_old =
              motion.X_base_object_placed * pm::ObjectPose(*picked_).inverse();
          moved.box =
              worldmodel::OrientedBox(X_new_old * moved.box.pose(), moved.box.half_extents());
          if (moved.cylinder) {
            moved.cylinder =
                worldmodel::Cylinder(X_new_old * moved.cylinder->pose(), moved.cylinder->radius(),
                                     moved.cylinder->height());
          }
          tracker_->SetDown(moved);
        }
        arm_.held.reset();
      }
    }
    if (!rec.contacts.empty()) {
      rec.message += (rec.message.empty() ? "" : "; ") + ContactSummary(rec.contacts);
    }
  }
  return sensed;
}

planning::hpn::ExecutionResult PrimitiveRunner::Execute(const planning::hpn::Primitive& primitive,
                                                        worldmodel::WorldModel* world,
                                                        const pm::CollisionChecker* gate) {
  if (world == nullptr) throw std::invalid_argument("PrimitiveRunner::Execute: world is null");
  PrimitiveRecord rec;
  rec.name = primitive.name;
  rec.args = primitive.args;
  pipeline::SensorFrame frame;
  bool sensed = false;
  auto fail = [&](std::string why) {
    rec.success = false;
    rec.message = std::move(why);
  };
  const std::string& name = primitive.name;
  if (name == pp::kScanPrimitive) {
    frame = robot_.Scan();
    sensed = true;
    rec.message = "scanned";
    if (!NoteMissingSweep(frame, &rec.notes)) {
      fail("scanned, but the laser sweep did not arrive and there is no earlier one");
    } else if (frame.laser_missing) {
      rec.message += " (the laser sweep did not arrive: the previous sweep is kept)";
    }
  } else if (name == pp::kLookPrimitive) {
    const std::string id = primitive.args.empty() ? "" : primitive.args[0];
    const worldmodel::ObjectModel* o = FindObject(id);
    if (o == nullptr) {
      fail("no object '" + id + "' in the world model to look at");
    } else {
      const Eigen::Vector3d centre = o->box.center();
      frame = robot_.LookAt(centre);
      sensed = true;
      rec.message = "looked at " + id;
      if (pipeline::InStereoHole(frame.stereo, centre, worldmodel::NarrowStereoIntrinsics{},
                                 params_.tracker.hole_window_px)) {
        rec.notes.push_back("the stereo frame has a hole where " + id +
                            " is: remembered, to be looked at again");
        fail("looked at " + id + ", but the stereo frame has no returns where it is (a hole)");
      }
    }
  } else if (name == pp::kPickPrimitive || name == pp::kPlacePrimitive) {
    sensed = RunArmPrimitive(primitive, gate, rec, frame);
  } else {
    throw std::invalid_argument("PrimitiveRunner: unknown primitive '" + name + "'");
  }
  if (!sensed) frame = robot_.Sense();
  ReadJoints(frame.joints);
  looking_at_ = name == pp::kLookPrimitive && !primitive.args.empty() ? primitive.args[0] : "";
  *world = Perceive(frame, &rec.perception_s);
  looking_at_.clear();
  records_.push_back(rec);
  return {rec.success, rec.message};
}

}  // namespace pickplace::executive
