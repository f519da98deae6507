#include "planning/pickplace/parking.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "planning/motion/grasps.h"
#include "planning/motion/straight_line.h"
#include "worldmodel/overlap.h"
#include "worldmodel/pose.h"
#include "worldmodel/robot/pr2_arm.h"
#include "worldmodel/robot/pr2_model.h"

namespace pickplace::planning::pickplace {
namespace {

std::string Millimetres(const Eigen::Vector2d& xy) {
  return "(" + std::to_string(static_cast<long>(std::lround(xy.x() * 1000))) + "," +
         std::to_string(static_cast<long>(std::lround(xy.y() * 1000))) + ")";
}

// The right shoulder's pan axis at the height of the shoulder lift joint, in base_link.
Eigen::Vector3d ShoulderPosition(double torso_m) {
  return {-0.05, worldmodel::kRightShoulderY, 0.739675 + torso_m};
}

// Height of the object's pose origin above its bottom.
// Standing upright (its box shares its frame): half its height.
double OriginAboveBottom(const worldmodel::ObjectModel& object) {
  return object.box.half_extents().z();
}

// True when the right arm, its hand empty, has a collision-free IK solution at `X_tool` (of the
// first params.reach_ik_solutions; stereo points and the objects in `ignore` aside) and one at
// the start of an approach of minimum length to it.
bool ReachesToolPose(const PickPlaceWorld& world, const Eigen::Isometry3d& X_tool,
                     const std::set<std::string>& ignore, const ParkingParams::Fetch& params) {
  const motion::PickPlacePlanner& planner = world.planner();
  const auto& arm = world.robot().arm;
  motion::CollisionQuery query;
  query.arm.ignore_objects = ignore;
  query.arm.ignore_stereo_points = true;
  motion::RobotState state = arm;
  state.held.reset();
  state.gripper_opening_m = worldmodel::kGripperMaxOpening;
  // A free IK solution at the tool pose and one at the start of its approach.
  Eigen::Isometry3d X_pre = X_tool;
  X_pre.translation() -= world.motion_params().approach.min_length_m * motion::ApproachDirection();
  if (!planner.ik().SolveNearest(state.torso_m, X_pre, arm.q)) return false;
  int solutions = 0;
  for (const auto& q : planner.ik().Solve(state.torso_m, X_tool)) {
    if (solutions++ >= params.reach_ik_solutions) break;
    state.q = q;
    if (!planner.checker().InCollision(state, query)) return true;
  }
  return false;
}

// True when `moved` (the object where it would stand) can be picked up again there: of its
// forward grasps, nearest `tool_yaw` first and only those `fit` accepts (when set), one of the
// first params.reach_grasps passes ReachesToolPose and (params.check_grasp_lines) the pick's
// straight lines; objects in `ignore` aside. `no_fitting` is set when `fit` accepted none.
bool FetchableAt(const PickPlaceWorld& world, const worldmodel::ObjectModel& moved, double tool_yaw,
                 const std::set<std::string>& ignore, const ParkingParams::Fetch& params,
                 const ParkingSpaceGenerator::GraspFit& fit, bool* no_fitting) {
  // The forward grasps of the object there, those whose yaw is nearest tool_yaw first; with a fit
  // required, only those that fit where the object goes next.
  std::vector<motion::Grasp> grasps =
      motion::SuggestGrasps(moved, world.model(), world.motion_params().grasps);
  grasps.erase(std::remove_if(grasps.begin(), grasps.end(),
                              [](const motion::Grasp& g) { return g.name.rfind("forward", 0); }),
               grasps.end());
  const auto off = [tool_yaw](const motion::Grasp& g) {
    return std::abs(std::remainder(worldmodel::YawOf(g.X_base_tool) - tool_yaw, 2 * M_PI));
  };
  std::stable_sort(grasps.begin(), grasps.end(),
                   [&](const motion::Grasp& a, const motion::Grasp& b) {
                     return off(a) + 0.1 * a.cost < off(b) + 0.1 * b.cost;
                   });
  motion::RobotState fetching = world.robot().arm;
  fetching.held.reset();
  int tried = 0;
  for (const auto& g : grasps) {
    if (tried >= params.reach_grasps) break;
    if (fit && !fit(moved, g)) continue;
    ++tried;
    if (!ReachesToolPose(world, g.X_base_tool, ignore, params)) continue;
    // The pick's own straight lines, as it will plan them (at the edge of reach an approach can
    // switch IK branch, closed fingers can touch the table, stray stereo points can be in the way).
    if (!params.check_grasp_lines ||
        world.planner().CheckGraspLines(fetching, moved, g, ignore, params.grasp_line_solutions) ==
            motion::MotionStatus::kSolved) {
      return true;
    }
  }
  if (no_fitting) *no_fitting = fit && tried == 0;
  return false;
}

}  // namespace

worldmodel::ObjectModel MovedObject(const worldmodel::ObjectModel& object,
                                    const Eigen::Isometry3d& X_base_object) {
  const Eigen::Isometry3d T = X_base_object * motion::ObjectPose(object).inverse();
  worldmodel::ObjectModel moved = object;
  moved.box = object.box.TransformedBy(T);
  if (object.cylinder) moved.cylinder = object.cylinder->TransformedBy(T);
  return moved;
}

ParkingSpaceGenerator::ParkingSpaceGenerator(const PickPlaceWorld& world,
                                             worldmodel::ObjectModel object,
                                             std::vector<Zone> avoid, ParkingParams params,
                                             std::optional<Eigen::Isometry3d> X_base_first)
    : world_(world),
      object_(std::move(object)),
      avoid_(std::move(avoid)),
      params_(params),
      X_base_first_(std::move(X_base_first)) {
  const auto& table = world_.model().table;
  if (!table) throw std::invalid_argument("parking: the world model has no table");
  if (X_base_first_) {
    spots_.push_back({"from" + Millimetres(X_base_first_->translation().head<2>()),
                      X_base_first_->translation().head<2>(), true});
  }
  // The tool's yaw now (held) or as a forward grasp will take it (face-aligned, nearest ahead).
  const double object_yaw = worldmodel::YawOf(motion::ObjectPose(object_));
  const auto& arm = world_.robot().arm;
  if (arm.held && arm.held->id == object_.id) {
    tool_yaw_now_ = worldmodel::YawOf(worldmodel::RightArmToolPose(arm.torso_m, arm.q));
  } else if (!object_.cylinder) {
    tool_yaw_now_ = object_yaw - (M_PI / 2) * std::round(object_yaw / (M_PI / 2));
  }
  std::vector<Eigen::Vector2d> anchors;
  std::vector<Spot> candidates;
  if (params_.spots.named_parking_first) {
    for (const auto& region : world_.regions()) {
      if (region.kind != worldmodel::RegionKind::kParking) continue;
      const Eigen::Vector2d xy = region.box.center().head<2>();
      candidates.push_back({region.name, xy, false, true});
      anchors.push_back(xy);
    }
  }
  if (anchors.empty()) {
    // The right arm's side of the front edge, a little way in.
    const Eigen::Vector3d a = table->front_edge[0], b = table->front_edge[1];
    const Eigen::Vector2d along = (b - a).head<2>().normalized();
    Eigen::Vector2d inward(-along.y(), along.x());
    if (inward.dot(table->top.center().head<2>() - a.head<2>()) < 0) inward = -inward;
    const double t = std::clamp((-0.35 - a.y()) / std::max(1e-9, b.y() - a.y()), 0.0, 1.0);
    anchors.push_back(a.head<2>() + t * (b - a).head<2>() + 0.15 * inward);
  }
  // Sampled spots over the table top.
  const worldmodel::OrientedBox& top = table->top;
  const double step = params_.spots.grid_step_m;
  if (!(step > 0)) throw std::invalid_argument("parking: grid_step_m must be positive");
  if (!(params_.spots.spread_step_m > 0)) {
    throw std::invalid_argument("parking: spread_step_m must be positive");
  }
  const int nx = static_cast<int>(std::floor(top.half_extents().x() / step));
  const int ny = static_cast<int>(std::floor(top.half_extents().y() / step));
  // Spots beyond the arm's reach (the cheap bound of Passes) are left out here, so that they do
  // not use up max_examined.
  const Eigen::Vector3d p_shoulder = ShoulderPosition(arm.torso_m);
  const double centre_z = table->height_m + object_.box.half_extents().z();
  for (int i = -nx; i <= nx; ++i) {
    for (int j = -ny; j <= ny; ++j) {
      const Eigen::Vector3d p = top.pose() * Eigen::Vector3d(i * step, j * step, 0.0);
      if ((Eigen::Vector3d(p.x(), p.y(), centre_z) - p_shoulder).norm() >
          params_.fetch.max_reach_m) {
        continue;
      }
      candidates.push_back({"table" + Millimetres(p.head<2>()), p.head<2>(), false, false});
    }
  }
  // Farthest from the other movable objects first (in steps, up to the cap), then the named
  // regions, then nearest the anchors.
  // An object in the hand counts where it was picked up: an Ungrasp puts it back there.
  std::vector<Eigen::Vector2d> others;
  for (const auto& o : world_.model().objects) {
    if (!o.movable || o.id == object_.id || (arm.held && arm.held->id == o.id)) continue;
    others.push_back(o.box.center().head<2>());
  }
  if (arm.held && arm.held->id != object_.id && world_.robot().X_base_picked_from) {
    others.push_back(world_.robot().X_base_picked_from->translation().head<2>());
  }
  // So do the parking spaces the goal holds for other objects (chosen earlier in the regression,
  // filled later).
  for (const Zone& zone : avoid_) {
    if (zone.is_motion()) continue;
    const worldmodel::Region& r = zone.RegionIn(world_);
    if (r.kind == worldmodel::RegionKind::kParking) others.push_back(r.box.center().head<2>());
  }
  const auto spread = [&](const Spot& s) {
    double d = params_.spots.spread_cap_m;
    for (const auto& o : others) d = std::min(d, (s.xy_base - o).norm());
    return static_cast<int>(std::floor(d / params_.spots.spread_step_m + 1e-9));
  };
  const auto distance = [&anchors](const Spot& s) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& a : anchors) best = std::min(best, (s.xy_base - a).norm());
    return best;
  };
  struct Keyed {
    int spread;
    double distance;
    Spot spot;
  };
  std::vector<Keyed> keyed;
  keyed.reserve(candidates.size());
  for (auto& c : candidates) keyed.push_back({spread(c), distance(c), std::move(c)});
  std::stable_sort(keyed.begin(), keyed.end(), [](const Keyed& a, const Keyed& b) {
    if (a.spread != b.spread) return a.spread > b.spread;
    if (a.spot.named != b.spot.named) return a.spot.named;
    return a.distance < b.distance;
  });
  for (auto& k : keyed) spots_.push_back(std::move(k.spot));
}

double ParkingSpaceGenerator::TurnAt(const Eigen::Vector2d& xy) const {
  if (!params_.turns.face_shoulder) return 0.0;
  const double away =
      std::atan2(xy.y() - worldmodel::kRightShoulderY, xy.x() + 0.05);  // from the pan axis
  const double turn = std::remainder(away - tool_yaw_now_, 2 * M_PI);
  return std::abs(turn) < params_.turns.min_turn_rad ? 0.0 : turn;
}

std::optional<worldmodel::Region> ParkingSpaceGenerator::Next() {
  while (given_ < params_.spots.max_candidates && examined_ < params_.spots.max_examined &&
         next_ < spots_.size()) {
    const Spot& spot = spots_[next_++];
    ++examined_;
    if (std::optional<worldmodel::Region> region = Passes(spot)) {
      ++given_;
      return region;
    }
  }
  return std::nullopt;
}

std::optional<worldmodel::Region> ParkingSpaceGenerator::Passes(const Spot& spot) const {
  // Straight first, then turned half and all the way to face away from the shoulder: near the
  // cabinet a turned arm comes in along its wall, far out only a turned one reaches.
  std::vector<double> turns = {0.0};
  const bool may_turn = object_.cylinder || !params_.turns.turn_round_objects_only;
  const double full = spot.exact || !may_turn ? 0.0 : TurnAt(spot.xy_base);
  if (full != 0.0) {
    if (std::abs(0.5 * full) >= params_.turns.min_turn_rad) turns.push_back(0.5 * full);
    turns.push_back(full);
  }
  Rejections why;
  for (const double turn : turns) {
    why = {};
    if (std::optional<worldmodel::Region> region = PassesAt(spot, turn, why)) return region;
  }
  // A spot counts once, by the reason its last orientation failed.
  rejected_.off_table += why.off_table;
  rejected_.occupied += why.occupied;
  rejected_.no_headroom += why.no_headroom;
  rejected_.in_avoided_zone += why.in_avoided_zone;
  rejected_.unreachable += why.unreachable;
  rejected_.no_fitting_grasp += why.no_fitting_grasp;
  rejected_.out_of_sight += why.out_of_sight;
  return std::nullopt;
}

bool ParkingSpaceGenerator::InSight(const worldmodel::ObjectModel& moved,
                                    const worldmodel::CollisionExceptions& except) const {
  const double torso = world_.robot().arm.torso_m;
  const Eigen::Vector3d centre = moved.box.center();
  const auto [pan, tilt] = worldmodel::HeadAnglesToLookAt(torso, centre);
  const Eigen::Vector3d eye = worldmodel::NarrowStereoOpticalPose(torso, pan, tilt).translation();
  Eigen::Vector3d towards = eye - centre;
  towards.z() = 0.0;
  const double flat = towards.norm();
  if (flat > 1e-9) towards /= flat;
  // Points on the top (a 3 x 3 grid over 60 % of it) and across the middle of the side that faces
  // the camera (its bounding box's support towards the camera, at half height).
  const Eigen::Matrix3d& R = moved.box.pose().linear();
  const Eigen::Vector3d he = moved.box.half_extents();
  std::vector<Eigen::Vector3d> targets;
  for (int i = -1; i <= 1; ++i) {
    for (int j = -1; j <= 1; ++j) {
      targets.push_back(centre + R * Eigen::Vector3d(0.6 * i * he.x(), 0.6 * j * he.y(), he.z()));
    }
  }
  const Eigen::Vector3d side = moved.box.Support(towards) - centre;
  const Eigen::Vector3d facing =
      centre + Eigen::Vector3d(towards.dot(side) * towards.x(), towards.dot(side) * towards.y(), 0);
  const Eigen::Vector3d across(-towards.y(), towards.x(), 0.0);
  const double lateral = 0.6 * std::min(he.x(), he.y());
  for (int k = -1; k <= 1; ++k) targets.push_back(facing + k * lateral * across);
  worldmodel::CollisionExceptions near = except;
  near.ignore_stereo_points = true;
  const int allowed_hidden = static_cast<int>(std::floor(
      (1.0 - params_.sight.min_sight_fraction) * static_cast<double>(targets.size()) + 1e-9));
  int hidden = 0;
  for (const Eigen::Vector3d& target : targets) {
    const Eigen::Vector3d ray = target - eye;
    const double length = ray.norm();
    if (length <= params_.sight.sight_near_m) continue;
    const Eigen::Vector3d unit = ray / length;
    const double stop = length - params_.sight.sight_near_m;
    for (double s = 0.0; s <= stop; s += params_.sight.sight_step_m) {
      const bool close = length - s < 2 * params_.sight.sight_near_m;
      if (world_.model().collision_map.CheckPoint(eye + s * unit, close ? near : except)) {
        if (++hidden > allowed_hidden) return false;
        break;
      }
    }
  }
  return true;
}

Eigen::Isometry3d ParkingSpaceGenerator::PoseAt(const Spot& spot, double turn) const {
  const worldmodel::TableModel& table = *world_.model().table;
  Eigen::Isometry3d X = motion::UprightObjectPose(object_);  // set down upright
  if (spot.exact) {
    X = *X_base_first_;
  } else {
    X.linear() = Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()).toRotationMatrix() * X.linear();
    X.translation() << spot.xy_base.x(), spot.xy_base.y(),
        table.height_m + OriginAboveBottom(object_);
  }
  return X;
}

bool ParkingSpaceGenerator::OnTable(const Spot& spot, const worldmodel::OrientedBox& box,
                                    Rejections& why) const {
  const worldmodel::TableModel& table = *world_.model().table;
  const double clearance = params_.space.clearance_m;
  // Inside the table top, clear of its edges (a recorded pose may be on a shelf: not checked).
  if (!spot.exact) {
    const Eigen::Isometry3d X_top_base = table.top.pose().inverse();
    const Eigen::Vector3d the = table.top.half_extents();
    for (const Eigen::Vector3d& corner : box.Corners()) {
      const Eigen::Vector3d c = X_top_base * corner;
      if (std::abs(c.x()) > the.x() - clearance || std::abs(c.y()) > the.y() - clearance) {
        ++why.off_table;
        return false;
      }
    }
  }
  return true;
}

bool ParkingSpaceGenerator::RoomAt(const worldmodel::OrientedBox& box,
                                   const worldmodel::CollisionExceptions& except,
                                   Rejections& why) const {
  const Eigen::Vector3d he = box.half_extents();
  Eigen::Isometry3d Xp = box.pose();
  Xp.translation().z() += 0.005;
  const worldmodel::OrientedBox probe(Xp, Eigen::Vector3d(he.x() + params_.room.object_clearance_m,
                                                          he.y() + params_.room.object_clearance_m,
                                                          std::max(1e-4, he.z() - 0.002)));
  if (world_.model().collision_map.CheckBox(probe, except)) {
    ++why.occupied;
    return false;
  }
  const double headroom = object_.cylinder
                              ? std::min(params_.room.headroom_m, params_.room.round_headroom_m)
                              : params_.room.headroom_m;
  Eigen::Isometry3d Xc = box.pose();
  Xc.translation().z() += he.z() + 0.5 * headroom;
  const worldmodel::OrientedBox column(Xc, Eigen::Vector3d(he.x(), he.y(), 0.5 * headroom));
  if (world_.model().collision_map.CheckBox(column, except)) {
    ++why.no_headroom;
    return false;
  }
  return true;
}

worldmodel::Region ParkingSpaceGenerator::SpaceAt(const Spot& spot,
                                                  const worldmodel::OrientedBox& box) const {
  const Eigen::Vector3d he = box.half_extents();
  // The object's box grown by the margin around and above: its floor stays the object's bottom,
  // so that a placement in it stands on the table.
  Eigen::Isometry3d X_spot = box.pose();
  X_spot.translation().z() += 0.5 * params_.space.margin_m;
  return worldmodel::Region{
      spot.where + ":" + object_.id, worldmodel::RegionKind::kParking,
      worldmodel::OrientedBox(X_spot,
                              he + Eigen::Vector3d(params_.space.margin_m, params_.space.margin_m,
                                                   0.5 * params_.space.margin_m))};
}

bool ParkingSpaceGenerator::ClearOfAvoided(const Spot& spot, const worldmodel::Region& region,
                                           bool held, Rejections& why) const {
  const double clearance = params_.space.clearance_m;
  // Not where the object already is (it would be "in" the space without moving): unless held.
  if (!held && !spot.exact &&
      worldmodel::Overlaps(object_.shape(), worldmodel::Shape(region.box), clearance)) {
    ++why.occupied;
    return false;
  }
  const worldmodel::Region grown{
      region.name, region.kind,
      worldmodel::OrientedBox(region.box.pose(),
                              region.box.half_extents() + Eigen::Vector3d::Constant(clearance))};
  for (const Zone& zone : avoid_) {
    if (zone.is_motion()) {
      const MotionVolume& m = *zone.motion();
      for (std::size_t i = 0; i < m.motion.segments.size(); ++i) {
        // The free-space move is planned again from wherever the arm is when it runs (a motion
        // starts where the arm is), and can go round an object parked in its way; the straight
        // lines at the object cannot.
        if (m.motion.segments[i].name == "move") continue;
        const motion::SweptOverlaps& o =
            world_.validity().Overlaps(m.segment_states[i], m.motion.segments[i].path, {grown});
        if (!o.regions.empty()) {
          ++why.in_avoided_zone;
          return false;
        }
      }
    } else if (worldmodel::Overlaps(region.box, zone.RegionIn(world_).box, clearance)) {
      ++why.in_avoided_zone;
      return false;
    }
  }
  return true;
}

bool ParkingSpaceGenerator::Reachable(const Eigen::Isometry3d& X,
                                      const worldmodel::ObjectModel& moved, double turn,
                                      const std::set<std::string>& ignore, bool held,
                                      Rejections& why) const {
  const worldmodel::OrientedBox& box = moved.box;
  // Reachable: a forward grasp there with a free IK solution, and the start of its approach.
  // First the cheap bound: within the arm's reach (pan axis to tool frame, 1.0 m) of the shoulder.
  const Eigen::Vector3d p_shoulder = ShoulderPosition(world_.robot().arm.torso_m);
  if ((box.center() - p_shoulder).norm() > params_.fetch.max_reach_m) {
    ++why.unreachable;
    return false;
  }
  const auto& arm = world_.robot().arm;
  // Held: the held grasp carried to the spot must reach it (to set the object down).
  if (held) {
    const Eigen::Isometry3d X_object_tool =
        motion::ObjectPose(object_).inverse() * worldmodel::RightArmToolPose(arm.torso_m, arm.q);
    if (!ReachesToolPose(world_, X * X_object_tool, ignore, params_.fetch)) {
      ++why.unreachable;
      return false;
    }
  }
  // A fresh forward grasp there (to pick it up again, when held: a held grasp that sets it down
  // beside a wall can leave no fresh grasp that reaches it).
  bool no_fitting = false;
  if (FetchableAt(world_, moved, tool_yaw_now_ + turn, ignore, params_.fetch, fit_, &no_fitting)) {
    // Still so with the object fetch_margin_m off the spot along the table, each way.
    const double d = params_.fetch.fetch_margin_m;
    if (d <= 0) return true;
    for (const Eigen::Vector3d& off : {Eigen::Vector3d(d, 0, 0), Eigen::Vector3d(-d, 0, 0),
                                       Eigen::Vector3d(0, d, 0), Eigen::Vector3d(0, -d, 0)}) {
      Eigen::Isometry3d X_off = motion::ObjectPose(moved);
      X_off.translation() += off;
      if (!FetchableAt(world_, MovedObject(moved, X_off), tool_yaw_now_ + turn, ignore,
                       params_.fetch, fit_, nullptr)) {
        ++why.unreachable;
        return false;
      }
    }
    return true;
  }
  if (no_fitting) {
    ++why.no_fitting_grasp;
  } else {
    ++why.unreachable;
  }
  return false;
}

std::optional<worldmodel::Region> ParkingSpaceGenerator::PassesAt(const Spot& spot, double turn,
                                                                  Rejections& why) const {
  const Eigen::Isometry3d X = PoseAt(spot, turn);
  const worldmodel::ObjectModel moved = MovedObject(object_, X);
  const worldmodel::OrientedBox& box = moved.box;
  if (!OnTable(spot, box, why)) return std::nullopt;
  // Free in the collision map with room around, and headroom above. Stray stereo points on the
  // table top do not count, as for the place itself.
  // The held object is in the hand, wherever the world model shows it.
  std::set<std::string> ignore = {object_.id};
  if (world_.robot().arm.held) ignore.insert(world_.robot().arm.held->id);
  worldmodel::CollisionExceptions except;
  except.ignore_objects = ignore;
  except.ignore_stereo_points = true;
  if (!RoomAt(box, except, why)) return std::nullopt;
  const worldmodel::Region region = SpaceAt(spot, box);
  // Clear of the zones to avoid.
  const bool held = world_.robot().arm.held && world_.robot().arm.held->id == object_.id;
  if (!ClearOfAvoided(spot, region, held, why)) return std::nullopt;
  // In sight of the camera (cheaper than the reach below, and a hidden spot fails often: right of
  // the cabinet, behind its wall).
  if (params_.sight.require_line_of_sight && !spot.exact) {
    worldmodel::CollisionExceptions sight;
    sight.ignore_objects = ignore;
    if (!InSight(moved, sight)) {
      ++why.out_of_sight;
      return std::nullopt;
    }
  }
  if (!Reachable(X, moved, turn, ignore, held, why)) return std::nullopt;
  return region;
}

std::vector<worldmodel::Region> SuggestParkingSpaces(
    const PickPlaceWorld& world, const worldmodel::ObjectModel& object,
    const std::vector<Zone>& avoid, const ParkingParams& params,
    std::optional<Eigen::Isometry3d> X_base_first) {
  ParkingSpaceGenerator generator(world, object, avoid, params, std::move(X_base_first));
  std::vector<worldmodel::Region> out;
  while (auto region = generator.Next()) out.push_back(std::move(*region));
  return out;
}

}  // namespace pickplace::planning::pickplace
