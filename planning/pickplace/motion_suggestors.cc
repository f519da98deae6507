#include "planning/pickplace/suggestors.h"

#include <algorithm>
#include <any>
#include <functional>
#include <sstream>
#include <utility>

#include "planning/motion/straight_line.h"
#include "planning/pickplace/domain.h"
#include "worldmodel/overlap.h"
#include "worldmodel/robot/pr2_arm.h"
#include "worldmodel/shape.h"

namespace pickplace::planning::pickplace::internal {

using hpn::Candidate;
using hpn::CandidateStream;
using hpn::Fluent;
using hpn::Suggestor;
using hpn::SuggestQuery;

namespace {

std::string Seconds(double s) {
  std::ostringstream out;
  out.precision(2);
  out << std::fixed << s << " s";
  return out.str();
}

std::string MotionLabel(const MotionVolume& volume) {
  std::string label = volume.id + " tier " + std::to_string(static_cast<int>(volume.motion.tier));
  if (!volume.motion.colliding_objects.empty()) {
    label += " via";
    for (const auto& id : volume.motion.colliding_objects) label += " " + id;
  }
  return label;
}

// Plans (or recalls from the world's memo) a motion, with statistics and a log line.
motion::ArmMotion Memoised(Context& ctx, const PickPlaceWorld& world, const std::string& key,
                           const std::string& what,
                           const std::function<motion::ArmMotion()>& plan) {
  DomainStats& stats = ctx.Stats();
  if (const std::any* hit = world.FindSuggestion(key)) {
    ++stats.motion_memo_hits;
    return std::any_cast<const motion::ArmMotion&>(*hit);
  }
  PlannerOf(world, ctx);  // its construction is counted apart
  const double t0 = CpuNow();
  motion::ArmMotion m = plan();
  const double cpu = CpuNow() - t0;
  stats.motion_cpu_s += cpu;
  ++stats.motions_planned;
  std::string line = what + ": ";
  if (m.status == motion::MotionStatus::kSolved) {
    line += "tier " + std::to_string(static_cast<int>(m.tier));
    if (!m.colliding_objects.empty()) {
      line += " through";
      for (const auto& id : m.colliding_objects) line += " " + id;
    }
    // Why the collision-free tier did not do: its last word.
    std::string tier1;
    for (const auto& l : m.log) {
      if (l.rfind("tier 1, ", 0) == 0) tier1 = l.substr(8);
    }
    if (m.tier != motion::SuggestionTier::kCollisionFree && !tier1.empty()) {
      line += " (tier 1: " + tier1 + ")";
    }
  } else {
    ++stats.motions_failed;
    line += std::string(motion::MotionStatusName(m.status)) + " (" + m.reason + ")";
  }
  stats.log.push_back(line + " (" + Seconds(cpu) + " CPU, revision " +
                      std::to_string(world.revision()) + ")");
  world.StoreSuggestion(key, m);
  return m;
}

// Where a motion can start (docs/architecture.md, "Motion": a motion always starts where the arm
// is). As the arm is; or, when its fingers still touch objects it has just released (a place's
// retreat cut short under a shelf ends within the collision padding of the object it set down),
// after a short departure along which the fingers may touch those objects (the grasp rule of
// docs/architecture.md, "The three-layer collision map", reversed): a straight line back and up
// (the retreat direction) or straight back, to the first configuration that touches nothing;
// failing both, the smallest joint step that frees the arm. Stereo and laser cells the arm is in do
// not stop it leaving; a fixed object (a shelf refitted by the latest perception) only when the arm
// is free after at most 3 cm straight back.
struct MotionStart {
  motion::RobotState state;
  motion::ArmPath depart;  ///< from the arm's configuration to state.q; empty when not needed
};

MotionStart StartOfMotion(const PickPlaceWorld& world, const motion::PickPlacePlanner& planner) {
  MotionStart out{world.robot().arm, {}};
  motion::CollisionQuery normal;
  if (out.state.held) normal.arm.ignore_objects = {out.state.held->id};
  const auto contacts = planner.checker().Contacts(out.state, normal);
  if (contacts.empty()) return out;
  motion::CollisionQuery leaving = normal;
  // A fixed part of the world (the shelf a retreat ended under, refitted a few millimetres lower
  // by the next perception) may touch the arm's padding only: then the arm leaves straight back,
  // and must be free within kFixedDepartM, a little more than the padding.
  constexpr double kFixedDepartM = 0.03;
  bool fixed_contact = false;
  for (const auto& c : contacts) {
    if (c.self || c.part != motion::CollisionContact::Part::kArm) return out;
    // Stereo or laser cells where the arm is now are not obstacles (the arm is there: they are
    // noise, or the arm itself seen by the sensors); leaving may pass through them.
    if (c.hit.layer == worldmodel::CollisionLayer::kStereoPoints) {
      leaving.arm.ignore_stereo_points = true;
      continue;
    }
    if (c.hit.layer == worldmodel::CollisionLayer::kLaserPoints) {
      leaving.arm.ignore_laser_points = true;
      continue;
    }
    const worldmodel::ObjectModel* o = world.model().FindObject(c.hit.object_id);
    fixed_contact = fixed_contact || o == nullptr || !o->movable;
    leaving.arm.ignore_objects.insert(c.hit.object_id);
  }
  motion::StraightLineParams line_params = world.motion_params().depart;
  line_params.min_length_m = 0.0;
  std::vector<Eigen::Vector3d> directions = {Eigen::Vector3d(-1, 0, 0)};
  if (!fixed_contact) directions.insert(directions.begin(), motion::RetreatDirection());
  const Eigen::Vector3d p0 =
      worldmodel::RightArmToolPose(out.state.torso_m, out.state.q).translation();
  for (const Eigen::Vector3d& direction : directions) {
    const motion::StraightLineResult line = motion::PlanStraightLine(
        planner.ik(), planner.checker(), out.state, direction, leaving, line_params);
    motion::RobotState s = out.state;
    for (std::size_t i = 1; i < line.path.size(); ++i) {
      s.q = line.path[i];
      if (fixed_contact &&
          (worldmodel::RightArmToolPose(s.torso_m, s.q).translation() - p0).norm() >
              kFixedDepartM) {
        break;
      }
      if (planner.checker().InCollision(s, normal)) continue;
      out.depart.assign(line.path.begin(), line.path.begin() + static_cast<long>(i) + 1);
      out.state = s;
      return out;
    }
  }
  if (fixed_contact) return out;
  // Blocked (by the shelf above, or the arm's reach): a small joint-space step away, the smallest
  // that frees the arm, each joint in turn (PathIsValid keeps it within the joint limits).
  const double resolution = world.motion_params().move.check_resolution_m;
  for (double step : {0.05, 0.1, 0.2, 0.3}) {
    for (int joint : {1, 3, 5, 0, 2, 4, 6}) {
      for (double sign : {-1.0, 1.0}) {
        motion::RobotState s = out.state;
        s.q[joint] += sign * step;
        if (planner.checker().InCollision(s, normal)) continue;
        if (!motion::PathIsValid(planner.checker(), out.state, {out.state.q, s.q}, leaving,
                                 resolution)) {
          continue;
        }
        out.depart = {out.state.q, s.q};
        out.state = s;
        return out;
      }
    }
  }
  return out;
}

// Plans from StartOfMotion and prepends the departure to the motion's first segment.
motion::ArmMotion FromHere(
    const PickPlaceWorld& world, const motion::PickPlacePlanner& planner,
    const std::function<motion::ArmMotion(const motion::RobotState&)>& plan) {
  const MotionStart start = StartOfMotion(world, planner);
  motion::ArmMotion m = plan(start.state);
  if (m.status == motion::MotionStatus::kSolved && !start.depart.empty() && !m.segments.empty()) {
    // Its own segment, so that the robot's contacts name it: the fingers leaving what they just
    // let go of may touch it, as the grasp rule allows them approaching it.
    motion::MotionSegment depart{"depart", start.depart, m.segments.front().holding, 0.0, 1.0};
    m.segments.insert(m.segments.begin(), std::move(depart));
    m.log.push_back("departed " + std::to_string(start.depart.size() - 1) +
                    " steps from the objects the fingers touched at the start");
  }
  return m;
}

// Where `model` may be set down in `target` (only wholly inside it, under strict_in). In a
// parking space of the generator's (a parking region the world does not name) a box is tried at
// the space's yaw first (SuggestPlacements' prefer_region_yaw), before the placements turned by
// PickPlaceParams::placement_turns_rad: the generator checked the fresh grasps that fetch it at
// that yaw, and a box set down turned can be left at the edge of reach with no grasp that fits
// under the shelf.
std::vector<Eigen::Isometry3d> PlacementsInto(
    const Context& ctx, const PickPlaceWorld& world, const motion::PickPlacePlanner& planner,
    const worldmodel::ObjectModel& model, const worldmodel::Region& target,
    const std::optional<Eigen::Isometry3d>& X_tool_object = std::nullopt) {
  const bool parking_space =
      target.kind == worldmodel::RegionKind::kParking && world.FindRegion(target.name) == nullptr;
  std::vector<Eigen::Isometry3d> targets =
      planner.SuggestPlacements(model, target, X_tool_object, parking_space);
  if (ctx.params.strict_in) {
    targets.erase(std::remove_if(targets.begin(), targets.end(),
                                 [&](const Eigen::Isometry3d& X) {
                                   return !worldmodel::ContainedIn(MovedObject(model, X).shape(),
                                                                   target.box);
                                 }),
                  targets.end());
  }
  return targets;
}

// The place of `object` into `target` that would follow `pick` (from the end of its lift, in its
// grasp), any movable object aside: HoldingFor's check, made before the pick (memoised per
// revision).
motion::ArmMotion PlaceAfterPick(Context& ctx, const PickPlaceWorld& world,
                                 const std::string& object, const motion::ArmMotion& pick,
                                 const worldmodel::Region& target) {
  const std::string key = "place-after-pick|" + object + "|" + pick.grasp->name + "|" + target.name;
  return Memoised(
      ctx, world, key,
      "place " + object + " in " + target.name + " after [" + pick.grasp->name + "]", [&] {
        const motion::PickPlacePlanner& planner = PlannerOf(world, ctx);
        const worldmodel::ObjectModel& model = *world.model().FindObject(object);
        motion::RobotState after = world.robot().arm;
        after.q = pick.segments.back().path.back();
        after.held = motion::PickPlacePlanner::Held(model, *pick.grasp);
        after.gripper_opening_m = std::min(pick.grasp->width_m, worldmodel::kGripperMaxOpening);
        return planner.PlanPlace(after, PlacementsInto(ctx, world, planner, model, target),
                                 SupportUnder(world, target), {},
                                 motion::Deadline::In(ctx.params.motion_time_limit_s));
      });
}

}  // namespace

Suggestor PickMotionSuggestor(const std::shared_ptr<Context>& ctx, std::string object) {
  Suggestor s;
  s.name = kPickMotionSuggestor;
  s.from_level = 3;
  s.depends_on_goal = true;  // the objects the goal protects
  s.suggest = [ctx, object](const SuggestQuery& q) -> CandidateStream {
    ++ctx->Stats().pick_motion_calls;
    const PickPlaceWorld& world = Pp(q.world);
    if (world.robot().arm.held || world.model().FindObject(object) == nullptr) {
      return hpn::StreamOf({});
    }
    const auto& grasp = q.earlier.Get<motion::Grasp>(kGraspSuggestor);
    std::set<std::string> protect = ProtectedObjects(q.goal);
    protect.erase(object);
    const std::string key = "pick|" + object + "|" + grasp.name + "|" + SetText(protect);
    const motion::ArmMotion m =
        Memoised(*ctx, world, key, "pick " + object + " [" + grasp.name + "]", [&] {
          const motion::PickPlacePlanner& planner = PlannerOf(world, *ctx);
          return FromHere(world, planner, [&](const motion::RobotState& from) {
            return planner.PlanPickWithGrasps(
                from, object, {grasp}, protect,
                motion::Deadline::In(ctx->params.motion_time_limit_s));
          });
        });
    if (m.status != motion::MotionStatus::kSolved) return hpn::StreamOf({});
    // Picked for a region (the goal's HoldingFor(X, R)): only a pick the place into R can follow.
    // Else the monitor finds HoldingFor false after the pick, and the object is put down and
    // picked again.
    if (ctx->params.pick_checks_holding_for && m.grasp && !m.segments.empty() &&
        !m.segments.back().path.empty()) {
      for (const Fluent& f : q.goal.fluents()) {
        const auto* held_for = f.As<HoldingForFluent>();
        if (held_for == nullptr || held_for->object() != object) continue;
        if (!held_for->region().is_carried() &&
            world.FindRegion(held_for->region().name()) == nullptr) {
          continue;
        }
        if (PlaceAfterPick(*ctx, world, object, m, held_for->region().RegionIn(world)).status !=
            motion::MotionStatus::kSolved) {
          ++ctx->Stats().picks_unfit_for_place;
          return hpn::StreamOf({});
        }
      }
    }
    const auto volume = PickMotionVolume(world, object, m);
    return hpn::StreamOf({Candidate{
        MotionLabel(*volume), ctx->params.cost_per_rad * motion::PathLengthRad(m.FullPath()), m}});
  };
  return s;
}

motion::ArmMotion PlaceMotionInto(Context& ctx, const PickPlaceWorld& world,
                                  const std::string& object, const worldmodel::Region& target,
                                  const std::set<std::string>& protect) {
  const std::string key = "place|" + object + "|" + target.name + "|" + SetText(protect);
  return Memoised(ctx, world, key, "place " + object + " in " + target.name, [&] {
    const motion::PickPlacePlanner& planner = PlannerOf(world, ctx);
    const std::vector<Eigen::Isometry3d> targets =
        PlacementsInto(ctx, world, planner, *HeldObjectModel(world), target,
                       worldmodel::PoseOf(world.robot().arm.held->shape_tool));
    return FromHere(world, planner, [&](const motion::RobotState& from) {
      return planner.PlanPlace(from, targets, SupportUnder(world, target), protect,
                               motion::Deadline::In(ctx.params.motion_time_limit_s));
    });
  });
}

Suggestor PlaceMotionSuggestor(const std::shared_ptr<Context>& ctx, std::string object,
                               std::optional<Zone> region, int from_level) {
  Suggestor s;
  s.name = kPlaceMotionSuggestor;
  s.from_level = from_level;
  s.depends_on_goal = true;
  s.suggest = [ctx, object, region](const SuggestQuery& q) -> CandidateStream {
    ++ctx->Stats().place_motion_calls;
    const PickPlaceWorld& world = Pp(q.world);
    const auto& held = world.robot().arm.held;
    if (!held || held->id != object) return hpn::StreamOf({});
    const worldmodel::Region target =
        region ? region->RegionIn(world) : q.earlier.Get<worldmodel::Region>(kParkingSuggestor);
    std::set<std::string> protect = ProtectedObjects(q.goal);
    protect.erase(object);
    const motion::ArmMotion m = PlaceMotionInto(*ctx, world, object, target, protect);
    if (m.status != motion::MotionStatus::kSolved) return hpn::StreamOf({});
    const auto volume = PlaceMotionVolume(world, m);
    return hpn::StreamOf({Candidate{
        MotionLabel(*volume), ctx->params.cost_per_rad * motion::PathLengthRad(m.FullPath()), m}});
  };
  return s;
}

}  // namespace pickplace::planning::pickplace::internal
