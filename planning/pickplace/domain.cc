#include "planning/pickplace/domain.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <unordered_set>
#include <utility>

#include "planning/motion/grasps.h"
#include "planning/motion/straight_line.h"
#include "worldmodel/overlap.h"
#include "worldmodel/robot/pr2_arm.h"
#include "worldmodel/shape.h"

namespace pickplace::planning::pickplace {
namespace {

using hpn::Candidate;
using hpn::CandidateStream;
using hpn::Fluent;
using hpn::Goal;
using hpn::LevelQuery;
using hpn::Operator;
using hpn::Suggestor;
using hpn::SuggestQuery;

const PickPlaceWorld& Pp(const hpn::World& world) { return hpn::WorldAs<PickPlaceWorld>(world); }

double CpuNow() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

std::string SetText(const std::set<std::string>& names) {
  std::string text = "{";
  for (const std::string& name : names) text += (text.size() > 1 ? ", " : "") + name;
  return text + "}";
}

std::string Seconds(double s) {
  std::ostringstream out;
  out.precision(2);
  out << std::fixed << s << " s";
  return out.str();
}

bool IsLookingAt(const Fluent& fluent) { return fluent.As<LookingAtFluent>() != nullptr; }

// In, KIn or Overlaps of `object` (over any zone).
bool IsPlaceOf(const Fluent& fluent, const std::string& object) {
  if (const auto* f = fluent.As<InFluent>()) return f->object() == object;
  if (const auto* f = fluent.As<KInFluent>()) return f->object() == object;
  if (const auto* f = fluent.As<OverlapsFluent>()) return f->object() == object;
  return false;
}

const OverlapsFluent* NegatedOverlaps(const Fluent& fluent) {
  const auto* negated = fluent.As<hpn::NotFluent>();
  return negated != nullptr ? negated->inner().As<OverlapsFluent>() : nullptr;
}

// The shared state of the schemas and suggestors.
struct Context {
  DomainParams params;
  DomainStats* stats = nullptr;
  DomainStats scratch;  // counted here when the caller passes none
  /// HoldingFor's check: a place motion into the region from the held grasp (MakePickPlaceDomain).
  std::shared_ptr<const HoldingForFluent::PlaceCheck> place_check;

  DomainStats& Stats() { return stats != nullptr ? *stats : scratch; }
};

// The world's planner, its construction timed once per revision.
const motion::PickPlacePlanner& PlannerOf(const PickPlaceWorld& world, Context& ctx) {
  if (world.planner_built()) return world.planner();
  const double t0 = CpuNow();
  const motion::PickPlacePlanner& planner = world.planner();
  ctx.Stats().planner_build_cpu_s += CpuNow() - t0;
  ++ctx.Stats().planners_built;
  return planner;
}

// True when X, put anywhere "in" region `region`, may overlap `zone`: the region grown by X's
// half size (a placement's centre lies in the region) against the zone's box or swept volume.
bool MayOverlap(const PickPlaceWorld& world, const std::string& object,
                const worldmodel::Region& region, const Zone& zone) {
  double grow = 0.1;
  if (const auto model = ObjectFor(world, object)) grow = model->box.half_extents().maxCoeff();
  worldmodel::Region grown{
      "probe", worldmodel::RegionKind::kOther,
      worldmodel::OrientedBox(region.box.pose(),
                              region.box.half_extents() + Eigen::Vector3d::Constant(grow))};
  if (!zone.is_motion()) return worldmodel::Overlaps(grown.box, zone.RegionIn(world).box);
  const MotionVolume& m = *zone.motion();
  // After the place the arm has left the motion's start and the object its old place: the
  // motion's free-space moves are stale and do not count for it (SweptObjects).
  for (std::size_t i = 0; i < m.motion.segments.size(); ++i) {
    if (m.motion.segments[i].name == "move") continue;
    if (!world.validity()
             .Overlaps(m.segment_states[i], m.motion.segments[i].path, {grown})
             .regions.empty()) {
      return true;
    }
  }
  return false;
}

// The fluents of `goal` a Place (or Ungrasp) of `object` into `region` may destroy, by name.
std::set<std::string> PlaceClobbers(const PickPlaceWorld& world, const std::string& object,
                                    const worldmodel::Region& region, const Goal& goal) {
  std::set<std::string> names;
  for (const Fluent& g : goal.fluents()) {
    const Zone* zone = ZoneOf(g);
    if (zone == nullptr || zone->name() == region.name) continue;
    if (IsPlaceOf(g, object)) {
      names.insert(g.Name());  // it moves
    } else if (const auto* overlaps = NegatedOverlaps(g)) {
      if (overlaps->object() == object && MayOverlap(world, object, region, *zone)) {
        names.insert(g.Name());
      }
    } else if (const auto* clear = g.As<ClearXFluent>()) {
      if (clear->exceptions().count(object) == 0 && MayOverlap(world, object, region, *zone)) {
        names.insert(g.Name());
      }
    }
  }
  return names;
}

// The rank of `object` in the placement order, or -1.
int Rank(const std::vector<std::string>& order, const std::string& object) {
  const auto it = std::find(order.begin(), order.end(), object);
  return it == order.end() ? -1 : static_cast<int>(it - order.begin());
}

bool IsGoalRegion(const PickPlaceWorld& world, const Zone& zone) {
  if (zone.is_motion() || zone.is_carried()) return false;
  const worldmodel::Region* region = world.FindRegion(zone.name());
  return region != nullptr && region->kind == worldmodel::RegionKind::kGoal;
}

// The goal order switch: Place(X, R) into a goal region, regressed from a goal that still asks
// for an object ranked after X to be in a goal region, would put that object first.
double OrderPenalty(const Context& ctx, const PickPlaceWorld& world, const std::string& object,
                    const Zone& region, const Goal& goal) {
  const auto& order = ctx.params.placement_order;
  const int rank = Rank(order, object);
  if (rank < 0 || !IsGoalRegion(world, region)) return 0.0;
  for (const Fluent& g : goal.fluents()) {
    const Zone* zone = nullptr;
    std::string other;
    if (const auto* in = g.As<InFluent>()) {
      zone = &in->region();
      other = in->object();
    } else if (const auto* kin = g.As<KInFluent>()) {
      zone = &kin->region();
      other = kin->object();
    }
    if (zone == nullptr || other == object || !IsGoalRegion(world, *zone)) continue;
    if (Rank(order, other) > rank) return ctx.params.order_penalty;
  }
  return 0.0;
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

// Where a motion can start (DESIGN.md section 6: a motion always starts where the arm is). As
// the arm is; or, when its fingers still touch objects it has just released (a place's retreat
// cut short under a shelf ends within the collision padding of the object it set down), after a
// short departure along which the fingers may touch those objects (the grasp rule of DESIGN.md
// section 3, reversed): a straight line back and up (the retreat direction) or straight back, to
// the first configuration that touches nothing; failing both, the smallest joint step that frees
// the arm. Stereo and laser cells the arm is in do not stop it leaving; a fixed object (a shelf
// refitted by the latest perception) only when the arm is free after at most 3 cm straight back.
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

// Where the goal will put `object` down: the regions R of its ClearX(R, {object}) fluents (Place's
// level-1 precondition travels with the goal through the pick that serves it).
std::vector<worldmodel::Region> Destinations(const PickPlaceWorld& world, const Goal& goal,
                                             const std::string& object) {
  std::vector<worldmodel::Region> out;
  for (const Fluent& f : goal.fluents()) {
    const auto* clear = f.As<ClearXFluent>();
    if (clear == nullptr || clear->zone().is_motion() ||
        clear->exceptions() != std::set<std::string>{object}) {
      continue;
    }
    if (!clear->zone().is_carried() && world.FindRegion(clear->zone().name()) == nullptr) continue;
    out.push_back(clear->zone().RegionIn(world));
  }
  return out;
}

// True when, held by `grasp`, the object can be set down at the first placement in `region` (in
// either orientation there): a
// collision-free configuration there (movable objects aside) and an approach of at least its
// minimum length, as PlanPlace will need (a steep grasp cannot be placed deep under a shelf).
bool GraspFits(const PickPlaceWorld& world, const motion::PickPlacePlanner& planner,
               const worldmodel::ObjectModel& object, const motion::Grasp& grasp,
               const worldmodel::Region& region) {
  const std::vector<Eigen::Isometry3d> targets = planner.SuggestPlacements(object, region);
  if (targets.empty()) return false;
  motion::RobotState at = world.robot().arm;
  at.held = motion::PickPlacePlanner::Held(object, grasp);
  at.gripper_opening_m = std::min(grasp.width_m, worldmodel::kGripperMaxOpening);
  motion::CollisionQuery query;
  for (const auto& o : world.model().objects) {
    if (o.movable) query.arm.ignore_objects.insert(o.id);
  }
  query.held.ignore_objects = query.arm.ignore_objects;
  query.held.support_surface = SupportUnder(world, region);
  query.held.ignore_stereo_points = true;
  // The first placement centre, in each orientation SuggestPlacements gives there (the object as
  // it stands, and squared with the region).
  for (const Eigen::Isometry3d& target : targets) {
    if ((target.translation() - targets.front().translation()).norm() > 1e-9) break;
    const Eigen::Isometry3d X_base_tool = target * grasp.X_tool_object.inverse();
    int tried = 0;
    for (const auto& q : planner.ik().Solve(at.torso_m, X_base_tool)) {
      at.q = q;
      if (planner.checker().InCollision(at, query)) continue;
      if (tried++ >= world.motion_params().max_ik_solutions) break;
      if (motion::PlanApproach(planner.ik(), planner.checker(), at, motion::ApproachDirection(),
                               query, world.motion_params().approach)
              .status == motion::MotionStatus::kSolved) {
        return true;
      }
    }
  }
  return false;
}

// GraspFits for every destination, its CPU time counted in the statistics.
bool FitsEvery(Context& ctx, const PickPlaceWorld& world, const motion::PickPlacePlanner& planner,
               const worldmodel::ObjectModel& object, const motion::Grasp& grasp,
               const std::vector<worldmodel::Region>& destinations) {
  const double t0 = CpuNow();
  bool fits = true;
  for (const auto& region : destinations) {
    fits = fits && GraspFits(world, planner, object, grasp, region);
  }
  ctx.Stats().grasp_fit_cpu_s += CpuNow() - t0;
  return fits;
}

Suggestor GraspSuggestor(const std::shared_ptr<Context>& ctx, std::string object) {
  Suggestor s;
  s.name = kGraspSuggestor;
  s.from_level = 3;
  s.depends_on_goal = true;  // grasps that fit where the goal puts the object come first
  s.suggest = [ctx, object](const SuggestQuery& q) -> CandidateStream {
    ++ctx->Stats().grasp_calls;
    const PickPlaceWorld& world = Pp(q.world);
    const auto model = ObjectFor(world, object);
    if (!model) return hpn::StreamOf({});
    auto grasps = std::make_shared<std::vector<motion::Grasp>>(
        motion::SuggestGrasps(*model, world.model(), world.motion_params().grasps));
    if (static_cast<int>(grasps->size()) > ctx->params.max_grasps) {
      grasps->resize(static_cast<std::size_t>(std::max(0, ctx->params.max_grasps)));
    }
    const std::vector<worldmodel::Region> destinations = Destinations(world, q.goal, object);
    if (destinations.empty()) {
      std::vector<Candidate> candidates;
      for (const auto& g : *grasps) candidates.push_back(Candidate{"grasp " + g.name, 0.0, g});
      return hpn::StreamOf(std::move(candidates));
    }
    // Lazily: the grasps that fit every destination, best first; then the others.
    const motion::PickPlacePlanner& planner = PlannerOf(world, *ctx);
    auto next = std::make_shared<std::size_t>(0);
    auto rest = std::make_shared<std::vector<std::size_t>>();
    auto rest_next = std::make_shared<std::size_t>(0);
    return [ctx, &world, &planner, model = *model, destinations, grasps, next, rest,
            rest_next]() -> std::optional<Candidate> {
      while (*next < grasps->size()) {
        const motion::Grasp& g = (*grasps)[(*next)++];
        if (FitsEvery(*ctx, world, planner, model, g, destinations)) {
          return Candidate{"grasp " + g.name, 0.0, g};
        }
        rest->push_back(*next - 1);
      }
      if (*rest_next < rest->size()) {
        const motion::Grasp& g = (*grasps)[(*rest)[(*rest_next)++]];
        return Candidate{"grasp " + g.name + " (unfit)", 0.0, g};
      }
      return std::nullopt;
    };
  };
  return s;
}

// Where `model` may be set down in `target` (only wholly inside it, under strict_in). In a
// parking space of the generator's (a parking region the world does not name) a box is tried at
// the space's yaw first: the generator checked its fresh grasps at that yaw.
std::vector<Eigen::Isometry3d> PlacementsInto(
    const Context& ctx, const PickPlaceWorld& world, const motion::PickPlacePlanner& planner,
    const worldmodel::ObjectModel& model, const worldmodel::Region& target,
    const std::optional<Eigen::Isometry3d>& X_tool_object = std::nullopt) {
  const bool parking_space = ctx.params.park_at_checked_yaw &&
                             target.kind == worldmodel::RegionKind::kParking &&
                             world.FindRegion(target.name) == nullptr;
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

// The place of the held `object` into `target` from where the arm is (memoised per revision),
// passing through no object of `protect`.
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

// SuggestPlaceMotion for Place(X, R) (region fixed) or Ungrasp (region from the parking binding).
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

Suggestor ParkingSuggestor(const std::shared_ptr<Context>& ctx, std::string object,
                           bool put_back_first, int from_level) {
  Suggestor s;
  s.name = kParkingSuggestor;
  s.from_level = from_level;
  s.depends_on_goal = true;  // clear of the zones the goal protects
  s.suggest = [ctx, object, put_back_first](const SuggestQuery& q) -> CandidateStream {
    ++ctx->Stats().parking_calls;
    const PickPlaceWorld& world = Pp(q.world);
    const auto model = ObjectFor(world, object);
    if (!model || !world.model().table) return hpn::StreamOf({});
    PlannerOf(world, *ctx);  // the reachability test needs it; its construction is counted apart
    std::optional<Eigen::Isometry3d> first;
    if (put_back_first) first = world.robot().X_base_picked_from;
    const std::vector<Zone> avoid = ProtectedZones(q.goal, world, ctx->params);
    std::string avoided;
    for (const Zone& z : avoid) avoided += (avoided.empty() ? "" : ", ") + z.name();
    auto generator =
        std::make_shared<ParkingSpaceGenerator>(world, *model, avoid, ctx->params.parking, first);
    // Parked on the way somewhere (the goal's ClearX(R, {X})): only where X can be picked up again
    // in a grasp that fits R. GraspFits depends on the grasp relative to the object only, so it
    // is remembered by that.
    const std::vector<worldmodel::Region> destinations = Destinations(world, q.goal, object);
    if (ctx->params.parking_needs_fitting_grasp && !destinations.empty()) {
      const motion::PickPlacePlanner& planner = PlannerOf(world, *ctx);
      auto known = std::make_shared<std::map<std::string, bool>>();
      generator->RequireFittingGrasp(
          [ctx, &world, &planner, destinations, known](const worldmodel::ObjectModel& moved,
                                                       const motion::Grasp& g) {
            const Eigen::Matrix4d X = g.X_tool_object.matrix();
            std::string key;
            for (int i = 0; i < 12; ++i) {
              key += std::to_string(std::lround(X(i % 3, i / 3) * 1e4)) + ",";
            }
            const auto it = known->find(key);
            if (it != known->end()) return it->second;
            const bool fits = FitsEvery(*ctx, world, planner, moved, g, destinations);
            (*known)[key] = fits;
            return fits;
          });
    }
    const std::string what = "park " + object + " (revision " + std::to_string(world.revision()) +
                             ", avoiding " + avoided + ")";
    return [ctx, generator, what]() -> std::optional<Candidate> {
      const double t0 = CpuNow();
      const int before = generator->examined();
      const ParkingSpaceGenerator::Rejections r0 = generator->rejected();
      std::optional<worldmodel::Region> spot = generator->Next();
      DomainStats& stats = ctx->Stats();
      stats.parking_cpu_s += CpuNow() - t0;
      stats.parking_spots_examined += generator->examined() - before;
      const ParkingSpaceGenerator::Rejections& r1 = generator->rejected();
      stats.parking_rejected.off_table += r1.off_table - r0.off_table;
      stats.parking_rejected.occupied += r1.occupied - r0.occupied;
      stats.parking_rejected.no_headroom += r1.no_headroom - r0.no_headroom;
      stats.parking_rejected.in_avoided_zone += r1.in_avoided_zone - r0.in_avoided_zone;
      stats.parking_rejected.unreachable += r1.unreachable - r0.unreachable;
      stats.parking_rejected.no_fitting_grasp += r1.no_fitting_grasp - r0.no_fitting_grasp;
      stats.parking_rejected.out_of_sight += r1.out_of_sight - r0.out_of_sight;
      std::string line = what + ": " + (spot ? spot->name : std::string("none")) + " after " +
                         std::to_string(generator->examined()) + " spots";
      if (!spot) {
        // Why: the generator's rejections over all its spots.
        const std::pair<const char*, int> why[] = {
            {"off the table", r1.off_table},          {"occupied", r1.occupied},
            {"no headroom", r1.no_headroom},          {"in an avoided zone", r1.in_avoided_zone},
            {"out of sight", r1.out_of_sight},        {"unreachable", r1.unreachable},
            {"no fitting grasp", r1.no_fitting_grasp}};
        std::string reasons;
        for (const auto& [name, n] : why) {
          if (n > 0) reasons += (reasons.empty() ? "" : ", ") + std::to_string(n) + " " + name;
        }
        if (!reasons.empty()) line += " (" + reasons + ")";
      }
      stats.log.push_back(line);
      if (!spot) return std::nullopt;
      ++stats.parking_spots_offered;
      const std::string label = spot->name;
      return Candidate{label, 0.0, std::move(*spot)};
    };
  };
  return s;
}

// The parking suggestor for Pick(X, regrasp): its spots (those a grasp fitting the goal's
// region reaches), but not the one X stands in now (picking there is what failed).
Suggestor RegraspSpotSuggestor(const std::shared_ptr<Context>& ctx, std::string object) {
  Suggestor s = ParkingSuggestor(ctx, object, false, 1);
  s.suggest = [ctx, object, parking = s.suggest](const SuggestQuery& q) -> CandidateStream {
    const auto model = ObjectFor(Pp(q.world), object);
    CandidateStream spots = parking(q);
    if (!model) return spots;
    const Eigen::Vector3d here = model->box.center();
    return [spots, here]() -> std::optional<Candidate> {
      for (;;) {
        std::optional<Candidate> c = spots();
        if (!c) return c;
        const auto& spot = std::any_cast<const worldmodel::Region&>(c->value);
        if (!spot.box.Contains(here, 0.03)) return c;
      }
    };
  };
  return s;
}

std::shared_ptr<const MotionVolume> BoundPick(const LevelQuery& q, const std::string& object) {
  return PickMotionVolume(Pp(q.world), object,
                          q.bindings.Get<motion::ArmMotion>(kPickMotionSuggestor));
}

std::shared_ptr<const MotionVolume> BoundPlace(const LevelQuery& q) {
  return PlaceMotionVolume(Pp(q.world), q.bindings.Get<motion::ArmMotion>(kPlaceMotionSuggestor));
}

// --- Schemas ------------------------------------------------------------------------------------

hpn::OperatorSchema ScanSchema(const std::shared_ptr<Context>& ctx) {
  return {"Scan", [ctx](const Fluent& fluent, const Goal&, const hpn::World&) {
            std::vector<Operator> ops;
            if (fluent.As<ScannedTableFluent>() == nullptr) return ops;
            Operator op;
            op.name = "Scan";
            op.results = {fluent};
            op.cost = ctx->params.costs.scan;
            op.primitive = kScanPrimitive;
            ops.push_back(std::move(op));
            return ops;
          }};
}

hpn::OperatorSchema LookAtSchema(const std::shared_ptr<Context>& ctx) {
  return {"LookAt", [ctx](const Fluent& fluent, const Goal&, const hpn::World&) {
            std::vector<Operator> ops;
            const auto* looking = fluent.As<LookingAtFluent>();
            if (looking == nullptr) return ops;
            Operator op;
            op.name = "LookAt";
            op.args = {looking->object()};
            op.results = {fluent};
            op.cost = ctx->params.costs.look_at;
            op.primitive = kLookPrimitive;
            op.preconditions = [](const LevelQuery&) {
              return std::vector<Fluent>{ScannedTable()};
            };
            ops.push_back(std::move(op));
            return ops;
          }};
}

hpn::OperatorSchema ConfirmPositionSchema(const std::shared_ptr<Context>& ctx) {
  return {"ConfirmPosition", [ctx](const Fluent& fluent, const Goal&, const hpn::World&) {
            std::vector<Operator> ops;
            const auto* looked = fluent.As<LookedAtFluent>();
            if (looked == nullptr) return ops;
            Operator op;
            op.name = "ConfirmPosition";
            op.args = {looked->object()};
            op.results = {fluent};
            op.cost = ctx->params.costs.confirm_position;
            op.primitive = kLookPrimitive;
            op.preconditions = [](const LevelQuery&) {
              return std::vector<Fluent>{ScannedTable()};
            };
            ops.push_back(std::move(op));
            return ops;
          }};
}

hpn::OperatorSchema PlaceKSchema(const std::shared_ptr<Context>& ctx) {
  return {"PlaceK", [ctx](const Fluent& fluent, const Goal&, const hpn::World&) {
            std::vector<Operator> ops;
            const auto* kin = fluent.As<KInFluent>();
            if (kin == nullptr) return ops;
            Operator op;
            op.name = "PlaceK";
            op.args = {kin->object(), kin->region().name()};
            op.results = {fluent};
            op.cost = ctx->params.costs.place_k;
            const Fluent in = kin->in();
            const Fluent looked = LookedAt(kin->object());
            op.preconditions = [in, looked](const LevelQuery&) {
              return std::vector<Fluent>{in, looked};
            };
            ops.push_back(std::move(op));
            return ops;
          }};
}

hpn::OperatorSchema PlaceSchema(const std::shared_ptr<Context>& ctx) {
  return {"Place", [ctx](const Fluent& fluent, const Goal& goal, const hpn::World& w) {
            std::vector<Operator> ops;
            const auto* in = fluent.As<InFluent>();
            if (in == nullptr) return ops;
            const PickPlaceWorld& world = Pp(w);
            const std::string x = in->object();
            const Zone r = in->region();
            const worldmodel::Region& region = r.RegionIn(world);
            Operator op;
            op.name = "Place";
            op.args = {x, r.name()};
            op.results = {fluent};
            op.max_level = 4;
            op.cost = ctx->params.costs.place + OrderPenalty(*ctx, world, x, r, goal);
            op.side_effects = {Holding(kNothing), hpn::Not(LookedAt(x))};
            const std::set<std::string> clobbered = PlaceClobbers(world, x, region, goal);
            op.clobbers = [clobbered](const Fluent& f) {
              return IsLookingAt(f) || clobbered.count(f.Name()) > 0;
            };
            op.primitive = kPlacePrimitive;
            op.suggestors = {PlaceMotionSuggestor(ctx, x, r, 3)};
            // Into a goal region: held in a grasp it can be set down there from.
            const Fluent holding = ctx->params.regrasp_for_place && IsGoalRegion(world, r)
                                       ? HoldingFor(x, r, ctx->place_check)
                                       : Holding(x);
            op.preconditions = [x, r, holding](const LevelQuery& q) {
              std::vector<Fluent> pre = {ScannedTable()};
              if (q.level >= 1) pre.push_back(ClearX(r, {x}));
              if (q.level >= 2) pre.push_back(holding);
              if (q.level >= 3) pre.push_back(ClearX(Zone::Swept(BoundPlace(q)), {x}));
              // Level 4 (ours, like Pick's C4): the motion suggested again in the now, from where
              // the arm is after whatever level 3 put before the place.
              if (q.level >= 4) pre.push_back(ArmAtStartOf(BoundPlace(q)));
              return pre;
            };
            ops.push_back(std::move(op));
            return ops;
          }};
}

hpn::OperatorSchema PickSchema(const std::shared_ptr<Context>& ctx) {
  return {
      "Pick", [ctx](const Fluent& fluent, const Goal&, const hpn::World& w) {
        std::vector<Operator> ops;
        // Holding(X), or HoldingFor(X, R): the grasps that fit where X goes come first.
        std::string x;
        if (const auto* holding = fluent.As<HoldingFluent>()) {
          if (!holding->nothing()) x = holding->object();
        } else if (const auto* holding_for = fluent.As<HoldingForFluent>()) {
          x = holding_for->object();
        }
        if (x.empty() || !ObjectFor(Pp(w), x)) return ops;
        Operator op;
        op.name = "Pick";
        op.args = {x};
        op.results = {fluent};
        op.max_level = 4;
        op.cost = ctx->params.costs.pick;
        op.primitive = kPickPrimitive;
        op.suggestors = {GraspSuggestor(ctx, x), PickMotionSuggestor(ctx, x)};
        // Not cumulative (DESIGN.md section 5): the motion is suggested while looking at X
        // with an empty hand (C2); once it exists, looking is no longer needed (C3, C4).
        const auto preconditions = [x](const LevelQuery& q) -> std::vector<Fluent> {
          switch (q.level) {
            case 0:
              return {ScannedTable()};
            case 1:
              return {ScannedTable(), Holding(kNothing)};
            case 2:
              return {ScannedTable(), Holding(kNothing), LookingAt(x)};
            case 3:
              return {ScannedTable(), ClearX(Zone::Swept(BoundPick(q, x)), {x})};
            default: {
              const auto motion = BoundPick(q, x);
              return {ScannedTable(), ClearX(Zone::Swept(motion), {x}), Holding(kNothing),
                      ArmAtStartOf(motion)};
            }
          }
        };
        op.preconditions = preconditions;
        // For a region, also by way of a spot where a grasp that fits it reaches X: X is set
        // down there first (its KIn), then picked (planning/README.md).
        const bool via = ctx->params.pick_via_parking && fluent.As<HoldingForFluent>();
        Operator regrasp;
        if (via) {
          regrasp = op;
          regrasp.args = {x, "regrasp"};
          // The pick and place it implies, so that the search opens its (costly) parking
          // suggestor only when no plan with the plain Pick is as cheap.
          regrasp.cost = op.cost + ctx->params.costs.pick + ctx->params.costs.place;
          regrasp.primitive_args = {x};
          regrasp.suggestors = {RegraspSpotSuggestor(ctx, x), GraspSuggestor(ctx, x),
                                PickMotionSuggestor(ctx, x)};
          const bool strict = ctx->params.strict_in;
          regrasp.preconditions = [x, strict,
                                   preconditions](const LevelQuery& q) -> std::vector<Fluent> {
            std::vector<Fluent> pre = preconditions(q);
            if (q.level >= 1) {
              pre.push_back(KIn(
                  x, Zone::Carried(q.bindings.Get<worldmodel::Region>(kParkingSuggestor)), strict));
            }
            return pre;
          };
        }
        ops.push_back(std::move(op));
        if (via) ops.push_back(std::move(regrasp));
        return ops;
      }};
}

hpn::OperatorSchema ClearSchema(const std::shared_ptr<Context>& ctx) {
  return {"Clear", [ctx](const Fluent& fluent, const Goal&, const hpn::World& w) {
            std::vector<Operator> ops;
            const auto* clear = fluent.As<ClearXFluent>();
            // Only when not already true.
            if (clear == nullptr || fluent.Holds(w)) return ops;
            const Zone zone = clear->zone();
            const std::set<std::string> exceptions = clear->exceptions();
            std::set<std::string> occluders;
            for (const std::string& id : ObjectsInZone(Pp(w), zone)) {
              if (exceptions.count(id) == 0) occluders.insert(id);
            }
            Operator op;
            op.name = "Clear";
            op.args = {zone.name(), SetText(exceptions)};
            op.results = {fluent};
            op.max_level = 1;
            op.cost = ctx->params.costs.clear;
            op.side_effects = {Holding(kNothing)};
            op.clobbers = [occluders](const Fluent& f) {
              if (IsLookingAt(f)) return true;
              for (const std::string& o : occluders) {
                if (IsPlaceOf(f, o)) return true;
              }
              return false;
            };
            op.preconditions = [zone, exceptions](const LevelQuery& q) {
              std::vector<Fluent> pre;
              if (q.level < 1) return pre;
              std::set<std::string> all = exceptions;
              for (const std::string& id : ObjectsInZone(Pp(q.world), zone)) {
                if (exceptions.count(id) > 0) continue;
                all.insert(id);
                pre.push_back(hpn::Not(Overlaps(id, zone)));
              }
              pre.push_back(ClearX(zone, all));
              return pre;
            };
            ops.push_back(std::move(op));
            return ops;
          }};
}

hpn::OperatorSchema RemoveSchema(const std::shared_ptr<Context>& ctx) {
  return {"Remove", [ctx](const Fluent& fluent, const Goal&, const hpn::World&) {
            std::vector<Operator> ops;
            const OverlapsFluent* overlaps = NegatedOverlaps(fluent);
            if (overlaps == nullptr) return ops;
            const std::string x = overlaps->object();
            const bool strict = ctx->params.strict_in;
            Operator op;
            op.name = "Remove";
            op.args = {x, overlaps->zone().name()};
            op.results = {fluent};
            op.max_level = 1;
            op.cost = ctx->params.costs.remove;
            // It picks X up and parks it: X's place changes, the hand ends empty, the view moves.
            op.clobbers = [x](const Fluent& f) {
              if (IsLookingAt(f) || IsPlaceOf(f, x)) return true;
              const auto* holding = f.As<HoldingFluent>();
              return holding != nullptr && !holding->nothing();
            };
            op.suggestors = {ParkingSuggestor(ctx, x, false, 1)};
            op.preconditions = [x, strict](const LevelQuery& q) -> std::vector<Fluent> {
              if (q.level < 1) return {};
              return {KIn(x, Zone::Carried(q.bindings.Get<worldmodel::Region>(kParkingSuggestor)),
                          strict)};
            };
            ops.push_back(std::move(op));
            return ops;
          }};
}

hpn::OperatorSchema UngraspSchema(const std::shared_ptr<Context>& ctx) {
  return {"Ungrasp", [ctx](const Fluent& fluent, const Goal&, const hpn::World& w) {
            std::vector<Operator> ops;
            const auto* holding = fluent.As<HoldingFluent>();
            const PickPlaceWorld& world = Pp(w);
            // Only while holding.
            if (holding == nullptr || !holding->nothing() || !world.robot().arm.held) return ops;
            const std::string held = world.robot().arm.held->id;
            Operator op;
            op.name = "Ungrasp";
            op.args = {held};
            op.results = {fluent};
            op.max_level = 1;
            op.cost = ctx->params.costs.ungrasp;
            op.side_effects = {hpn::Not(LookedAt(held))};
            // Its spot is clear of the zones the goal protects, so only the view is clobbered.
            op.clobbers = IsLookingAt;
            op.primitive = kPlacePrimitive;
            op.primitive_args = {held, kUngraspRegion};
            op.suggestors = {ParkingSuggestor(ctx, held, true, 1),
                             PlaceMotionSuggestor(ctx, held, std::nullopt, 1)};
            op.preconditions = [held](const LevelQuery& q) {
              std::vector<Fluent> pre = {ScannedTable()};
              if (q.level >= 1) {
                const auto motion = BoundPlace(q);
                pre.push_back(ClearX(Zone::Swept(motion), {held}));
                pre.push_back(Holding(held));
                pre.push_back(ArmAtStartOf(motion));
              }
              return pre;
            };
            ops.push_back(std::move(op));
            return ops;
          }};
}

}  // namespace

std::set<std::string> ProtectedObjects(const Goal& goal) {
  std::set<std::string> out;
  for (const Fluent& f : goal.fluents()) {
    if (f.As<LookingAtFluent>() != nullptr) continue;
    const std::string object = ObjectOf(f);
    if (!object.empty()) out.insert(object);
  }
  return out;
}

std::vector<Zone> ProtectedZones(const Goal& goal, const PickPlaceWorld& world,
                                 const DomainParams& params) {
  std::vector<Zone> out;
  std::unordered_set<std::string> seen;
  for (const Fluent& f : goal.fluents()) {
    const Zone* zone = ZoneOf(f);
    if (zone != nullptr && seen.insert(zone->name()).second) out.push_back(*zone);
  }
  if (params.parking_avoids_goal_regions) {
    for (const auto& region : world.regions()) {
      if (region.kind == worldmodel::RegionKind::kGoal && seen.insert(region.name).second) {
        out.push_back(Zone::Named(region.name));
      }
    }
  }
  return out;
}

std::string SupportUnder(const PickPlaceWorld& world, const worldmodel::Region& region) {
  return worldmodel::SupportUnder(world.model(), region);
}

hpn::Domain MakePickPlaceDomain(const DomainParams& params, DomainStats* stats) {
  // Every schema and suggestor shares the context, so it lives as long as any of them.
  auto ctx = std::make_shared<Context>();
  ctx->params = params;
  ctx->stats = stats;
  // HoldingFor(X, R): a place of X into R from the held grasp, any movable object aside (the
  // Clear of the place motion deals with those). A weak pointer: the check lives in the context.
  std::weak_ptr<Context> weak = ctx;
  ctx->place_check = std::make_shared<const HoldingForFluent::PlaceCheck>(
      [weak](const PickPlaceWorld& world, const std::string& object, const Zone& region) {
        const std::shared_ptr<Context> c = weak.lock();
        if (c == nullptr) return true;
        return PlaceMotionInto(*c, world, object, region.RegionIn(world), {}).status ==
               motion::MotionStatus::kSolved;
      });
  hpn::Domain domain;
  domain.schemas = {ScanSchema(ctx),   LookAtSchema(ctx), ConfirmPositionSchema(ctx),
                    PlaceKSchema(ctx), PlaceSchema(ctx),  PickSchema(ctx),
                    ClearSchema(ctx),  RemoveSchema(ctx), UngraspSchema(ctx)};
  return domain;
}

}  // namespace pickplace::planning::pickplace
