// pickplace plan-motion: one pick or place motion in a scene, from the scene's arm configuration,
// with its JSON report and a picture.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "apps/cli.h"
#include "apps/commands.h"
#include "apps/profile_option.h"
#include "drivers/pictures/map_pictures.h"
#include "drivers/sim/simulated_pr2.h"
#include "executive/json_writer.h"
#include "pipeline/perception.h"
#include "planning/motion/pick_place.h"
#include "planning/motion/trajectory_validity.h"
#include "worldmodel/scene_yaml.h"
#include "worldmodel/world_from_scene.h"

namespace pickplace::apps {

using executive::JsonWriter;
using executive::WriteProfileJson;
namespace {

namespace fs = std::filesystem;
namespace pm = planning::motion;

std::string IdList(const worldmodel::WorldModel& world) {
  std::string s;
  for (const auto& o : world.objects) s += (s.empty() ? "" : ", ") + o.id;
  return s.empty() ? "none" : s;
}

// The support a region's floor lies on: the planner's rule (worldmodel::SupportUnder).
std::string SupportOf(const worldmodel::WorldModel& world, const worldmodel::Region& region) {
  return worldmodel::SupportUnder(world, region);
}

void WriteJoints(JsonWriter& j, const char* key, const worldmodel::ArmJoints& q) {
  j.BeginArray(key);
  for (double v : q) j.Value(nullptr, v);
  j.EndArray();
}

worldmodel::Rgb SegmentColour(const std::string& name) {
  if (name == "move") return {60, 110, 220};
  if (name == "approach") return {240, 150, 30};
  return {170, 60, 200};  // lift, retreat
}

// One plan-motion request: the world it plans in and what it asks for.
struct MotionRequest {
  std::string scene_path;
  const worldmodel::Scene* scene = nullptr;
  const worldmodel::WorldModel* world = nullptr;
  bool truth = false;  // the world is the scene's ground truth
  bool pick = true;    // a pick, else a place
  std::string id;      // the object
  const worldmodel::ObjectModel* object = nullptr;
  std::string region_option;  // --region
  std::string region_name;    // the region placed into (places only)
  std::set<std::string> protect;
  pm::PickPlaceParams params;
  const executive::Profile* profile = nullptr;  // the parameters it ran with
  pm::RobotState start;
  std::vector<worldmodel::Region> regions;
  bool quiet = false;
};

// Plans the pick, or the place as if held: in the grasp a pick of it from where it stands would
// use (or, when none is found, its first grasp), carried from the scene's arm configuration
// (req->start then holds it).
pm::ArmMotion PlanRequested(const pm::PickPlacePlanner& planner, const pm::Deadline& deadline,
                            MotionRequest* req) {
  MotionRequest& q = *req;
  const worldmodel::WorldModel& world = *q.world;
  if (q.pick) {
    if (!q.quiet) std::printf("planning a pick of %s ...\n", q.id.c_str());
    return planner.PlanPick(q.start, q.id, q.protect, deadline);
  }
  q.region_name = q.region_option;
  const worldmodel::Region* region = nullptr;
  for (const auto& r : q.regions) {
    if (r.name == q.region_name) region = &r;
  }
  if (!region) throw std::runtime_error("no region '" + q.region_name + "' in " + q.scene_path);
  const pm::ArmMotion pick = planner.PlanPick(q.start, q.id, {}, deadline);
  std::optional<pm::Grasp> grasp = pick.grasp;
  if (!grasp) {
    const auto grasps = pm::SuggestGrasps(*q.object, world, q.params.grasps);
    if (grasps.empty()) throw std::runtime_error(q.id + " is too wide for the gripper");
    grasp = grasps.front();
  }
  q.start.held = pm::PickPlacePlanner::Held(*q.object, *grasp);
  q.start.gripper_opening_m = grasp->width_m;
  const auto targets = planner.SuggestPlacements(*q.object, *region);
  if (targets.empty()) {
    std::string occupants;
    for (const auto& o : world.collision_map.OverlappingObjects(worldmodel::Shape(region->box))) {
      if (o != q.id && world.FindObject(o)) occupants += (occupants.empty() ? "" : ", ") + o;
    }
    throw std::runtime_error("no clear placement for " + q.id + " in " + q.region_name +
                             (occupants.empty() ? std::string(" (nothing fits)")
                                                : " (it is occupied by " + occupants + ")"));
  }
  if (!q.quiet) {
    std::printf("planning a place of %s in %s (%zu placements) ...\n", q.id.c_str(),
                q.region_name.c_str(), targets.size());
  }
  return planner.PlanPlace(q.start, targets, SupportOf(world, *region), q.protect, deadline);
}

// motion.json's head: the status, the request, the attempts and the parameters.
void WriteMotionHead(JsonWriter& j, const MotionRequest& q, const pm::ArmMotion& motion) {
  j.Value("status", pm::MotionStatusName(motion.status));
  if (!motion.reason.empty()) j.Value("reason", motion.reason);
  j.Value("kind", q.pick ? "pick" : "place");
  j.Value("object", q.id);
  if (!q.region_name.empty()) j.Value("region", q.region_name);
  j.Value("scene", q.scene_path);
  j.Value("world_model", q.truth ? "ground truth" : "perceived");
  j.Value("planner", q.params.move.planner);
  j.Value("tier", static_cast<int>(motion.tier));
  j.BeginArray("colliding_objects");
  for (const auto& o : motion.colliding_objects) j.Value(nullptr, o);
  j.EndArray();
  if (motion.grasp) j.Value("grasp", motion.grasp->name);
  j.BeginArray("attempts");
  for (const auto& line : motion.log) j.Value(nullptr, line);
  j.EndArray();
  j.Value("planning_time_s", motion.planning_time_s);
  j.BeginObject("params");
  j.Value("check_resolution_m", q.params.move.check_resolution_m);
  j.Value("approach_desired_m", q.params.approach.desired_length_m);
  j.Value("approach_min_m", q.params.approach.min_length_m);
  j.Value("sphere_padding_m", q.params.checker.robot.padding_m);
  j.EndObject();
  if (q.profile) WriteProfileJson(j, "profile", *q.profile);
}

// motion.json (what the motion sweeps through, segment by segment: trajectory validity) and the
// picture's frames and tool path.
std::string MotionJson(const MotionRequest& q, const pm::ArmMotion& motion,
                       std::vector<drivers::MotionPictureFrame>* frames,
                       std::vector<Eigen::Vector3d>* tool_path) {
  const pm::RobotState& start = q.start;
  pm::TrajectoryValidity validity(q.world->collision_map, 1, q.params.checker.robot);
  JsonWriter j;
  j.BeginObject();
  WriteMotionHead(j, q, motion);
  std::set<std::string> all_objects, all_regions;
  j.BeginArray("segments");
  for (const auto& s : motion.segments) {
    pm::RobotState like = start;
    if (!s.holding) like.held.reset();
    if (s.holding && !like.held && motion.grasp)
      like.held = pm::PickPlacePlanner::Held(*q.object, *motion.grasp);
    const pm::SweptOverlaps& o = validity.Overlaps(like, s.path, q.regions);
    j.BeginObject();
    j.Value("name", s.name);
    j.Value("holding", s.holding);
    if (s.name != "move") {
      j.Value("achieved_length_m", s.achieved_length_m);
      j.Value("fraction", s.fraction);
    }
    j.Value("length_rad", pm::PathLengthRad(s.path));
    j.BeginArray("overlaps_objects");
    for (const auto& x : o.objects) {
      j.Value(nullptr, x);
      all_objects.insert(x);
    }
    j.EndArray();
    j.BeginArray("overlaps_regions");
    for (const auto& x : o.regions) {
      j.Value(nullptr, x);
      all_regions.insert(x);
    }
    j.EndArray();
    j.BeginArray("waypoints");
    for (const auto& w : s.path) WriteJoints(j, nullptr, w);
    j.EndArray();
    j.EndObject();
    // Picture frames: every waypoint of the straight lines, a few of the move.
    const std::size_t stride = s.name == "move" ? std::max<std::size_t>(1, s.path.size() / 3) : 5;
    for (std::size_t i = 0; i < s.path.size(); ++i) {
      const Eigen::Isometry3d X_tool = worldmodel::RightArmToolPose(start.torso_m, s.path[i]);
      tool_path->push_back(X_tool.translation());
      if (i % stride != 0 && i + 1 != s.path.size()) continue;
      drivers::MotionPictureFrame f;
      for (const auto& sp :
           worldmodel::RightArmSpheres(start.torso_m, s.path[i], q.params.checker.robot)) {
        f.spheres.emplace_back(sp.centre, sp.radius_m);
      }
      if (like.held) f.held = worldmodel::TransformShape(like.held->shape_tool, X_tool);
      f.colour = SegmentColour(s.name);
      frames->push_back(std::move(f));
    }
  }
  j.EndArray();
  j.BeginArray("overlaps_objects");
  for (const auto& x : all_objects) j.Value(nullptr, x);
  j.EndArray();
  j.BeginArray("overlaps_regions");
  for (const auto& x : all_regions) j.Value(nullptr, x);
  j.EndArray();
  j.EndObject();
  return j.str();
}

// The terminal summary of a solved motion.
void PrintMotion(const MotionRequest& q, const pm::ArmMotion& motion, const std::string& out) {
  std::printf("%s of %s: solved in %.3f s, tier %d", q.pick ? "pick" : "place", q.id.c_str(),
              motion.planning_time_s, static_cast<int>(motion.tier));
  if (!motion.colliding_objects.empty()) {
    std::printf(", passes through");
    for (const auto& o : motion.colliding_objects) std::printf(" %s", o.c_str());
  }
  std::printf("\n");
  for (const auto& s : motion.segments) {
    std::printf("  %-8s %3zu waypoints", s.name.c_str(), s.path.size());
    if (s.name != "move")
      std::printf(", %.0f cm (%.0f %%)", 100 * s.achieved_length_m, 100 * s.fraction);
    std::printf("\n");
  }
  std::printf("wrote %s/motion.json and %s/motion.png\n", out.c_str(), out.c_str());
}

}  // namespace

int RunPlanMotion(const std::vector<std::string>& args) {
  ArgParser p(
      "plan-motion",
      "Plans one pick (move + approach + grasp + lift) or place (move + approach +\n"
      "release + retreat) of an object in a scene, from the scene's arm configuration,\n"
      "with the tiered suggestion of docs/architecture.md, \"Motion\". The world model comes from\n"
      "simulated clouds through the perception pipeline (or the scene's ground truth with\n"
      "--truth). Writes motion.json and motion.png.");
  p.AddOption("scene", "FILE", "the scene (YAML)", DefaultScenePath());
  p.AddOption("pick", "OBJECT", "plan a pick of this object");
  p.AddOption("place", "OBJECT", "plan a place of this object, as if held (with --region)");
  p.AddOption("region", "REGION", "where to place it: a region of the scene");
  p.AddOption("protect", "IDS", "comma-separated objects the motion must not pass through");
  p.AddOption("planner", "NAME",
              "the OMPL planner (RRTConnect, RRT, PRM, KPIECE1, ...; default: the profile's, "
              "RRTConnect)");
  p.AddOption("timeout", "SECONDS", "give up after this long", "10");
  p.AddOption("seed", "N", "sensor noise and OMPL seed", "1");
  p.AddOption("out", "DIR", "output folder (created)", "out/plan-motion");
  p.AddFlag("truth", "use the scene's ground truth instead of perceiving it");
  AddProfileOption(p);
  p.AddFlag("quiet", "print nothing but errors");
  p.AddFlag("verbose", "print every grasp or placement tried and why it failed");
  p.Parse(args);
  if (p.help_requested()) {
    std::cout << p.Help();
    return 0;
  }
  if (p.Has("pick") == p.Has("place"))
    throw UsageError("give one of --pick OBJECT or --place OBJECT");
  if (p.Has("place") && !p.Has("region")) throw UsageError("--place needs --region REGION");
  const bool quiet = p.Flag("quiet");
  const double timeout = p.GetDouble("timeout");
  if (!(timeout > 0)) throw UsageError("--timeout: expected a positive number of seconds");
  const std::uint64_t seed = p.GetUint("seed");
  const executive::Profile profile = ProfileOption(p);

  const worldmodel::Scene scene = worldmodel::LoadScene(p.Get("scene"));
  std::optional<worldmodel::WorldModel> truth_world;
  std::optional<pipeline::PerceptionResult> perceived;
  if (p.Flag("truth")) {
    truth_world = worldmodel::WorldModelFromScene(scene);
  } else {
    drivers::sim::SimulatedPr2 robot(scene, drivers::sim::SensorSimParams{}, seed);
    pipeline::Perception perception(profile.runner.perception);
    perceived = perception.Update(robot.Sense());
  }
  MotionRequest q;
  q.scene_path = p.Get("scene");
  q.scene = &scene;
  q.world = truth_world ? &*truth_world : &perceived->world;
  q.truth = truth_world.has_value();
  q.pick = p.Has("pick");
  q.id = q.pick ? p.Get("pick") : p.Get("place");
  if (!q.pick) q.region_option = p.Get("region");
  q.quiet = quiet;
  q.object = q.world->FindObject(q.id);
  if (!q.object) {
    throw std::runtime_error("no object '" + q.id + "' in the " +
                             std::string(q.truth ? "scene" : "perceived world model") +
                             " (objects: " + IdList(*q.world) + ")");
  }
  if (p.Has("protect")) {
    std::stringstream ss(p.Get("protect"));
    for (std::string item; std::getline(ss, item, ',');) {
      if (!item.empty()) q.protect.insert(item);
    }
  }
  q.params = profile.domain.motion;
  q.profile = &profile;
  if (p.Has("planner")) q.params.move.planner = p.Get("planner");
  q.params.move.seed = static_cast<unsigned>(seed);
  const auto planners = pm::MovePlannerNames();
  if (std::find(planners.begin(), planners.end(), q.params.move.planner) == planners.end()) {
    std::string names;
    for (const auto& n : planners) names += (names.empty() ? "" : ", ") + n;
    throw UsageError("--planner: unknown planner '" + q.params.move.planner + "' (one of " + names +
                     ")");
  }
  const pm::PickPlacePlanner planner(*q.world, q.params);
  q.start.torso_m = scene.robot.torso_m;
  q.start.q = scene.robot.right_arm;
  q.regions = worldmodel::RegionsInBase(scene);
  const pm::ArmMotion motion = PlanRequested(planner, pm::Deadline::In(timeout), &q);
  if (p.Flag("verbose")) {
    for (const auto& line : motion.log) std::printf("  %s\n", line.c_str());
  }

  const std::string out = p.Get("out");
  fs::create_directories(out);
  std::vector<drivers::MotionPictureFrame> frames;
  std::vector<Eigen::Vector3d> tool_path;
  std::ofstream(out + "/motion.json") << MotionJson(q, motion, &frames, &tool_path);
  const Eigen::Vector3d target = q.object->box.center();
  drivers::WriteMotionPicture(
      q.world->collision_map.known_objects(), frames, tool_path,
      {{"move", SegmentColour("move")},
       {"approach", SegmentColour("approach")},
       {q.pick ? "lift" : "retreat", SegmentColour("lift")}},
      // From behind the robot's right shoulder, high up: the reach
      // into the compartment through its open front.
      drivers::LookAtView(target + Eigen::Vector3d(-1.1, -0.6, 0.9), target), out + "/motion.png");
  if (motion.status != pm::MotionStatus::kSolved) {
    std::fprintf(stderr, "pickplace plan-motion: %s: %s (wrote %s/motion.json)\n",
                 pm::MotionStatusName(motion.status), motion.reason.c_str(), out.c_str());
    return 1;
  }
  if (!quiet) PrintMotion(q, motion, out);
  return 0;
}

}  // namespace pickplace::apps
