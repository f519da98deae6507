// pickplace plan-motion: one pick or place motion in a scene, from the scene's arm configuration,
// with its JSON report and a picture.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "apps/cli.h"
#include "apps/commands.h"
#include "apps/json_writer.h"
#include "drivers/pictures/map_pictures.h"
#include "drivers/sim/simulated_pr2.h"
#include "pipeline/perception.h"
#include "planning/motion/pick_place.h"
#include "planning/motion/trajectory_validity.h"
#include "worldmodel/scene_yaml.h"
#include "worldmodel/world_from_scene.h"

namespace pickplace::apps {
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

}  // namespace

int RunPlanMotion(const std::vector<std::string>& args) {
  ArgParser p("plan-motion",
              "Plans one pick (move + approach + grasp + lift) or place (move + approach +\n"
              "release + retreat) of an object in a scene, from the scene's arm configuration,\n"
              "with the tiered suggestion of DESIGN.md section 6. The world model comes from\n"
              "simulated clouds through the perception pipeline (or the scene's ground truth with\n"
              "--truth). Writes motion.json and motion.png.");
  p.AddOption("scene", "FILE", "the scene (YAML)", DefaultScenePath());
  p.AddOption("pick", "OBJECT", "plan a pick of this object");
  p.AddOption("place", "OBJECT", "plan a place of this object, as if held (with --region)");
  p.AddOption("region", "REGION", "where to place it: a region of the scene");
  p.AddOption("protect", "IDS", "comma-separated objects the motion must not pass through");
  p.AddOption("planner", "NAME", "the OMPL planner (RRTConnect, RRT, PRM, KPIECE1, ...)",
              "RRTConnect");
  p.AddOption("timeout", "SECONDS", "give up after this long", "10");
  p.AddOption("seed", "N", "sensor noise and OMPL seed", "1");
  p.AddOption("out", "DIR", "output folder (created)", "out/plan-motion");
  p.AddFlag("truth", "use the scene's ground truth instead of perceiving it");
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

  const worldmodel::Scene scene = worldmodel::LoadScene(p.Get("scene"));
  std::optional<worldmodel::WorldModel> truth_world;
  std::optional<pipeline::PerceptionResult> perceived;
  if (p.Flag("truth")) {
    truth_world = worldmodel::WorldModelFromScene(scene);
  } else {
    drivers::sim::SimulatedPr2 robot(scene, drivers::sim::SensorSimParams{}, seed);
    pipeline::Perception perception;
    perceived = perception.Update(robot.Sense());
  }
  const worldmodel::WorldModel& world = truth_world ? *truth_world : perceived->world;
  const std::string id = p.Has("pick") ? p.Get("pick") : p.Get("place");
  const worldmodel::ObjectModel* object = world.FindObject(id);
  if (!object) {
    throw std::runtime_error("no object '" + id + "' in the " +
                             std::string(truth_world ? "scene" : "perceived world model") +
                             " (objects: " + IdList(world) + ")");
  }
  std::set<std::string> protect;
  if (p.Has("protect")) {
    std::stringstream ss(p.Get("protect"));
    for (std::string item; std::getline(ss, item, ',');) {
      if (!item.empty()) protect.insert(item);
    }
  }
  pm::PickPlaceParams params;
  params.move.planner = p.Get("planner");
  params.move.seed = static_cast<unsigned>(seed);
  const auto planners = pm::MovePlannerNames();
  if (std::find(planners.begin(), planners.end(), params.move.planner) == planners.end()) {
    std::string names;
    for (const auto& n : planners) names += (names.empty() ? "" : ", ") + n;
    throw UsageError("--planner: unknown planner '" + params.move.planner + "' (one of " + names +
                     ")");
  }
  const pm::PickPlacePlanner planner(world, params);
  pm::RobotState start;
  start.torso_m = scene.robot.torso_m;
  start.q = scene.robot.right_arm;
  const pm::Deadline deadline = pm::Deadline::In(timeout);

  pm::ArmMotion motion;
  std::string region_name;
  std::vector<worldmodel::Region> regions = worldmodel::RegionsInBase(scene);
  if (p.Has("pick")) {
    if (!quiet) std::printf("planning a pick of %s ...\n", id.c_str());
    motion = planner.PlanPick(start, id, protect, deadline);
  } else {
    region_name = p.Get("region");
    const worldmodel::Region* region = nullptr;
    for (const auto& r : regions) {
      if (r.name == region_name) region = &r;
    }
    if (!region) throw std::runtime_error("no region '" + region_name + "' in " + p.Get("scene"));
    // As if held: in the grasp a pick of it from where it stands would use (or, when none is
    // found, its first grasp), carried from the scene's arm configuration.
    const pm::ArmMotion pick = planner.PlanPick(start, id, {}, deadline);
    std::optional<pm::Grasp> grasp = pick.grasp;
    if (!grasp) {
      const auto grasps = pm::SuggestGrasps(*object, world, params.grasps);
      if (grasps.empty()) throw std::runtime_error(id + " is too wide for the gripper");
      grasp = grasps.front();
    }
    start.held = pm::PickPlacePlanner::Held(*object, *grasp);
    start.gripper_opening_m = grasp->width_m;
    const auto targets = planner.SuggestPlacements(*object, *region);
    if (targets.empty()) {
      std::string occupants;
      for (const auto& o : world.collision_map.OverlappingObjects(worldmodel::Shape(region->box))) {
        if (o != id && world.FindObject(o)) occupants += (occupants.empty() ? "" : ", ") + o;
      }
      throw std::runtime_error("no clear placement for " + id + " in " + region_name +
                               (occupants.empty() ? std::string(" (nothing fits)")
                                                  : " (it is occupied by " + occupants + ")"));
    }
    if (!quiet) {
      std::printf("planning a place of %s in %s (%zu placements) ...\n", id.c_str(),
                  region_name.c_str(), targets.size());
    }
    motion = planner.PlanPlace(start, targets, SupportOf(world, *region), protect, deadline);
  }

  if (p.Flag("verbose")) {
    for (const auto& line : motion.log) std::printf("  %s\n", line.c_str());
  }
  // What the motion sweeps through, segment by segment (trajectory validity).
  pm::TrajectoryValidity validity(world.collision_map, 1, params.checker.robot);
  fs::create_directories(p.Get("out"));
  JsonWriter j;
  j.BeginObject();
  j.Value("status", pm::MotionStatusName(motion.status));
  if (!motion.reason.empty()) j.Value("reason", motion.reason);
  j.Value("kind", p.Has("pick") ? "pick" : "place");
  j.Value("object", id);
  if (!region_name.empty()) j.Value("region", region_name);
  j.Value("scene", p.Get("scene"));
  j.Value("world_model", truth_world ? "ground truth" : "perceived");
  j.Value("planner", params.move.planner);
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
  j.Value("check_resolution_m", params.move.check_resolution_m);
  j.Value("approach_desired_m", params.approach.desired_length_m);
  j.Value("approach_min_m", params.approach.min_length_m);
  j.Value("sphere_padding_m", params.checker.robot.padding_m);
  j.EndObject();
  std::set<std::string> all_objects, all_regions;
  j.BeginArray("segments");
  std::vector<drivers::MotionPictureFrame> frames;
  std::vector<Eigen::Vector3d> tool_path;
  for (const auto& s : motion.segments) {
    pm::RobotState like = start;
    if (!s.holding) like.held.reset();
    if (s.holding && !like.held && motion.grasp)
      like.held = pm::PickPlacePlanner::Held(*object, *motion.grasp);
    const pm::SweptOverlaps& o = validity.Overlaps(like, s.path, regions);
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
    for (const auto& q : s.path) WriteJoints(j, nullptr, q);
    j.EndArray();
    j.EndObject();
    // Picture frames: every waypoint of the straight lines, a few of the move.
    const std::size_t stride = s.name == "move" ? std::max<std::size_t>(1, s.path.size() / 3) : 5;
    for (std::size_t i = 0; i < s.path.size(); ++i) {
      const Eigen::Isometry3d X_tool = worldmodel::RightArmToolPose(start.torso_m, s.path[i]);
      tool_path.push_back(X_tool.translation());
      if (i % stride != 0 && i + 1 != s.path.size()) continue;
      drivers::MotionPictureFrame f;
      for (const auto& sp :
           worldmodel::RightArmSpheres(start.torso_m, s.path[i], params.checker.robot)) {
        f.spheres.emplace_back(sp.centre, sp.radius_m);
      }
      if (like.held) f.held = worldmodel::TransformShape(like.held->shape_tool, X_tool);
      f.colour = SegmentColour(s.name);
      frames.push_back(std::move(f));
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
  const std::string out = p.Get("out");
  std::ofstream(out + "/motion.json") << j.str();
  const Eigen::Vector3d target = object->box.center();
  drivers::WriteMotionPicture(
      world.collision_map.known_objects(), frames, tool_path,
      {{"move", SegmentColour("move")},
       {"approach", SegmentColour("approach")},
       {p.Has("pick") ? "lift" : "retreat", SegmentColour("lift")}},
      // From behind the robot's right shoulder, high up: the reach
      // into the compartment through its open front.
      drivers::LookAtView(target + Eigen::Vector3d(-1.1, -0.6, 0.9), target), out + "/motion.png");
  if (motion.status != pm::MotionStatus::kSolved) {
    std::fprintf(stderr, "pickplace plan-motion: %s: %s (wrote %s/motion.json)\n",
                 pm::MotionStatusName(motion.status), motion.reason.c_str(), out.c_str());
    return 1;
  }
  if (!quiet) {
    std::printf("%s of %s: solved in %.3f s, tier %d", p.Has("pick") ? "pick" : "place", id.c_str(),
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
  return 0;
}

}  // namespace pickplace::apps
