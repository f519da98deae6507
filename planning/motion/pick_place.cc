#include "planning/motion/pick_place.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "planning/motion/path_contact.h"
#include "worldmodel/overlap.h"
#include "worldmodel/pose.h"
#include "worldmodel/robot/pr2_arm.h"
#include "worldmodel/shape.h"

namespace pickplace::planning::motion {
namespace {

// The shape grown by `pad` on every side.
worldmodel::Shape Padded(const worldmodel::Shape& shape, double pad) {
  if (const auto* b = std::get_if<worldmodel::OrientedBox>(&shape)) {
    return worldmodel::OrientedBox(b->pose(), b->half_extents() + Eigen::Vector3d::Constant(pad));
  }
  const auto& c = std::get<worldmodel::Cylinder>(shape);
  return worldmodel::Cylinder(c.pose(), c.radius() + pad, c.height() + 2 * pad);
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// The ignore sets of the three tiers; a tier whose set equals the previous one's is skipped.
std::vector<std::pair<SuggestionTier, std::set<std::string>>> Tiers(
    const worldmodel::WorldModel& world, const std::string& handled,
    const std::set<std::string>& protect) {
  std::set<std::string> unprotected, any;
  for (const auto& o : world.objects) {
    if (!o.movable || o.id == handled) continue;
    any.insert(o.id);
    if (!protect.count(o.id)) unprotected.insert(o.id);
  }
  std::vector<std::pair<SuggestionTier, std::set<std::string>>> tiers = {
      {SuggestionTier::kCollisionFree, {}}};
  if (unprotected != tiers.back().second) {
    tiers.push_back({SuggestionTier::kUnprotectedMovables, unprotected});
  }
  if (any != tiers.back().second) tiers.push_back({SuggestionTier::kAnyMovable, any});
  return tiers;
}

// "cabinet_shelf0, stereo points, the robot's body" for reasons.
std::string DescribeContacts(const std::vector<CollisionContact>& contacts) {
  std::vector<std::string> names;
  for (const auto& c : contacts) {
    std::string n = c.self ? "the robot's body"
                    : c.hit.layer == worldmodel::CollisionLayer::kKnownObjects
                        ? c.hit.object_id
                        : worldmodel::CollisionLayerName(c.hit.layer);
    if (c.part == CollisionContact::Part::kHeldObject) n += " (held object)";
    if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
  }
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s.empty() ? "nothing" : s;
}

// Why a straight line fell short: " (2 cm, then a collision with table)".
std::string ShortBy(const StraightLineResult& line, const CollisionChecker& checker,
                    RobotState like, const CollisionQuery& query) {
  if (line.stopped_by == LineStop::kNone) return "";
  std::string s = " (" +
                  std::to_string(static_cast<int>(std::lround(100 * line.achieved_length_m))) +
                  " cm, then " + LineStopName(line.stopped_by);
  if (line.blocked_at && line.stopped_by == LineStop::kCollision) {
    like.q = *line.blocked_at;
    s += " with " + DescribeContacts(checker.Contacts(like, query));
  }
  return s + ")";
}

std::set<std::string> With(std::set<std::string> s, const std::string& id) {
  s.insert(id);
  return s;
}

}  // namespace

ArmPath ArmMotion::FullPath() const {
  ArmPath path;
  for (const auto& s : segments) {
    for (const auto& q : s.path) {
      if (!path.empty() && path.back() == q) continue;
      path.push_back(q);
    }
  }
  return path;
}

PickPlacePlanner::PickPlacePlanner(const worldmodel::WorldModel& world, PickPlaceParams params)
    : world_(world),
      params_(std::move(params)),
      checker_(world.collision_map, params_.checker),
      ik_(params_.ik) {}

HeldObject PickPlacePlanner::Held(const worldmodel::ObjectModel& object, const Grasp& grasp) {
  return HeldObject{object.id,
                    worldmodel::TransformShape(object.shape(), grasp.X_base_tool.inverse())};
}

ArmMotion PickPlacePlanner::PlanPick(const RobotState& current, const std::string& object_id,
                                     const std::set<std::string>& protect,
                                     const Deadline& deadline) const {
  return PlanPickImpl(current, object_id, protect, deadline, nullptr);
}

ArmMotion PickPlacePlanner::PlanPickWithGrasps(const RobotState& current,
                                               const std::string& object_id,
                                               const std::vector<Grasp>& grasps,
                                               const std::set<std::string>& protect,
                                               const Deadline& deadline) const {
  return PlanPickImpl(current, object_id, protect, deadline, &grasps);
}

ArmMotion PickPlacePlanner::PlanPickImpl(const RobotState& current, const std::string& object_id,
                                         const std::set<std::string>& protect,
                                         const Deadline& deadline,
                                         const std::vector<Grasp>* grasps) const {
  const auto t0 = std::chrono::steady_clock::now();
  const worldmodel::ObjectModel* object = world_.FindObject(object_id);
  if (!object)
    throw std::invalid_argument("pick: no object '" + object_id + "' in the world model");
  if (current.held) {
    throw std::invalid_argument("pick: the gripper already holds '" + current.held->id + "'");
  }
  ArmMotion last;
  std::vector<std::string> log;
  for (const auto& [tier, ignore] : Tiers(world_, object_id, protect)) {
    ArmMotion m = PlanPickTier(current, *object, ignore, deadline, grasps);
    m.tier = tier;
    for (auto& line : m.log) line = "tier " + std::to_string(static_cast<int>(tier)) + ", " + line;
    m.log.insert(m.log.begin(), log.begin(), log.end());
    log = m.log;
    if (m.status == MotionStatus::kSolved) {
      if (tier != SuggestionTier::kCollisionFree)
        m.colliding_objects = CollidingMovables(m, current, object_id);
      m.planning_time_s = Seconds(t0);
      return m;
    }
    last = std::move(m);
    // A start in collision with a movable object may be free in a later tier, which passes
    // through it; only the deadline ends the tiers early.
    if (last.status == MotionStatus::kTimedOut) break;
  }
  last.planning_time_s = Seconds(t0);
  return last;
}

void PickPlacePlanner::GraspQueries(const worldmodel::ObjectModel& object,
                                    const CollisionQuery& move_q,
                                    const std::set<std::string>& ignore, CollisionQuery* grasp_q,
                                    CollisionQuery* lift_q) const {
  // Fingers may touch the object being grasped (docs/architecture.md, "The three-layer collision
  // map"), and the stray stereo points just above the surface it stands on (they work down there;
  // the surface itself still collides); the lifted object may leave its support surface and ignores
  // stray stereo points.
  const std::string support = object.support.empty() ? std::string("table") : object.support;
  *grasp_q = move_q;
  grasp_q->arm.ignore_objects = With(ignore, object.id);
  grasp_q->arm.noise_surface = support;
  grasp_q->arm.support_band_m = params_.noise_band_m;
  *lift_q = *grasp_q;
  lift_q->held.ignore_objects = ignore;
  lift_q->held.support_surface = support;
  lift_q->held.ignore_stereo_points = true;
}

bool PickPlacePlanner::Covered(const worldmodel::ObjectModel& object) const {
  // A fixed solid over the object (a shelf) within the lift's length: the lift goes back and up.
  const worldmodel::OrientedBox& b = object.box;
  const double length = params_.depart.desired_length_m;
  Eigen::Isometry3d X = b.pose();
  X.translation().z() += b.half_extents().z() + 0.5 * length;
  worldmodel::CollisionExceptions fixed_only;
  fixed_only.ignore_stereo_points = true;
  fixed_only.ignore_laser_points = true;
  for (const auto& o : world_.objects) {
    if (o.movable) fixed_only.ignore_objects.insert(o.id);
  }
  fixed_only.ignore_objects.insert(object.id);
  const worldmodel::OrientedBox column(
      X, Eigen::Vector3d(b.half_extents().x(), b.half_extents().y(), 0.5 * length));
  return world_.collision_map.CheckBox(column, fixed_only).has_value();
}

PickPlacePlanner::GraspLines PickPlacePlanner::PlanGraspLines(
    const RobotState& current, const worldmodel::ObjectModel& object, const Grasp& g,
    const worldmodel::ArmJoints& q_grasp, const CollisionQuery& grasp_q,
    const CollisionQuery& lift_q, bool covered, const StraightLineParams& approach_params,
    const StraightLineParams& lift_params) const {
  GraspLines r;
  RobotState at = current;
  at.q = q_grasp;
  at.gripper_opening_m = worldmodel::kGripperMaxOpening;
  r.approach = PlanApproach(ik_, checker_, at, ApproachDirection(), grasp_q, approach_params);
  if (r.approach.status != MotionStatus::kSolved) {
    r.status = MotionStatus::kTooShort;
    r.reason = "the approach to grasp '" + g.name + "' is shorter than its minimum" +
               ShortBy(r.approach, checker_, at, grasp_q);
    return r;
  }
  RobotState holding = at;
  holding.held = Held(object, g);
  holding.gripper_opening_m = std::min(g.width_m, worldmodel::kGripperMaxOpening);
  // Closed on the object, the fingers reach farther forward (lower, when pitched) than open: they
  // must be clear there too, as setting the object down again will require, with the margin for
  // an object narrower than perceived.
  RobotState closed = holding;
  closed.gripper_opening_m =
      std::max(0.0, holding.gripper_opening_m - params_.closed_fingers_margin_m);
  if (checker_.InCollision(closed, lift_q)) {
    r.status = MotionStatus::kGoalInCollision;
    r.reason = "grasp '" + g.name + "': the closed fingers touch " +
               DescribeContacts(checker_.Contacts(closed, lift_q));
    return r;
  }
  if (!covered) {
    r.lift = PlanStraightLine(ik_, checker_, holding, params_.lift_direction, lift_q, lift_params);
  }
  if (r.lift.status != MotionStatus::kSolved) {
    r.lift = PlanStraightLine(ik_, checker_, holding, RetreatDirection(), lift_q, lift_params);
  }
  if (r.lift.status != MotionStatus::kSolved) {
    r.status = MotionStatus::kTooShort;
    r.reason = "the lift after grasp '" + g.name + "' is shorter than its minimum" +
               ShortBy(r.lift, checker_, holding, lift_q);
    return r;
  }
  r.status = MotionStatus::kSolved;
  return r;
}

MotionStatus PickPlacePlanner::CheckGraspLines(const RobotState& current,
                                               const worldmodel::ObjectModel& object,
                                               const Grasp& grasp,
                                               const std::set<std::string>& ignore,
                                               int max_solutions, std::string* why) const {
  CollisionQuery move_q;
  move_q.arm.ignore_objects = ignore;
  CollisionQuery grasp_q, lift_q;
  GraspQueries(object, move_q, ignore, &grasp_q, &lift_q);
  const bool covered = Covered(object);
  // Only as long as each line must be: the status is the same as for the whole lines.
  StraightLineParams approach = params_.approach, lift = params_.depart;
  approach.desired_length_m = approach.min_length_m;
  lift.desired_length_m = lift.min_length_m;
  RobotState open = current;
  open.held.reset();
  open.gripper_opening_m = worldmodel::kGripperMaxOpening;
  const std::vector<worldmodel::ArmJoints> solutions =
      FreeSolutions(open, grasp.X_base_tool, grasp_q, std::max(1, max_solutions));
  if (solutions.empty()) {
    if (why) *why = "grasp '" + grasp.name + "': no collision-free IK solution";
    return ik_.Solve(current.torso_m, grasp.X_base_tool).empty() ? MotionStatus::kNoIk
                                                                 : MotionStatus::kGoalInCollision;
  }
  GraspLines lines;
  for (const auto& q : solutions) {
    lines = PlanGraspLines(open, object, grasp, q, grasp_q, lift_q, covered, approach, lift);
    if (lines.status == MotionStatus::kSolved) return lines.status;
  }
  if (why) *why = lines.reason;
  return lines.status;
}

ArmMotion PickPlacePlanner::PlanPickTier(const RobotState& current,
                                         const worldmodel::ObjectModel& object,
                                         const std::set<std::string>& ignore,
                                         const Deadline& deadline,
                                         const std::vector<Grasp>* given) const {
  ArmMotion m;
  CollisionQuery move_q;
  move_q.arm.ignore_objects = ignore;
  if (checker_.InCollision(current, move_q)) {
    m.status = MotionStatus::kStartInCollision;
    m.reason = "the arm's current configuration is in collision";
    return m;
  }
  CollisionQuery grasp_q, lift_q;
  GraspQueries(object, move_q, ignore, &grasp_q, &lift_q);
  const bool covered = Covered(object);
  std::vector<Grasp> grasps =
      given != nullptr ? *given : SuggestGrasps(object, world_, params_.grasps);
  if (static_cast<int>(grasps.size()) > params_.max_grasps) grasps.resize(params_.max_grasps);
  if (grasps.empty()) {
    m.status = MotionStatus::kNoIk;
    m.reason = "no grasp fits the gripper";
    return m;
  }
  m.status = MotionStatus::kNoIk;
  m.reason = "no grasp of " + object.id + " is reachable";
  // First each grasp with its IK solutions nearest the arm; only when none of those works, each
  // with the next extra_ik_solutions (a farther solution of a better grasp makes a longer move).
  const int first = params_.max_ik_solutions;
  const int all = first + std::max(0, params_.extra_ik_solutions);
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1 && all <= first) break;
    for (const Grasp& g : grasps) {
      if (deadline.Passed()) {
        m.status = MotionStatus::kTimedOut;
        m.reason = "the deadline passed while trying grasps";
        return m;
      }
      RobotState open = current;
      open.gripper_opening_m = worldmodel::kGripperMaxOpening;
      const auto solutions = FreeSolutions(open, g.X_base_tool, grasp_q, pass == 0 ? first : all);
      if (solutions.empty()) {
        if (pass == 1) continue;
        const auto reachable = ik_.Solve(current.torso_m, g.X_base_tool);
        if (reachable.empty()) {
          m.log.push_back("grasp '" + g.name + "': no IK");
          continue;
        }
        RobotState at = open;
        at.q = reachable.front();
        const std::string touches = DescribeContacts(checker_.Contacts(at, grasp_q));
        m.log.push_back("grasp '" + g.name + "': collides with " + touches);
        if (m.status != MotionStatus::kGoalInCollision) {
          m.status = MotionStatus::kGoalInCollision;
          m.reason =
              "every reachable grasp collides (grasp '" + g.name + "' touches: " + touches + ")";
        }
        continue;
      }
      for (std::size_t i = pass == 0 ? 0 : static_cast<std::size_t>(first); i < solutions.size();
           ++i) {
        GraspLines lines = PlanGraspLines(current, object, g, solutions[i], grasp_q, lift_q,
                                          covered, params_.approach, params_.depart);
        if (lines.status != MotionStatus::kSolved) {
          m.status = lines.status;
          m.reason = std::move(lines.reason);
          m.log.push_back(m.reason);
          continue;
        }
        StraightLineResult& approach = lines.approach;
        StraightLineResult& lift = lines.lift;
        MoveResult move =
            PlanMove(checker_, current, approach.path.front(), move_q, params_.move, deadline);
        if (move.status != MotionStatus::kSolved) {
          m.status = move.status;
          m.reason =
              std::string("the move to grasp '") + g.name + "': " + MotionStatusName(move.status);
          m.log.push_back(m.reason);
          if (move.status == MotionStatus::kTimedOut) return m;
          continue;
        }
        m.status = MotionStatus::kSolved;
        m.reason.clear();
        m.grasp = g;
        m.segments = {
            {"move", move.path, false, 0.0, 1.0},
            {"approach", approach.path, false, approach.achieved_length_m, approach.fraction},
            {"lift", lift.path, true, lift.achieved_length_m, lift.fraction}};
        return m;
      }
    }
  }
  return m;
}

ArmMotion PickPlacePlanner::PlanPlace(const RobotState& current,
                                      const std::vector<Eigen::Isometry3d>& targets,
                                      const std::string& support_id,
                                      const std::set<std::string>& protect,
                                      const Deadline& deadline) const {
  const auto t0 = std::chrono::steady_clock::now();
  if (!current.held) throw std::invalid_argument("place: the gripper holds nothing");
  ArmMotion last;
  last.reason = "no placement to try";
  std::vector<std::string> log;
  for (const auto& [tier, ignore] : Tiers(world_, current.held->id, protect)) {
    ArmMotion m = PlanPlaceTier(current, targets, support_id, ignore, deadline);
    m.tier = tier;
    for (auto& line : m.log) line = "tier " + std::to_string(static_cast<int>(tier)) + ", " + line;
    m.log.insert(m.log.begin(), log.begin(), log.end());
    log = m.log;
    if (m.status == MotionStatus::kSolved) {
      if (tier != SuggestionTier::kCollisionFree) {
        m.colliding_objects = CollidingMovables(m, current, current.held->id);
      }
      m.planning_time_s = Seconds(t0);
      return m;
    }
    last = std::move(m);
    // A start in collision with a movable object may be free in a later tier, which passes
    // through it; only the deadline ends the tiers early.
    if (last.status == MotionStatus::kTimedOut) break;
  }
  last.planning_time_s = Seconds(t0);
  return last;
}

PickPlacePlanner::Release PickPlacePlanner::ReleaseSolutions(const RobotState& current,
                                                             const Eigen::Isometry3d& X_target,
                                                             const Eigen::Isometry3d& X_tool_object,
                                                             const std::string& support_id,
                                                             const CollisionQuery& place_q) const {
  // Released from `lift` above where it comes to rest, when only the fingers touch the
  // support there.
  double lift = 0.0;
  Eigen::Isometry3d X_base_tool = X_target * X_tool_object.inverse();
  auto solutions = FreeSolutions(current, X_base_tool, place_q);
  bool unreachable = false;
  std::string touches;
  while (solutions.empty()) {
    const auto reachable = ik_.Solve(current.torso_m, X_base_tool);
    if (reachable.empty()) {
      unreachable = lift == 0.0;
      break;
    }
    RobotState at = current;
    at.q = reachable.front();
    const std::vector<CollisionContact> contacts = checker_.Contacts(at, place_q);
    if (lift == 0.0) touches = DescribeContacts(contacts);
    const bool fingers_on_support =
        !contacts.empty() &&
        std::all_of(contacts.begin(), contacts.end(), [&](const CollisionContact& c) {
          return c.part == CollisionContact::Part::kArm && !c.self &&
                 c.hit.layer == worldmodel::CollisionLayer::kKnownObjects &&
                 c.hit.object_id == support_id;
        });
    if (!fingers_on_support || params_.release_step_m <= 0 ||
        lift + params_.release_step_m > params_.max_release_height_m + 1e-9) {
      break;
    }
    lift += params_.release_step_m;
    Eigen::Isometry3d X_release = X_target;
    X_release.translation().z() += lift;
    X_base_tool = X_release * X_tool_object.inverse();
    solutions = FreeSolutions(current, X_base_tool, place_q);
  }
  return {std::move(solutions), lift, unreachable, std::move(touches)};
}

ArmMotion PickPlacePlanner::PlanPlaceTier(const RobotState& current,
                                          const std::vector<Eigen::Isometry3d>& targets,
                                          const std::string& support_id,
                                          const std::set<std::string>& ignore,
                                          const Deadline& deadline) const {
  ArmMotion m;
  const std::string& id = current.held->id;
  CollisionQuery move_q;
  move_q.arm.ignore_objects = With(ignore, id);
  move_q.held.ignore_objects = ignore;
  if (checker_.InCollision(current, move_q)) {
    m.status = MotionStatus::kStartInCollision;
    m.reason = "the arm's current configuration (with the held object) is in collision";
    return m;
  }
  // Setting down: the held object may touch its support and ignores stray stereo points.
  CollisionQuery place_q = move_q;
  place_q.held.support_surface = support_id;
  place_q.held.ignore_stereo_points = true;
  place_q.arm.noise_surface = support_id;  // the fingers set it down among the table-top noise
  place_q.arm.support_band_m = params_.noise_band_m;
  CollisionQuery retreat_q = move_q;  // released: the fingers may touch the object
  retreat_q.arm.noise_surface = support_id;
  retreat_q.arm.support_band_m = params_.noise_band_m;

  const Eigen::Isometry3d X_tool_object = worldmodel::PoseOf(current.held->shape_tool);
  m.status = MotionStatus::kNoIk;
  m.reason = targets.empty() ? "no placement to try" : "no placement is reachable";
  int tried = 0;
  for (const Eigen::Isometry3d& X_target : targets) {
    if (tried++ >= params_.max_placements) break;
    if (deadline.Passed()) {
      m.status = MotionStatus::kTimedOut;
      m.reason = "the deadline passed while trying placements";
      return m;
    }
    auto [solutions, lift, unreachable, touches] =
        ReleaseSolutions(current, X_target, X_tool_object, support_id, place_q);
    if (solutions.empty()) {
      if (unreachable) {
        m.log.push_back("placement " + std::to_string(tried) + ": no IK");
        continue;
      }
      m.log.push_back("placement " + std::to_string(tried) + ": collides with " + touches);
      if (m.status != MotionStatus::kGoalInCollision) {
        m.status = MotionStatus::kGoalInCollision;
        m.reason = "every reachable placement collides (the first touches: " + touches + ")";
      }
      continue;
    }
    if (lift > 0.0) {
      m.log.push_back("placement " + std::to_string(tried) + ": released " +
                      std::to_string(static_cast<int>(std::lround(1000 * lift))) +
                      " mm above the support (the fingers reach below the object)");
    }
    for (const auto& q_place : solutions) {
      RobotState at = current;
      at.q = q_place;
      StraightLineResult approach =
          PlanApproach(ik_, checker_, at, ApproachDirection(), place_q, params_.approach);
      if (approach.status != MotionStatus::kSolved) {
        m.status = MotionStatus::kTooShort;
        m.reason = "the approach to the placement is shorter than its minimum" +
                   ShortBy(approach, checker_, at, place_q);
        m.log.push_back(m.reason);
        continue;
      }
      RobotState released = at;
      released.held.reset();
      released.gripper_opening_m = worldmodel::kGripperMaxOpening;
      StraightLineResult retreat =
          PlanStraightLine(ik_, checker_, released, RetreatDirection(), retreat_q, params_.depart);
      if (retreat.status != MotionStatus::kSolved) {
        m.status = MotionStatus::kTooShort;
        m.reason = "the retreat after the placement is shorter than its minimum" +
                   ShortBy(retreat, checker_, released, retreat_q);
        m.log.push_back(m.reason);
        continue;
      }
      // The retreat must leave the gripper clear of the object where it now stands, or the next
      // motion would start in collision with it once perception sees it there.
      if (TouchesPlacedObject(current.torso_m, retreat.path.back(),
                              worldmodel::TransformShape(current.held->shape_tool,
                                                         X_target * X_tool_object.inverse()))) {
        m.status = MotionStatus::kTooShort;
        m.reason = "the retreat after the placement ends touching the placed object";
        m.log.push_back(m.reason);
        continue;
      }
      // The move keeps the held object padded (its pose in the hand is perception's), where
      // the move's ends allow it: it starts just above where the object was lifted from.
      RobotState moving = current;
      if (params_.held_move_padding_m > 0) {
        RobotState padded = current;
        padded.held->shape_tool = Padded(current.held->shape_tool, params_.held_move_padding_m);
        RobotState padded_end = padded;
        padded_end.q = approach.path.front();
        if (!checker_.InCollision(padded, move_q) && !checker_.InCollision(padded_end, move_q)) {
          moving = padded;
        }
      }
      MoveResult move =
          PlanMove(checker_, moving, approach.path.front(), move_q, params_.move, deadline);
      if (move.status != MotionStatus::kSolved) {
        m.status = move.status;
        m.reason = std::string("the move to the placement: ") + MotionStatusName(move.status);
        m.log.push_back(m.reason);
        if (move.status == MotionStatus::kTimedOut) return m;
        continue;
      }
      m.status = MotionStatus::kSolved;
      m.reason.clear();
      m.X_base_object_placed = X_target;
      m.segments = {
          {"move", move.path, true, 0.0, 1.0},
          {"approach", approach.path, true, approach.achieved_length_m, approach.fraction},
          {"retreat", retreat.path, false, retreat.achieved_length_m, retreat.fraction}};
      return m;
    }
  }
  return m;
}

bool PickPlacePlanner::TouchesPlacedObject(double torso_m, const worldmodel::ArmJoints& q,
                                           const worldmodel::Shape& placed) const {
  worldmodel::RobotCollisionParams robot = params_.checker.robot;
  robot.gripper_opening_m = worldmodel::kGripperMaxOpening;
  for (const auto& s : worldmodel::RightArmSpheres(torso_m, q, robot)) {
    if (worldmodel::SignedDistance(placed, s.centre) <= s.radius_m) return true;
  }
  return false;
}

std::vector<worldmodel::ArmJoints> PickPlacePlanner::FreeSolutions(
    const RobotState& like, const Eigen::Isometry3d& X_base_tool, const CollisionQuery& query,
    int limit) const {
  if (limit < 0) limit = params_.max_ik_solutions;
  std::vector<worldmodel::ArmJoints> all = ik_.Solve(like.torso_m, X_base_tool);
  std::stable_sort(all.begin(), all.end(), [&](const auto& a, const auto& b) {
    return JointDistance(a, like.q) < JointDistance(b, like.q);
  });
  std::vector<worldmodel::ArmJoints> out;
  RobotState s = like;
  for (const auto& q : all) {
    if (static_cast<int>(out.size()) >= limit) break;
    // Distinct enough from one already kept to be worth a second try.
    bool near = false;
    for (const auto& o : out) near |= JointDistance(o, q) < 0.3;
    if (near) continue;
    s.q = q;
    if (!checker_.InCollision(s, query)) out.push_back(q);
  }
  return out;
}

std::vector<std::string> PickPlacePlanner::CollidingMovables(const ArmMotion& motion,
                                                             const RobotState& current,
                                                             const std::string& handled) const {
  std::vector<std::string> found;
  const auto note = [&](const std::vector<CollisionContact>& contacts) {
    for (const auto& c : contacts) {
      if (c.self || c.hit.layer != worldmodel::CollisionLayer::kKnownObjects) continue;
      const worldmodel::ObjectModel* o = world_.FindObject(c.hit.object_id);
      if (!o || !o->movable || o->id == handled) continue;
      if (std::find(found.begin(), found.end(), o->id) == found.end()) found.push_back(o->id);
    }
  };
  CollisionQuery q;
  q.arm.ignore_objects = {handled};
  q.held.ignore_stereo_points = true;
  for (const auto& segment : motion.segments) {
    RobotState s = current;
    if (!segment.holding) s.held.reset();
    if (segment.holding && !s.held && motion.grasp) {
      const worldmodel::ObjectModel* o = world_.FindObject(handled);
      if (o) s.held = Held(*o, *motion.grasp);
    }
    const double reach = HeldReachM(s);
    WalkPath(segment.path, {params_.move.check_resolution_m, reach, true}, [&](const PathStep& at) {
      s.q = at.q;
      note(checker_.Contacts(s, q));
      return true;
    });
  }
  return found;
}

std::vector<Eigen::Isometry3d> PickPlacePlanner::SuggestPlacements(
    const worldmodel::ObjectModel& object, const worldmodel::Region& region,
    const std::optional<Eigen::Isometry3d>& X_tool_object, bool prefer_region_yaw) const {
  // Set down upright, even when it is tilted in the hand now; the box shares the object's frame.
  const Eigen::Isometry3d X_base_object = UprightObjectPose(object);
  const worldmodel::OrientedBox upright(X_base_object, object.box.half_extents());
  const worldmodel::OrientedBox& r = region.box;
  const Eigen::Vector3d he = r.half_extents();
  const double step = params_.placement_step_m;
  // Candidate centres on a grid over the region's footprint, nearest the centre first; "in"
  // means overlaps (docs/architecture.md, "The planner and the domain"), so a centre inside the
  // footprint is in.
  std::vector<Eigen::Vector2d> uv;
  const int nx = static_cast<int>(std::floor(he.x() / step)),
            ny = static_cast<int>(std::floor(he.y() / step));
  for (int i = -nx; i <= nx; ++i) {
    for (int j = -ny; j <= ny; ++j) uv.emplace_back(i * step, j * step);
  }
  std::stable_sort(uv.begin(), uv.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.norm() < b.norm();
  });
  const double floor_z = (r.pose() * Eigen::Vector3d(0, 0, -he.z())).z();
  const double bottom_to_origin = upright.half_extents().z();
  worldmodel::CollisionExceptions except;
  except.ignore_objects = {object.id};
  except.ignore_stereo_points = true;
  // Orientations: the object's own, then turned about the vertical to square its box with the
  // region's (a parking space made for the object turned, or a region at an angle) by the
  // smallest such turn, then that turn and params_.placement_turns_rad more (a grasp taken at an
  // angle can still go in straight).
  // Held with the gripper pointing far from the way the shoulder reaches the region, the same
  // from the object turned so that it points that way.
  std::vector<double> turns;
  const auto add_turns = [&](double from) {
    const double d = worldmodel::YawOf(r.pose()) - worldmodel::YawOf(upright.pose()) - from;
    const double quarter = object.cylinder ? 2 * M_PI : M_PI / 2;
    const double square = from + std::remainder(d, quarter);
    // As it stands first; turned for the reach, squared first (a box left at an odd yaw is hard
    // to grasp again).
    std::vector<double> wanted;
    if (from == 0.0) wanted.push_back(from);
    wanted.push_back(square);
    for (const double extra : params_.placement_turns_rad) wanted.push_back(square + extra);
    if (from != 0.0) wanted.push_back(from);
    for (const double t : wanted) {
      bool seen = false;
      for (const double u : turns) seen = seen || std::abs(u - t) < 0.02;
      if (!seen) turns.push_back(t);
    }
  };
  add_turns(0.0);
  if (X_tool_object) {
    const Eigen::Vector3d pointing =
        (X_base_object.linear() * X_tool_object->linear().transpose()).col(0);
    if (pointing.head<2>().norm() > 0.5) {
      const Eigen::Vector3d c = r.center();
      const double reach =
          std::remainder(std::atan2(c.y() - worldmodel::kRightShoulderY, c.x() + 0.05) -
                             std::atan2(pointing.y(), pointing.x()),
                         2 * M_PI);
      if (std::abs(reach) > params_.reach_turn_min_rad) add_turns(reach);
    }
  }
  std::vector<Eigen::Isometry3d> out;
  std::vector<std::pair<Eigen::Vector2d, double>> taken;
  // False when the placement was offered already or collides; else adds it.
  const auto offer = [&](const Eigen::Vector2d& p, double turn) {
    for (const auto& [q, u] : taken) {
      if ((q - p).norm() < 1e-9 && std::abs(std::remainder(u - turn, 2 * M_PI)) < 0.02) {
        return false;
      }
    }
    taken.emplace_back(p, turn);
    const Eigen::Matrix3d Rz = Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    Eigen::Isometry3d X = X_base_object;
    X.linear() = Rz * X_base_object.linear();
    const Eigen::Vector3d c = r.pose() * Eigen::Vector3d(p.x(), p.y(), 0.0);
    X.translation() = Eigen::Vector3d(c.x(), c.y(), floor_z + bottom_to_origin);
    // Clear of everything but its support: the object's box, moved as the object, lifted 5 mm
    // and shrunk 2 mm.
    Eigen::Isometry3d Xb = X;
    Xb.translation().z() += 0.005;
    const worldmodel::OrientedBox probe(Xb, (object.box.half_extents().array() - 0.002).max(1e-4));
    if (world_.collision_map.CheckBox(probe, except)) return false;
    out.push_back(X);
    return true;
  };
  if (prefer_region_yaw && !object.cylinder) {
    // The space's own frame is the object's box frame where the generator set it: its yaw, not
    // only up to a quarter turn (the gripper's way in depends on which face it takes). Up to half
    // the placements keep it; the usual ones follow.
    const double region_turn =
        std::remainder(worldmodel::YawOf(r.pose()) - worldmodel::YawOf(upright.pose()), 2 * M_PI);
    const int first = (params_.max_placements + 1) / 2;
    int kept = 0;
    for (const auto& p : uv) {
      if (kept >= first) break;
      if (offer(p, region_turn)) ++kept;
    }
  }
  for (const auto& p : uv) {
    for (const double turn : turns) {
      if (static_cast<int>(out.size()) >= params_.max_placements) return out;
      offer(p, turn);
    }
  }
  return out;
}

}  // namespace pickplace::planning::motion
