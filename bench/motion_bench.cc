// Pick and place motions on the swap scene (issue 4, "Measured"): 200 seeded queries in four
// kinds, planned by our PickPlacePlanner (default parameters) and, side by side, the move part by
// OMPL RRT-Connect with default settings and FCL as its state validity checker.
//
//   motion_bench [--queries N] [--seed S] [--truth] [--ompl-time SECONDS] [--spread RAD]
//                [--verbose]
//
// The world models are PERCEIVED: each world variant of the swap scene (the scene edited before
// simulating: an object moved to a parking space or taken away because it is in the hand) is
// sensed by the simulated PR2 (one stereo frame, one laser sweep) and built by
// pipeline::Perception, all three layers of the collision map. --truth uses the scene's ground
// truth instead (known objects only).
//
// Query kinds (round robin), each from a start configuration drawn uniformly within --spread of
// the scene's arm configuration per joint and kept only when collision-free (ours and FCL):
//   1 pick thing1    pick the box in front of the can (reach into the bottom compartment)
//   2 place back     holding the box, place it at loc_back; world: the can parked on park_b
//   3 place front    holding the box (world: the box gone, the can at the back) or the can
//                    (world: the can gone, the box parked on park_a), place it at loc_front
//   4 park           holding the box (world: the box gone), place it on park_a or park_b
// The held object is the perceived object in the grasp a pick of it from where it stood uses
// (from the scene's arm configuration). For loc_back that grasp may not allow the place (the box's
// steep forward grasp puts the forearm into the shelf's front edge); there the box is held in the
// first suggested grasp with which both its pick and the place at loc_back solve, and the bench
// says so. Perception does not find the objects standing on the parking spaces as objects (they
// lie at the edge of the narrow-stereo view or beyond it), so those worlds list none there.
//
// Ours: PickPlacePlanner::PlanPick / PlanPlace with default PickPlaceParams, the time from the
// call to its return (move, approach, lift/retreat, simplification, every grasp and placement
// tried). The planner is built once per world variant (this builds its collision checker); that
// construction is reported separately and excluded from the per-query time, since one world
// revision serves many queries. Every returned segment is re-checked with FCL at states no more
// than 1 cm of robot-point motion (MaxPointDisplacementM) and 0.01 rad apart, under the same
// collision query the planner used for that segment (the exceptions of pick_place.cc, mirrored
// here: fingers may touch the grasped object, the held object may touch its support and ignores
// stray stereo points, and stereo/laser cells within noise_band_m of the support surface are
// excused for the fingers while grasping and setting down; the support itself still collides).
//
// OMPL defaults: ompl::geometric::SimpleSetup on the seven arm joints (the same bounds as ours),
// RRT-Connect (set explicitly: the planner the issue names) with its default range, OMPL's default
// motion validator (DiscreteMotionValidator, resolution 1 % of the space's extent), a state
// validity checker calling FCL and nothing else, solve with a time limit, then
// PathSimplifier::simplifyMax. It plans the same move segment as ours (the query's start -> the
// first configuration of our approach) under the same query; our straight lines are counted
// separately. Its path is re-checked like ours.
//
// FCL set-up (as tests/planning/motion/fcl_reference.h, plus the exceptions and the held object):
// fcl::Sphere per arm sphere (worldmodel::RightArmSpheres at the state's gripper opening),
// fcl::Box / fcl::Cylinder per known object and for the held object, fcl::Box per stereo voxel,
// an fcl::OcTree of the laser cells, fcl::Box per body box (worldmodel::RobotBodyBoxes);
// DynamicAABBTreeCollisionManager, FCL's default collision callback. One FCL world per set of
// exceptions (excepted objects and excused cells left out), built once and cached. Which cell an
// exception excuses is decided with worldmodel::SignedDistance to the support's shape, the rule's
// definition (CollisionMap's band rule); collisions themselves are FCL's answers.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/broadphase/default_broadphase_callbacks.h>
#include <fcl/geometry/octree/octree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <octomap/OcTree.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "drivers/sim/simulated_pr2.h"
#include "pipeline/perception.h"
#include "planning/motion/pick_place.h"
#include "worldmodel/robot/pr2_model.h"
#include "worldmodel/scene.h"
#include "worldmodel/scene_yaml.h"
#include "worldmodel/shape.h"
#include "worldmodel/world_from_scene.h"

namespace {

namespace pm = pickplace::planning::motion;
namespace wm = pickplace::worldmodel;
namespace ob = ompl::base;
namespace og = ompl::geometric;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

/// CPU time of this thread, seconds (unaffected by other processes on a shared machine).
double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t k =
      std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(p * v.size())) - (p > 0 ? 1 : 0));
  return v[k];
}

// ---------------------------------------------------------------------------------------------
// FCL: one world per set of exceptions, the robot's body, the arm spheres and the held object.

std::shared_ptr<fcl::CollisionGeometryd> FclGeometry(const wm::Shape& shape) {
  if (const auto* b = std::get_if<wm::OrientedBox>(&shape)) {
    return std::make_shared<fcl::Boxd>(b->size());
  }
  const auto& c = std::get<wm::Cylinder>(shape);
  return std::make_shared<fcl::Cylinderd>(c.radius(), c.height());
}

/// A set of FCL objects in one DynamicAABBTreeCollisionManager.
class FclObjects {
 public:
  FclObjects() = default;
  FclObjects(const FclObjects&) = delete;
  FclObjects& operator=(const FclObjects&) = delete;

  void Add(const std::shared_ptr<fcl::CollisionGeometryd>& g, const fcl::Transform3d& X) {
    objects_.push_back(std::make_unique<fcl::CollisionObjectd>(g, X));
  }
  void Add(const wm::Shape& shape) {
    Add(FclGeometry(shape), fcl::Transform3d(wm::PoseOf(shape).matrix()));
  }
  void Setup() {
    std::vector<fcl::CollisionObjectd*> raw;
    for (auto& o : objects_) raw.push_back(o.get());
    manager_.registerObjects(raw);
    manager_.setup();
  }
  bool Collides(fcl::BroadPhaseCollisionManagerd* other) {
    if (objects_.empty()) return false;
    fcl::DefaultCollisionData<double> data;
    manager_.collide(other, &data, fcl::DefaultCollisionFunction<double>);
    return data.result.isCollision();
  }
  bool Collides(fcl::CollisionObjectd* other) {
    if (objects_.empty()) return false;
    fcl::DefaultCollisionData<double> data;
    manager_.collide(other, &data, fcl::DefaultCollisionFunction<double>);
    return data.result.isCollision();
  }
  std::size_t size() const { return objects_.size(); }

 private:
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects_;
  fcl::DynamicAABBTreeCollisionManagerd manager_;
};

std::string ExceptionKey(const wm::CollisionExceptions& e, const std::string& held_id) {
  std::ostringstream s;
  for (const auto& id : e.ignore_objects) s << id << ",";
  s << "|" << held_id << "|" << e.ignore_stereo_points << e.ignore_laser_points << "|"
    << e.support_surface.value_or("-") << "|" << e.noise_surface.value_or("-") << "|"
    << e.support_band_m;
  return s.str();
}

/// The robot against one collision map in FCL, with the collision rules of a CollisionQuery.
class FclRobot {
 public:
  FclRobot(const wm::CollisionMap& map, double torso_m, wm::RobotCollisionParams robot)
      : map_(map), torso_m_(torso_m), robot_(robot) {
    for (const auto& b : wm::RobotBodyBoxes(torso_m, robot)) body_.Add(wm::Shape(b));
    body_.Setup();
  }

  /// FCL's answer for a state under a query's rules.
  bool InCollision(const pm::RobotState& s, const pm::CollisionQuery& q) {
    const std::string held_id = s.held ? s.held->id : std::string();
    ++checks_;
    FclObjects& arm_world = World(q.arm, held_id);
    Arm& arm = ArmFor(s.gripper_opening_m);
    wm::RobotCollisionParams p = robot_;
    p.gripper_opening_m = s.gripper_opening_m;
    const auto spheres = wm::RightArmSpheres(torso_m_, s.q, p);
    for (std::size_t i = 0; i < spheres.size(); ++i) {
      arm.spheres[i]->setTranslation(spheres[i].centre);
      arm.spheres[i]->computeAABB();
    }
    arm.manager.update();
    if (arm_world.Collides(&arm.manager)) return true;
    if (q.check_self && body_.Collides(&arm.manager)) return true;
    if (s.held) {
      const Eigen::Isometry3d X_base_tool = wm::RightArmToolPose(torso_m_, s.q);
      const wm::Shape shape = wm::TransformShape(s.held->shape_tool, X_base_tool);
      fcl::CollisionObjectd held(FclGeometry(shape), fcl::Transform3d(wm::PoseOf(shape).matrix()));
      held.computeAABB();
      if (World(q.held, held_id).Collides(&held)) return true;
      if (q.check_self && body_.Collides(&held)) return true;
    }
    return false;
  }

  std::size_t checks() const { return checks_; }
  std::size_t worlds() const { return worlds_.size(); }

 private:
  struct Arm {
    std::vector<std::unique_ptr<fcl::CollisionObjectd>> spheres;
    fcl::DynamicAABBTreeCollisionManagerd manager;
  };

  Arm& ArmFor(double opening) {
    auto it = arms_.find(opening);
    if (it != arms_.end()) return *it->second;
    auto arm = std::make_unique<Arm>();
    wm::RobotCollisionParams p = robot_;
    p.gripper_opening_m = opening;
    std::vector<fcl::CollisionObjectd*> raw;
    for (const auto& s : wm::RightArmSpheres(torso_m_, wm::ArmJoints{}, p)) {
      arm->spheres.push_back(
          std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Sphered>(s.radius_m)));
      raw.push_back(arm->spheres.back().get());
    }
    arm->manager.registerObjects(raw);
    arm->manager.setup();
    return *arms_.emplace(opening, std::move(arm)).first->second;
  }

  // The map's obstacles that the exceptions leave: known objects not ignored (the held object's
  // id is always ignored, as in CollisionQuery), stereo voxels and laser cells unless their layer
  // is skipped or the band rule excuses them.
  FclObjects& World(const wm::CollisionExceptions& e, const std::string& held_id) {
    const std::string key = ExceptionKey(e, held_id);
    auto it = worlds_.find(key);
    if (it != worlds_.end()) return *it->second;
    auto w = std::make_unique<FclObjects>();
    std::vector<const wm::Shape*> band;
    for (const auto& k : map_.known_objects()) {
      const bool is_support = e.support_surface && *e.support_surface == k.id;
      const bool is_noise = e.noise_surface && *e.noise_surface == k.id;
      if (is_support || is_noise) band.push_back(&k.shape);
      if (is_support || e.ignore_objects.count(k.id) || k.id == held_id) continue;
      w->Add(k.shape);
    }
    const auto excused = [&](const Eigen::Vector3d& c) {
      for (const auto* s : band) {
        if (wm::SignedDistance(*s, c) <= e.support_band_m) return true;
      }
      return false;
    };
    if (!e.ignore_stereo_points) {
      const double v = map_.params().stereo_voxel_m;
      auto voxel = std::make_shared<fcl::Boxd>(v, v, v);
      for (const auto& c : map_.StereoVoxelCentres()) {
        if (excused(c)) continue;
        fcl::Transform3d X = fcl::Transform3d::Identity();
        X.translation() = c;
        w->Add(voxel, X);
      }
    }
    if (!e.ignore_laser_points) {
      auto tree = std::make_shared<octomap::OcTree>(map_.params().laser_resolution_m);
      std::size_t n = 0;
      for (const auto& c : map_.LaserCellCentres()) {
        if (excused(c)) continue;
        octomap::OcTreeKey k;
        if (tree->coordToKeyChecked(c.x(), c.y(), c.z(), k)) {
          tree->updateNode(k, true, true);
          tree->setNodeValue(k, tree->getClampingThresMaxLog(), true);
          ++n;
        }
      }
      if (n > 0) {
        tree->updateInnerOccupancy();
        tree->prune();
        w->Add(std::make_shared<fcl::OcTreed>(tree), fcl::Transform3d::Identity());
      }
    }
    w->Setup();
    return *worlds_.emplace(key, std::move(w)).first->second;
  }

  const wm::CollisionMap& map_;
  double torso_m_;
  wm::RobotCollisionParams robot_;
  FclObjects body_;
  std::map<double, std::unique_ptr<Arm>> arms_;
  std::map<std::string, std::unique_ptr<FclObjects>> worlds_;
  std::size_t checks_ = 0;
};

/// Checks a path with FCL at states no more than `resolution_m` of robot-point motion and
/// `resolution_rad` of joint-space distance apart (both), waypoints included. Returns the index
/// of the first colliding state's segment, or -1.
int FclFirstCollision(FclRobot& fcl, const pm::RobotState& like, const pm::ArmPath& path,
                      const pm::CollisionQuery& q, double resolution_m, double resolution_rad,
                      std::size_t* states = nullptr) {
  pm::RobotState s = like;
  const double reach = pm::HeldReachM(like);
  for (std::size_t i = 0; i < path.size(); ++i) {
    int n = 1;
    if (i > 0) {
      double d2 = 0;
      for (int j = 0; j < 7; ++j) d2 += std::pow(path[i][j] - path[i - 1][j], 2);
      n = std::max(pm::DenseSteps(path[i - 1], path[i], resolution_m, reach),
                   static_cast<int>(std::ceil(std::sqrt(d2) / resolution_rad)));
    }
    for (int k = 1; k <= n; ++k) {
      s.q = i == 0 ? path[0] : pm::Interpolate(path[i - 1], path[i], static_cast<double>(k) / n);
      if (states) ++*states;
      if (fcl.InCollision(s, q)) return static_cast<int>(i == 0 ? 0 : i - 1);
    }
  }
  return -1;
}

// ---------------------------------------------------------------------------------------------
// The collision queries of planning/motion/pick_place.cc, mirrored (keep in step with it).

struct SegmentQueries {
  pm::CollisionQuery move, line, depart;  ///< move; approach; lift or retreat
};

std::set<std::string> TierIgnore(const wm::WorldModel& world, const std::string& handled,
                                 pm::SuggestionTier tier) {
  std::set<std::string> s;
  if (tier == pm::SuggestionTier::kCollisionFree) return s;
  for (const auto& o : world.objects) {
    if (o.movable && o.id != handled) s.insert(o.id);  // nothing is protected here
  }
  return s;
}

SegmentQueries PickQueries(const wm::ObjectModel& object, const std::set<std::string>& ignore,
                           double noise_band_m) {
  SegmentQueries q;
  q.move.arm.ignore_objects = ignore;
  const std::string support = object.support.empty() ? std::string("table") : object.support;
  q.line = q.move;
  q.line.arm.ignore_objects.insert(object.id);
  q.line.arm.noise_surface = support;
  q.line.arm.support_band_m = noise_band_m;
  q.depart = q.line;
  q.depart.held.ignore_objects = ignore;
  q.depart.held.support_surface = support;
  q.depart.held.ignore_stereo_points = true;
  return q;
}

SegmentQueries PlaceQueries(const std::string& held_id, const std::string& support,
                            const std::set<std::string>& ignore, double noise_band_m) {
  SegmentQueries q;
  q.move.arm.ignore_objects = ignore;
  q.move.arm.ignore_objects.insert(held_id);
  q.move.held.ignore_objects = ignore;
  q.line = q.move;
  q.line.held.support_surface = support;
  q.line.held.ignore_stereo_points = true;
  q.line.arm.noise_surface = support;
  q.line.arm.support_band_m = noise_band_m;
  q.depart = q.move;
  q.depart.arm.noise_surface = support;
  q.depart.arm.support_band_m = noise_band_m;
  return q;
}

/// The robot state each segment of a motion runs with (pick_place.cc: the open gripper for the
/// approach, the grasp's width while holding, the open gripper after the release).
pm::RobotState SegmentState(const pm::RobotState& current, const pm::ArmMotion& m,
                            const wm::ObjectModel* picked, std::size_t segment) {
  pm::RobotState s = current;
  if (picked) {  // pick: move from current, approach open, lift holding
    if (segment >= 1) s.gripper_opening_m = wm::kGripperMaxOpening;
    if (segment == 2 && m.grasp) {
      s.held = pm::PickPlacePlanner::Held(*picked, *m.grasp);
      s.gripper_opening_m = std::min(m.grasp->width_m, wm::kGripperMaxOpening);
    }
  } else if (segment == 2) {  // place: retreat released
    s.held.reset();
    s.gripper_opening_m = wm::kGripperMaxOpening;
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// OMPL with default settings and FCL.

struct BaselineResult {
  bool solved = false;
  double time_s = 0.0;
  bool colliding = false;
  std::size_t waypoints = 0;
};

BaselineResult PlanOmplDefault(FclRobot& fcl, const pm::RobotState& start,
                               const wm::ArmJoints& goal, const pm::CollisionQuery& q,
                               double time_limit_s) {
  BaselineResult r;
  const auto t0 = Clock::now();
  auto space = std::make_shared<ob::RealVectorStateSpace>(7);
  ob::RealVectorBounds bounds(7);
  const auto& joints = wm::Pr2RightArmJoints();
  for (int j = 0; j < 7; ++j) {  // the bounds PlanMove uses
    const double lo = joints[j].continuous ? -M_PI - 1e-9 : joints[j].lower;
    const double hi = joints[j].continuous ? M_PI + 1e-9 : joints[j].upper;
    bounds.setLow(j, std::min(lo, std::min(start.q[j], goal[j])));
    bounds.setHigh(j, std::max(hi, std::max(start.q[j], goal[j])));
  }
  space->setBounds(bounds);
  og::SimpleSetup setup(space);
  const auto to_joints = [](const ob::State* s) {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    wm::ArmJoints qj;
    for (int j = 0; j < 7; ++j) qj[j] = v->values[j];
    return qj;
  };
  setup.setStateValidityChecker([&](const ob::State* s) {
    pm::RobotState x = start;
    x.q = to_joints(s);
    return !fcl.InCollision(x, q);
  });
  setup.setPlanner(std::make_shared<og::RRTConnect>(setup.getSpaceInformation()));
  ob::ScopedState<> s0(space), s1(space);
  for (int j = 0; j < 7; ++j) {
    s0[j] = start.q[j];
    s1[j] = goal[j];
  }
  setup.setStartAndGoalStates(s0, s1);
  const ob::PlannerStatus status = setup.solve(time_limit_s);
  if (status != ob::PlannerStatus::EXACT_SOLUTION) {
    r.time_s = Seconds(t0);
    return r;
  }
  og::PathGeometric path = setup.getSolutionPath();
  og::PathSimplifier(setup.getSpaceInformation()).simplifyMax(path);
  r.time_s = Seconds(t0);
  r.solved = true;
  pm::ArmPath joints_path;
  for (std::size_t i = 0; i < path.getStateCount(); ++i)
    joints_path.push_back(to_joints(path.getState(i)));
  r.waypoints = joints_path.size();
  r.colliding = FclFirstCollision(fcl, start, joints_path, q, 0.01, 0.01) >= 0;
  return r;
}

// ---------------------------------------------------------------------------------------------
// World variants and queries.

struct Variant {
  std::string name;
  wm::Scene scene;
  std::unique_ptr<wm::WorldModel> world;
  std::unique_ptr<pm::PickPlacePlanner> planner;
  std::unique_ptr<FclRobot> fcl;
  double perceive_s = 0.0, planner_build_s = 0.0;
};

wm::Scene Edited(wm::Scene scene, const std::string& id, const std::string* to_region) {
  for (auto it = scene.objects.begin(); it != scene.objects.end(); ++it) {
    if (it->id != id) continue;
    if (!to_region) {
      scene.objects.erase(it);
      return scene;
    }
    const wm::Region* r = scene.FindRegion(*to_region);
    if (!r) throw std::runtime_error("no region " + *to_region);
    const Eigen::Vector3d c = wm::PoseOf(it->shape).translation();
    Eigen::Isometry3d shift = Eigen::Isometry3d::Identity();
    shift.translation() =
        Eigen::Vector3d(r->box.center().x() - c.x(), r->box.center().y() - c.y(), 0);
    it->shape = wm::TransformShape(it->shape, shift);
    return scene;
  }
  throw std::runtime_error("no object " + id + " in the scene");
}

/// The perceived object nearest where the scene's object stands (base_link), within 6 cm.
const wm::ObjectModel* Perceived(const wm::WorldModel& world, const wm::Scene& scene,
                                 const std::string& scene_id) {
  const wm::SceneObject* so = scene.FindObject(scene_id);
  if (!so) return nullptr;
  const Eigen::Vector3d p =
      wm::BaseLinkPose(scene.robot).inverse() * wm::PoseOf(so->shape).translation();
  const wm::ObjectModel* best = nullptr;
  double best_d = 0.06;
  for (const auto& o : world.objects) {
    const double d = (o.box.center() - p).norm();
    if (d < best_d) {
      best_d = d;
      best = &o;
    }
  }
  return best;
}

// The support a region's floor lies on: the planner's rule (worldmodel::SupportUnder).
std::string SupportOf(const wm::WorldModel& world, const wm::Region& region) {
  return wm::SupportUnder(world, region);
}

struct Query {
  int kind = 0;  ///< 1 pick, 2 place back, 3 place front, 4 park
  std::string label;
  Variant* variant = nullptr;
  std::string object_id;                  ///< pick: the object in the variant's world
  const wm::ObjectModel* held = nullptr;  ///< place: the held object's model (where it stood)
  std::optional<pm::Grasp> grasp;         ///< place: how it is held
  const wm::Region* region = nullptr;     ///< place
  pm::RobotState start;
};

struct Record {
  pm::MotionStatus status = pm::MotionStatus::kNoPath;
  pm::SuggestionTier tier = pm::SuggestionTier::kCollisionFree;
  std::string reason;
  std::vector<std::string> log;
  double time_s = 0.0, cpu_s = 0.0;
  bool fcl_colliding = false;
  std::string fcl_segment;
  std::size_t fcl_states = 0;
  double move_s = 0, lines_s = 0, ik_s = 0;  ///< replayed parts of the winning candidate
  int move_attempts = 0, move_rejected = 0;  ///< the replayed move
  int candidates_failed = 0;
  BaselineResult ompl;
  bool ompl_run = false;
};

/// Agreement of the FCL mirror with our checker on random states under one set of rules.
struct MirrorCount {
  std::size_t states = 0, fcl_only = 0, ours_only = 0, both = 0;
};

/// Random arm configurations (joints uniform within limits; 60 % kept only with the tool frame
/// around the cabinet and table, as collision_bench) with `like`'s torso, gripper and held
/// object, checked by ours and by the FCL mirror under `q`.
void MirrorCheck(const pm::CollisionChecker& ours, FclRobot& fcl, const pm::RobotState& like,
                 const pm::CollisionQuery& q, std::size_t n, std::mt19937_64& rng,
                 MirrorCount* count) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto& joints = wm::Pr2RightArmJoints();
  pm::RobotState s = like;
  for (std::size_t i = 0; i < n; ++i) {
    for (;;) {
      for (int j = 0; j < 7; ++j) {
        s.q[j] = joints[j].continuous
                     ? -M_PI + 2 * M_PI * u(rng)
                     : joints[j].lower + (joints[j].upper - joints[j].lower) * u(rng);
      }
      if (i % 5 < 2) break;
      const Eigen::Vector3d p = wm::RightArmToolPose(s.torso_m, s.q).translation();
      if (p.x() > 0.45 && p.x() < 1.0 && p.y() > -0.7 && p.y() < 0.35 && p.z() > 0.68 &&
          p.z() < 1.25)
        break;
    }
    const bool a = ours.InCollision(s, q), b = fcl.InCollision(s, q);
    ++count->states;
    count->fcl_only += b && !a;
    count->ours_only += a && !b;
    count->both += a && b;
  }
}

/// Why a straight line from `from` along `direction` stops where it does (PlanStraightLine's
/// rules replayed one step further): "no IK", a joint jump, or what the next state touches.
std::string ExplainLineStop(const pm::PickPlacePlanner& planner, const pm::RobotState& from,
                            const Eigen::Vector3d& direction, const pm::CollisionQuery& query,
                            const pm::StraightLineParams& params) {
  const pm::StraightLineResult r =
      pm::PlanStraightLine(planner.ik(), planner.checker(), from, direction, query, params);
  char buf[160];
  std::snprintf(buf, sizeof buf, "reached %.2f m; ", r.achieved_length_m);
  std::string out = buf;
  const auto contacts = [&](const pm::RobotState& s) {
    std::string what;
    for (const auto& c : planner.checker().Contacts(s, query)) {
      std::snprintf(buf, sizeof buf, "%s%s[link %d] ",
                    c.self                    ? "body"
                    : c.hit.object_id.empty() ? wm::CollisionLayerName(c.hit.layer)
                                              : c.hit.object_id.c_str(),
                    c.part == pm::CollisionContact::Part::kHeldObject ? "(held)" : "", c.link);
      what += buf;
    }
    return what.empty() ? std::string("nothing (between steps)") : what;
  };
  if (r.status == pm::MotionStatus::kStartInCollision) {
    return out + "the start collides with " + contacts(from);
  }
  if (r.achieved_length_m + 1e-9 >= params.desired_length_m) return out + "the whole line";
  Eigen::Isometry3d X = wm::RightArmToolPose(from.torso_m, from.q);
  X.translation() += (r.achieved_length_m + params.step_m) * direction.normalized();
  const auto q = planner.ik().SolveNearest(from.torso_m, X, r.path.back());
  if (!q) return out + "next step: no IK";
  for (int j = 0; j < 7; ++j) {
    if (std::abs((*q)[j] - r.path.back()[j]) > params.max_joint_jump_rad) {
      std::snprintf(buf, sizeof buf, "next step: joint %d jumps %.3f -> %.3f", j, r.path.back()[j],
                    (*q)[j]);
      return out + buf;
    }
  }
  pm::RobotState s = from;
  s.q = *q;
  return out + "next step collides with " + contacts(s);
}

const char* kKindNames[] = {"", "pick thing1 (front box)", "place at loc_back",
                            "place at loc_front", "park (park_a/park_b)"};

}  // namespace

int main(int argc, char** argv) {
  int n_queries = 200;
  unsigned seed = 1;
  bool truth = false, verbose = false;
  double ompl_time_s = 5.0, spread_rad = 0.3;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has = i + 1 < argc;
    if (a == "--queries" && has) {
      n_queries = std::atoi(argv[++i]);
    } else if (a == "--seed" && has) {
      seed = static_cast<unsigned>(std::strtoul(argv[++i], nullptr, 10));
    } else if (a == "--ompl-time" && has) {
      ompl_time_s = std::atof(argv[++i]);
    } else if (a == "--spread" && has) {
      spread_rad = std::atof(argv[++i]);
    } else if (a == "--truth") {
      truth = true;
    } else if (a == "--verbose") {
      verbose = true;
    } else {
      std::fprintf(stderr,
                   "usage: motion_bench [--queries N] [--seed S] [--truth] [--ompl-time SECONDS] "
                   "[--spread RAD] [--verbose]\n");
      return 2;
    }
  }
  // OMPL has one process-wide seed, which only takes effect before its first random number: set
  // it here, before either planner runs. PlanMove sets it again (same seed) on its first use and
  // OMPL would complain that sampling already started; silence OMPL's console.
  ompl::msg::noOutputHandler();
  ompl::RNG::setSeed(seed);

  const wm::Scene base =
      wm::LoadScene(std::string(PICKPLACE_SOURCE_DIR) + "/datasets/scenes/swap.yaml");
  const std::string park_a = "park_a", park_b = "park_b";
  std::vector<std::unique_ptr<Variant>> variants;
  const auto add_variant = [&](const std::string& name, wm::Scene scene) {
    auto v = std::make_unique<Variant>();
    v->name = name;
    v->scene = std::move(scene);
    const auto t0 = Clock::now();
    if (truth) {
      v->world = std::make_unique<wm::WorldModel>(wm::WorldModelFromScene(v->scene));
    } else {
      pickplace::drivers::sim::SimulatedPr2 robot(v->scene,
                                                  pickplace::drivers::sim::SensorSimParams{}, seed);
      pickplace::pipeline::Perception perception;
      v->world =
          std::make_unique<wm::WorldModel>(std::move(perception.Update(robot.Sense()).world));
    }
    v->perceive_s = Seconds(t0);
    const auto t1 = Clock::now();
    v->planner = std::make_unique<pm::PickPlacePlanner>(*v->world);
    v->planner_build_s = Seconds(t1);
    v->fcl = std::make_unique<FclRobot>(v->world->collision_map, v->scene.robot.torso_m,
                                        v->planner->params().checker.robot);
    variants.push_back(std::move(v));
    return variants.back().get();
  };
  Variant* swap = add_variant("swap", base);
  Variant* can_parked = add_variant("can on park_b, box in hand",
                                    Edited(Edited(base, "thing0", &park_b), "thing1", nullptr));
  Variant* box_out = add_variant("box in hand", Edited(base, "thing1", nullptr));
  Variant* can_out = add_variant("box on park_a, can in hand",
                                 Edited(Edited(base, "thing1", &park_a), "thing0", nullptr));
  Variant* box_parked = add_variant("box on park_a", Edited(base, "thing1", &park_a));

  std::printf("motion_bench: %d queries, seed %u, %s world models\n\n", n_queries, seed,
              truth ? "ground-truth" : "perceived (simulated stereo + laser -> Perception)");
  std::printf("%-28s %8s %8s %8s %8s  %s\n", "world variant", "objects", "stereo", "laser",
              "build ms", "objects (id: box centre in base_link)");
  for (const auto& v : variants) {
    const auto& m = v->world->collision_map;
    std::string objs;
    for (const auto& o : v->world->objects) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "%s%s (%.2f %.2f %.2f)", objs.empty() ? "" : ", ",
                    o.id.c_str(), o.box.center().x(), o.box.center().y(), o.box.center().z());
      objs += buf;
    }
    std::printf("%-28s %8zu %8zu %8zu %8.0f  %s\n", v->name.c_str(), m.known_objects().size(),
                m.stereo_voxel_count(), m.laser_cell_count(), 1e3 * v->planner_build_s,
                objs.c_str());
  }

  pm::RobotState scene_start;
  scene_start.torso_m = base.robot.torso_m;
  scene_start.q = base.robot.right_arm;
  const pm::PickPlaceParams& params = swap->planner->params();

  // The held objects: the perceived object where it stood, in the grasp a pick of it from the
  // scene's arm configuration uses (the first suggested grasp when that pick fails), renamed so
  // that no object of a place world shares its id (it is in the hand, not in that world).
  struct Held {
    wm::ObjectModel model;
    pm::Grasp grasp;
  };
  const auto held_from_pick = [&](Variant* v, const std::string& scene_id) -> std::optional<Held> {
    const wm::ObjectModel* o = Perceived(*v->world, v->scene, scene_id);
    if (!o) return std::nullopt;
    const pm::ArmMotion m = v->planner->PlanPick(scene_start, o->id);
    std::optional<pm::Grasp> g = m.grasp;
    if (!g) {
      const auto all = pm::SuggestGrasps(*o, *v->world, params.grasps);
      if (all.empty()) return std::nullopt;
      g = all.front();
    }
    if (verbose) {
      for (const auto& line : m.log)
        std::printf("  pick of %s: %s\n", scene_id.c_str(), line.c_str());
    }
    Held h{*o, *g};
    h.model.id = "held_" + scene_id;
    std::printf("held %s: %s in '%s', grasp '%s' (width %.3f m; its pick: %s)\n", scene_id.c_str(),
                o->id.c_str(), v->name.c_str(), g->name.c_str(), g->width_m,
                pm::MotionStatusName(m.status));
    return h;
  };
  std::printf("\n");
  const std::optional<Held> box = held_from_pick(swap, "thing1");
  const std::optional<Held> can = held_from_pick(box_parked, "thing0");
  const wm::ObjectModel* box_in_swap = Perceived(*swap->world, swap->scene, "thing1");
  if (!box || !can || !box_in_swap) {
    std::fprintf(stderr, "motion_bench: the box or the can was not perceived\n");
    return 1;
  }
  const auto regions = wm::RegionsInBase(base);
  const auto region = [&](const std::string& name) -> const wm::Region* {
    for (const auto& r : regions) {
      if (r.name == name) return &r;
    }
    throw std::runtime_error("no region " + name);
  };
  // Placing the box at the back of the bottom compartment needs a grasp whose forearm clears the
  // shelf's front edge; the pick's own grasp may not allow it. The box for loc_back is held in the
  // first suggested grasp with which both the pick from where it stands and the place at
  // loc_back solve from the scene's arm configuration (queries that cannot succeed in any
  // start are not feasible queries).
  std::optional<Held> box_for_back;
  {
    const auto& back = *region("loc_back");
    const auto try_place = [&](const Held& h, pm::ArmMotion* out) {
      pm::RobotState s = scene_start;
      s.held = pm::PickPlacePlanner::Held(h.model, h.grasp);
      s.gripper_opening_m = std::min(h.grasp.width_m, wm::kGripperMaxOpening);
      *out =
          can_parked->planner->PlanPlace(s, can_parked->planner->SuggestPlacements(h.model, back),
                                         SupportOf(*can_parked->world, back));
      return out->status == pm::MotionStatus::kSolved;
    };
    pm::ArmMotion m;
    if (try_place(*box, &m)) {
      box_for_back = box;
    } else {
      std::printf("the box in its pick's grasp '%s' cannot be placed at loc_back: %s: %s\n",
                  box->grasp.name.c_str(), pm::MotionStatusName(m.status), m.reason.c_str());
      for (const auto& g : pm::SuggestGrasps(*box_in_swap, *swap->world, params.grasps)) {
        const pm::ArmMotion pick =
            swap->planner->PlanPickWithGrasps(scene_start, box_in_swap->id, {g});
        if (pick.status != pm::MotionStatus::kSolved) continue;
        Held h{box->model, g};
        if (try_place(h, &m)) {
          box_for_back = h;
          break;
        }
      }
      if (!box_for_back) {
        std::fprintf(stderr,
                     "motion_bench: no grasp of the box both picks it and places it at loc_back\n");
        return 1;
      }
      std::printf("held thing1 for loc_back: grasp '%s' (width %.3f m; its pick and place solve)\n",
                  box_for_back->grasp.name.c_str(), box_for_back->grasp.width_m);
    }
  }

  // The FCL mirror of the collision rules against our checker: FCL must never find a collision
  // our (conservative) checker misses, under any of the rules the segments use.
  {
    std::mt19937_64 mirror_rng(seed + 1);
    MirrorCount c;
    const SegmentQueries pq = PickQueries(*box_in_swap, {}, params.noise_band_m);
    pm::RobotState free_hand = scene_start, holding = scene_start;
    holding.held = pm::PickPlacePlanner::Held(box->model, box->grasp);
    holding.gripper_opening_m = std::min(box->grasp.width_m, wm::kGripperMaxOpening);
    const pm::CollisionChecker& sc = swap->planner->checker();
    MirrorCheck(sc, *swap->fcl, free_hand, pq.move, 2000, mirror_rng, &c);
    MirrorCheck(sc, *swap->fcl, free_hand, pq.line, 2000, mirror_rng, &c);
    MirrorCheck(sc, *swap->fcl, holding, pq.depart, 2000, mirror_rng, &c);
    const SegmentQueries lq = PlaceQueries(holding.held->id, "table", {}, params.noise_band_m);
    const pm::CollisionChecker& cc = can_parked->planner->checker();
    MirrorCheck(cc, *can_parked->fcl, holding, lq.move, 2000, mirror_rng, &c);
    MirrorCheck(cc, *can_parked->fcl, holding, lq.line, 2000, mirror_rng, &c);
    MirrorCheck(cc, *can_parked->fcl, free_hand, lq.depart, 2000, mirror_rng, &c);
    std::printf(
        "FCL mirror vs our checker, %zu random states under the 6 rule sets of a pick and a place "
        "(with and without the held box): both collide %zu, FCL only %zu (must be 0), ours only "
        "%zu (ours is conservative)\n",
        c.states, c.both, c.fcl_only, c.ours_only);
  }

  // Queries.
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-spread_rad, spread_rad);
  std::vector<Query> queries;
  for (int i = 0; i < n_queries; ++i) {
    Query q;
    q.kind = i % 4 + 1;
    const int sub = (i / 4) % 2;
    const Held* held = nullptr;
    switch (q.kind) {
      case 1:
        q.variant = swap;
        q.object_id = box_in_swap->id;
        q.label = "pick " + q.object_id;
        break;
      case 2:
        q.variant = can_parked;
        held = &*box_for_back;
        q.region = region("loc_back");
        break;
      case 3:
        q.variant = sub == 0 ? box_out : can_out;
        held = sub == 0 ? &*box : &*can;
        q.region = region("loc_front");
        break;
      default:
        q.variant = box_out;
        held = &*box;
        q.region = region(sub == 0 ? "park_a" : "park_b");
        break;
    }
    q.start.torso_m = base.robot.torso_m;
    if (held) {
      q.held = &held->model;
      q.grasp = held->grasp;
      q.start.held = pm::PickPlacePlanner::Held(held->model, held->grasp);
      q.start.gripper_opening_m = std::min(held->grasp.width_m, wm::kGripperMaxOpening);
      q.label = held->model.id.substr(5) + " -> " + q.region->name;
    }
    // A collision-free start near the scene's (ours and FCL agree it is free).
    const auto& joints = wm::Pr2RightArmJoints();
    bool found = false;
    for (int t = 0; t < 100000 && !found; ++t) {
      for (int j = 0; j < 7; ++j) {
        double v = base.robot.right_arm[j] + u(rng);
        if (!joints[j].continuous) v = std::clamp(v, joints[j].lower, joints[j].upper);
        q.start.q[j] = v;
      }
      found = !q.variant->planner->checker().InCollision(q.start) &&
              !q.variant->fcl->InCollision(q.start, {});
    }
    if (!found) {
      std::fprintf(stderr, "motion_bench: no collision-free start for query %d\n", i);
      return 1;
    }
    queries.push_back(std::move(q));
  }

  // Run.
  std::vector<Record> records(queries.size());
  std::size_t placements_total = 0, place_queries = 0;
  double suggest_s_total = 0.0;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const Query& q = queries[i];
    Record& rec = records[i];
    const pm::PickPlacePlanner& planner = *q.variant->planner;
    const wm::WorldModel& world = *q.variant->world;
    const bool pick = q.kind == 1;
    const wm::ObjectModel* object = pick ? world.FindObject(q.object_id) : nullptr;
    std::string support;
    std::vector<Eigen::Isometry3d> targets;
    const auto t0 = Clock::now();
    const double c0 = ThreadCpuSeconds();
    pm::ArmMotion m;
    if (pick) {
      m = planner.PlanPick(q.start, q.object_id, {}, pm::Deadline::In(10.0));
    } else {
      support = SupportOf(world, *q.region);
      const auto ts = Clock::now();
      targets = planner.SuggestPlacements(*q.held, *q.region);
      suggest_s_total += Seconds(ts);
      placements_total += targets.size();
      ++place_queries;
      m = planner.PlanPlace(q.start, targets, support, {}, pm::Deadline::In(10.0));
    }
    rec.time_s = Seconds(t0);
    rec.cpu_s = ThreadCpuSeconds() - c0;
    rec.status = m.status;
    rec.tier = m.tier;
    rec.reason = m.reason;
    rec.log = m.log;
    rec.candidates_failed = static_cast<int>(m.log.size());
    if (m.status != pm::MotionStatus::kSolved || m.segments.size() != 3) {
      if (!pick && m.status == pm::MotionStatus::kTooShort && !targets.empty()) {
        // Why the first placement's approach and retreat stop, for its nearest free IK solution.
        const SegmentQueries sq = PlaceQueries(q.start.held->id, support, {}, params.noise_band_m);
        const Eigen::Isometry3d X_tool =
            targets.front() * wm::PoseOf(q.start.held->shape_tool).inverse();
        auto sols = planner.ik().Solve(q.start.torso_m, X_tool);
        std::stable_sort(sols.begin(), sols.end(), [&](const auto& a, const auto& b) {
          return pm::JointDistance(a, q.start.q) < pm::JointDistance(b, q.start.q);
        });
        for (const auto& qs : sols) {
          pm::RobotState at = q.start;
          at.q = qs;
          if (planner.checker().InCollision(at, sq.line)) continue;
          rec.log.push_back(
              "diagnosis, placement 1: approach (solved backwards) " +
              ExplainLineStop(planner, at, -pm::ApproachDirection(), sq.line, params.approach));
          pm::RobotState released = at;
          released.held.reset();
          released.gripper_opening_m = wm::kGripperMaxOpening;
          rec.log.push_back(
              "diagnosis, placement 1: retreat " +
              ExplainLineStop(planner, released, pm::RetreatDirection(), sq.depart, params.depart));
          break;
        }
      }
      if (verbose) {
        std::printf("#%03zu %-26s %s: %s\n", i, q.label.c_str(), pm::MotionStatusName(m.status),
                    m.reason.c_str());
      }
      continue;
    }
    const std::string handled = pick ? q.object_id : q.start.held->id;
    const std::set<std::string> ignore = TierIgnore(world, handled, m.tier);
    const SegmentQueries sq = pick ? PickQueries(*object, ignore, params.noise_band_m)
                                   : PlaceQueries(handled, support, ignore, params.noise_band_m);
    // FCL, densely, every segment under its own query.
    for (std::size_t k = 0; k < 3 && !rec.fcl_colliding; ++k) {
      const pm::RobotState like = SegmentState(q.start, m, object, k);
      const pm::CollisionQuery& cq = k == 0 ? sq.move : k == 1 ? sq.line : sq.depart;
      const int bad = FclFirstCollision(*q.variant->fcl, like, m.segments[k].path, cq, 0.01, 0.01,
                                        &rec.fcl_states);
      if (bad >= 0) {
        rec.fcl_colliding = true;
        rec.fcl_segment = m.segments[k].name + " (segment " + std::to_string(bad) + " of " +
                          std::to_string(m.segments[k].path.size() - 1) + ")";
      }
    }
    // The parts of the winning candidate, replayed with the same calls the planner makes:
    // the goal's IK with its collision filter, the two straight lines, the move.
    const pm::RobotState at = [&] {
      pm::RobotState s = SegmentState(q.start, m, object, 1);
      s.q = m.segments[1].path.back();
      return s;
    }();
    const Eigen::Isometry3d X_goal =
        pick ? m.grasp->X_base_tool
             : m.X_base_object_placed * wm::PoseOf(q.start.held->shape_tool).inverse();
    {
      const auto a = Clock::now();
      const auto sols = planner.ik().Solve(q.start.torso_m, X_goal);
      pm::RobotState s = at;
      int kept = 0;
      for (const auto& qs : sols) {
        if (kept >= params.max_ik_solutions) break;
        s.q = qs;
        kept += !planner.checker().InCollision(s, sq.line);
      }
      rec.ik_s = Seconds(a);
    }
    {
      const auto a = Clock::now();
      pm::PlanApproach(planner.ik(), planner.checker(), at, pm::ApproachDirection(), sq.line,
                       params.approach);
      pm::RobotState from = SegmentState(q.start, m, object, 2);
      from.q = at.q;
      pm::PlanStraightLine(planner.ik(), planner.checker(), from, pm::RetreatDirection(), sq.depart,
                           params.depart);
      rec.lines_s = Seconds(a);
    }
    {
      const auto a = Clock::now();
      const pm::MoveResult mr = pm::PlanMove(planner.checker(), q.start, m.segments[1].path.front(),
                                             sq.move, params.move, pm::Deadline::In(10.0));
      rec.move_s = Seconds(a);
      rec.move_attempts = mr.attempts;
      rec.move_rejected = mr.simplified_rejected;
    }
    // OMPL defaults + FCL on the same move.
    rec.ompl_run = true;
    rec.ompl =
        PlanOmplDefault(*q.variant->fcl, q.start, m.segments[1].path.front(), sq.move, ompl_time_s);
    if (verbose) {
      std::printf(
          "#%03zu %-26s ours %s tier %d %6.1f ms (move %5.1f, lines %5.1f, IK %4.2f)%s | OMPL %s "
          "%7.1f ms%s\n",
          i, q.label.c_str(), pm::MotionStatusName(m.status), static_cast<int>(m.tier),
          1e3 * rec.time_s, 1e3 * rec.move_s, 1e3 * rec.lines_s, 1e3 * rec.ik_s,
          rec.fcl_colliding ? (" FCL COLLISION in " + rec.fcl_segment).c_str() : "",
          rec.ompl.solved ? "solved" : "FAILED", 1e3 * rec.ompl.time_s,
          rec.ompl.colliding ? " (path collides)" : "");
    }
  }

  // Tables.
  struct Row {
    std::string name;
    int n = 0, solved = 0, tier_above_1 = 0, fcl_bad = 0, ompl_n = 0, ompl_solved = 0, ompl_bad = 0;
    std::vector<double> ours, ours_cpu, ours_move, ompl, ompl_plus_lines;
  };
  std::vector<Row> rows(5);
  for (int k = 1; k <= 4; ++k) rows[k].name = kKindNames[k];
  rows[0].name = "all";
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const Record& r = records[i];
    for (Row* row : {&rows[0], &rows[queries[i].kind]}) {
      ++row->n;
      row->ours.push_back(r.time_s);
      row->ours_cpu.push_back(r.cpu_s);
      if (r.status == pm::MotionStatus::kSolved) {
        ++row->solved;
        row->tier_above_1 += r.tier != pm::SuggestionTier::kCollisionFree;
        row->fcl_bad += r.fcl_colliding;
        row->ours_move.push_back(r.move_s);
      }
      if (r.ompl_run) {
        ++row->ompl_n;
        row->ompl_solved += r.ompl.solved;
        row->ompl_bad += r.ompl.solved && r.ompl.colliding;
        row->ompl.push_back(r.ompl.time_s);  // failures count at their time limit
        row->ompl_plus_lines.push_back(r.ompl.time_s + r.lines_s);
      }
    }
  }
  std::printf(
      "\nOurs: PickPlacePlanner, default parameters (RRT-Connect with the dense motion validator\n"
      "at %.0f cm, simplification, re-validation); time per query from the call to its return\n"
      "(places: + SuggestPlacements), wall clock; CPU = this thread's CPU time (the machine may "
      "be\n"
      "shared); checker construction excluded. 'move' = the move part of ours (replayed, see\n"
      "below). OMPL defaults: SimpleSetup + RRT-Connect (default range, default motion "
      "validator),\n"
      "FCL state validity, simplifyMax, %.0f s limit, planning the move to our approach's start.\n"
      "FCL-colld: returned paths that FCL finds in collision, every 1 cm of robot-point motion "
      "and\n"
      "0.01 rad, under each segment's own collision rules. ratio move = OMPL median / our move\n"
      "median; ratio whole = median of (OMPL move + our straight lines) / median of ours. OMPL\n"
      "medians include failures at the time limit.\n\n",
      100 * params.move.check_resolution_m, ompl_time_s);
  const char* kHeader =
      "| %-24s | %3s | %12s | %6s | %7s | %7s | %7s | %7s | %9s || %14s | %7s | %7s | %9s | %6s | "
      "%6s |\n";
  std::printf(kHeader, "query kind", "n", "ours solved", "tier>1", "med ms", "p95 ms", "CPU ms",
              "move ms", "FCL-colld", "OMPL solved", "med ms", "p95 ms", "FCL-colld", "ratio",
              "ratio");
  std::printf(kHeader, "", "", "", "", "", "", "median", "median", "", "", "", "", "", "move",
              "whole");
  std::printf("|%s|\n", std::string(170, '-').c_str());
  for (int k : {1, 2, 3, 4, 0}) {
    const Row& r = rows[k];
    const double ours_med = Percentile(r.ours, 0.5);
    const double ompl_med = Percentile(r.ompl, 0.5);
    const double move_med = Percentile(r.ours_move, 0.5);
    char solved[32], osolved[32];
    std::snprintf(solved, sizeof solved, "%d (%.1f%%)", r.solved,
                  100.0 * r.solved / std::max(1, r.n));
    std::snprintf(osolved, sizeof osolved, "%d/%d (%.0f%%)", r.ompl_solved, r.ompl_n,
                  100.0 * r.ompl_solved / std::max(1, r.ompl_n));
    std::printf(
        "| %-24s | %3d | %12s | %6d | %7.1f | %7.1f | %7.1f | %7.2f | %9d || %14s | %7.1f | %7.1f "
        "| "
        "%9d | %6.0f | %6.1f |\n",
        r.name.c_str(), r.n, solved, r.tier_above_1, 1e3 * ours_med, 1e3 * Percentile(r.ours, 0.95),
        1e3 * Percentile(r.ours_cpu, 0.5), 1e3 * move_med, r.fcl_bad, osolved, 1e3 * ompl_med,
        1e3 * Percentile(r.ompl, 0.95), r.ompl_bad, ompl_med / move_med,
        Percentile(r.ompl_plus_lines, 0.5) / ours_med);
  }

  // Where our time goes.
  std::vector<double> mv, ln, ik, rest, tot;
  std::size_t fcl_states = 0;
  for (const auto& r : records) {
    fcl_states += r.fcl_states;
    if (r.status != pm::MotionStatus::kSolved) continue;
    mv.push_back(r.move_s);
    ln.push_back(r.lines_s);
    ik.push_back(r.ik_s);
    tot.push_back(r.time_s);
    rest.push_back(r.time_s - r.move_s - r.lines_s - r.ik_s);
  }
  const auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / v.size();
  };
  std::printf(
      "\nOur time on solved queries (the winning candidate's parts replayed with the same\n"
      "calls; 'rest' = total - parts: grasp/placement suggestion, candidates that failed,\n"
      "start checks, tiers; negative when the replayed move took longer than the planner's "
      "own):\n");
  std::printf("| %-44s | %8s | %8s | %8s |\n", "part", "med ms", "mean ms", "share");
  std::printf("|%s|\n", std::string(79, '-').c_str());
  const double mt = mean(tot);
  for (const auto& [name, v] : std::vector<std::pair<std::string, const std::vector<double>*>>{
           {"move (PlanMove: OMPL, dense checks, simplify)", &mv},
           {"straight lines (approach + lift/retreat)", &ln},
           {"goal IK (+ its collision filter)", &ik},
           {"rest", &rest},
           {"total", &tot}}) {
    std::printf("| %-44s | %8.2f | %8.2f | %7.1f%% |\n", name.c_str(), 1e3 * Percentile(*v, 0.5),
                1e3 * mean(*v), 100 * mean(*v) / mt);
  }
  std::printf("| %-44s | %8s | %8.1f | %8s |\n", "checker construction, per world (excluded)", "",
              1e3 * mean([&] {
                std::vector<double> b;
                for (const auto& v : variants) b.push_back(v->planner_build_s);
                return b;
              }()),
              "-");
  std::printf(
      "checker construction: PickPlacePlanner builds its collision checker once per world\n"
      "revision, which then serves every query on it; excluded from the per-query times.\n");
  if (place_queries > 0) {
    std::printf(
        "SuggestPlacements: %.2f ms mean per place query, %.1f placements (in ours' time)\n",
        1e3 * suggest_s_total / place_queries,
        static_cast<double>(placements_total) / place_queries);
  }
  {
    int straight = 0, planned = 0, attempts = 0, rejected = 0;
    for (const auto& r : records) {
      if (r.status != pm::MotionStatus::kSolved) continue;
      if (r.move_attempts == 0) {
        ++straight;
      } else {
        ++planned;
        attempts += r.move_attempts;
        rejected += r.move_rejected;
      }
    }
    std::printf(
        "replayed moves: %d a straight joint-space line (no OMPL), %d planned (%.2f attempts "
        "each, %d simplified paths rejected by the dense re-check)\n",
        straight, planned, planned ? static_cast<double>(attempts) / planned : 0.0, rejected);
  }
  std::printf("FCL dense re-check of our paths: %zu states in all\n", fcl_states);

  // Targets.
  const Row& all = rows[0];
  const double rate = 100.0 * all.solved / std::max(1, all.n);
  const double med = 1e3 * Percentile(all.ours, 0.5);
  std::printf(
      "\nTargets (issue 4): success >= 99 %% : %.1f %% %s; median <= 50 ms : %.1f ms %s; "
      "paths colliding under FCL = 0 : %d %s\n",
      rate, rate >= 99.0 ? "MET" : "MISSED", med, med <= 50.0 ? "MET" : "MISSED", all.fcl_bad,
      all.fcl_bad == 0 ? "MET" : "MISSED");
  int shown = 0;
  for (std::size_t i = 0; i < records.size(); ++i) {
    const Record& r = records[i];
    if (r.status == pm::MotionStatus::kSolved && !r.fcl_colliding) continue;
    if (shown++ == 0) std::printf("failing queries:\n");
    std::printf("  #%03zu %-22s %s: %s%s\n", i, queries[i].label.c_str(),
                pm::MotionStatusName(r.status), r.reason.c_str(),
                r.fcl_colliding ? ("FCL collision in " + r.fcl_segment).c_str() : "");
    for (std::size_t k = r.log.size() > 12 ? r.log.size() - 12 : 0; k < r.log.size(); ++k) {
      std::printf("        %s\n", r.log[k].c_str());
    }
  }
  return rate >= 99.0 && med <= 50.0 && all.fcl_bad == 0 ? 0 : 1;
}
