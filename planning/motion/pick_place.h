#pragma once

#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "planning/motion/arm_planner.h"
#include "planning/motion/collision_checker.h"
#include "planning/motion/grasps.h"
#include "planning/motion/ik.h"
#include "planning/motion/straight_line.h"
#include "worldmodel/region.h"
#include "worldmodel/world_model.h"

namespace pickplace::planning::motion {

/// Parameters of pick and place motions; printed in reports.
struct PickPlaceParams {
  MoveParams move;
  StraightLineParams approach;  ///< along ApproachDirection(), solved backwards from the grasp
  StraightLineParams depart;    ///< lift after a grasp, retreat after a place
  /// The lift after a grasp, in base_link: along this (straight up) when no fixed solid lies
  /// over the object within the lift's desired length, so that an object slipping out of the
  /// gripper on the way falls back where it stood (lifted back and up, one picked near the
  /// table's front edge would fall to the floor); under a shelf, or when this way is too short,
  /// along RetreatDirection(), which takes it out from under. The retreat after a place goes along
  /// RetreatDirection().
  Eigen::Vector3d lift_direction = Eigen::Vector3d::UnitZ();
  GraspParams grasps;
  IkParams ik;
  CollisionCheckerParams checker;
  int max_grasps = 48;  ///< grasps tried per tier, best first
  /// Collision-free IK solutions tried per grasp or placement, nearest the current arm first.
  int max_ik_solutions = 3;
  /// A pick none of whose grasps works with those tries each grasp again with this many more
  /// (farther) solutions: at the edge of reach the nearest ones' approaches can all switch IK
  /// branch. Tried after the nearest, not with them, so that the grasps of ordinary picks do not
  /// change. Pinned by ParkingTest.APickTriesFartherIkSolutionsWhenTheNearestFail.
  int extra_ik_solutions = 3;
  int max_placements = 12;  ///< placement candidates sampled in a region
  /// Grasping and setting down, the fingers ignore stereo and laser cells this close above the
  /// support surface (the table still collides): stray stereo points reach 2.5 cm above a table
  /// top, and a 1 cm voxel's centre lies up to half a voxel above its point.
  double noise_band_m = 0.035;
  /// A grasp's fingers, closed on the object, must be clear of everything but it at its perceived
  /// width less this much: an object perceived wider than it is closes the fingers farther, and
  /// farther forward (lower, when pitched), which setting it down again must allow. Metres.
  double closed_fingers_margin_m = 0.005;
  /// The held object grown by this much on every side for the move of a place (the free-space
  /// part; not its straight approach into the region), when the move's start and end states
  /// allow: its pose in the hand is perception's, a few millimetres off. Metres; 0 turns it off.
  double held_move_padding_m = 0.01;
  /// Setting down, when only the fingers touch the support (closed on an object narrower than
  /// perceived, pitched fingers reach below its bottom), the object is released this much higher
  /// at most, in steps of release_step_m, and drops onto the support. Metres; 0 turns it off.
  double max_release_height_m = 0.015;
  double release_step_m = 0.005;
  double placement_step_m = 0.02;
  /// Placements try the object as it stands, squared with the region, and squared then turned
  /// about the vertical by each of these.
  std::vector<double> placement_turns_rad = {0.25, -0.25};
  /// See SuggestPlacements. Radians.
  double reach_turn_min_rad = 0.6;
};

/// Which objects a suggested motion may pass through (docs/architecture.md, "Motion").
enum class SuggestionTier {
  kCollisionFree = 1,        ///< collides with nothing
  kUnprotectedMovables = 2,  ///< only with movable objects the caller does not protect
  kAnyMovable = 3,           ///< with any movable object
};

/// One part of a pick or place: "move", "approach", "lift" or "retreat"; the domain puts a
/// "depart" before the move when the arm starts touching what it just let go of
/// (planning/pickplace: StartOfMotion).
struct MotionSegment {
  std::string name;
  ArmPath path;
  bool holding = false;          ///< the object is in the gripper during this segment
  double achieved_length_m = 0;  ///< straight lines: how far they went
  double fraction = 1.0;         ///< straight lines: achieved / desired
};

/// A pick (move + approach + grasp + lift) or place (move + approach + release + retreat).
struct ArmMotion {
  MotionStatus status = MotionStatus::kNoPath;
  std::string reason;  ///< why it failed, for people
  std::vector<MotionSegment> segments;
  std::optional<Grasp> grasp;
  Eigen::Isometry3d X_base_object_placed = Eigen::Isometry3d::Identity();  ///< places
  SuggestionTier tier = SuggestionTier::kCollisionFree;
  /// Movable objects the motion passes through (empty for tier 1): what the plan must clear.
  std::vector<std::string> colliding_objects;
  double planning_time_s = 0.0;
  /// What was tried and why it failed, one line per grasp or placement and tier.
  std::vector<std::string> log;

  /// All segments' waypoints in order.
  ArmPath FullPath() const;
};

/// Plans picks and places on one world model (one revision of it). Long-lived, non-copyable; its
/// collision checker is built once. Everything takes a deadline and returns a status.
class PickPlacePlanner {
 public:
  PickPlacePlanner(const worldmodel::WorldModel& world, PickPlaceParams params = {});
  PickPlacePlanner(const PickPlacePlanner&) = delete;
  PickPlacePlanner& operator=(const PickPlacePlanner&) = delete;

  /// A pick of `object_id` from the arm's current state (empty hand). Tiered: tier 1 first, then
  /// tier 2 (passing through movable objects not in `protect`), then tier 3. Throws
  /// std::invalid_argument for an unknown object or a state that holds something.
  ArmMotion PlanPick(const RobotState& current, const std::string& object_id,
                     const std::set<std::string>& protect = {},
                     const Deadline& deadline = {}) const;

  /// PlanPick with the given grasps of `object_id` (best first) instead of SuggestGrasps': the
  /// same tiers, each over these grasps only (the pickplace domain's SuggestGrasps binds one grasp
  /// and its SuggestPickMotion plans with it). No grasps gives kNoIk. Throws as PlanPick.
  ArmMotion PlanPickWithGrasps(const RobotState& current, const std::string& object_id,
                               const std::vector<Grasp>& grasps,
                               const std::set<std::string>& protect = {},
                               const Deadline& deadline = {}) const;

  /// A place of the held object (current.held) at one of `targets` (object poses in base_link,
  /// best first), standing on `support_id`. Tiered like PlanPick.
  ArmMotion PlanPlace(const RobotState& current, const std::vector<Eigen::Isometry3d>& targets,
                      const std::string& support_id, const std::set<std::string>& protect = {},
                      const Deadline& deadline = {}) const;

  /// Object poses for `object` set down inside `region` (its footprint inside the region's box,
  /// its bottom on the region's floor, its yaw kept), nearest the region's centre first, clear of
  /// the known objects other than the object itself. Given the held object's pose in the tool,
  /// also the object turned so that the gripper points from the shoulder towards the region, when
  /// held as it is it points more than reach_turn_min_rad away from that (the wrist turned on a
  /// move that stopped part-way: no placement with the object's yaw as it is has IK).
  /// With `prefer_region_yaw`, a box is first offered at the region's yaw, its box frame on the
  /// region's, at the positions nearest the centre (up to half of max_placements), then as
  /// usual: a parking space is made for the object at a yaw and checked there for the grasps
  /// that fetch it again; turned, it may have none. Round objects are offered as usual.
  std::vector<Eigen::Isometry3d> SuggestPlacements(
      const worldmodel::ObjectModel& object, const worldmodel::Region& region,
      const std::optional<Eigen::Isometry3d>& X_tool_object = std::nullopt,
      bool prefer_region_yaw = false) const;

  /// The straight parts of a pick of `object` (as given: it may stand elsewhere than in the world
  /// model) in `grasp`, from `current`'s torso (its joints seed the IK; its hand is taken empty):
  /// a collision-free grasp configuration (of the first `max_solutions`), an approach, the
  /// fingers closed, a lift, each as PlanPick checks them and at its minimum length; objects in
  /// `ignore` aside. The free-space move is not planned. kSolved, or the first failure's status
  /// with its reason in `why`. For parking: a spot the object can be fetched from again.
  MotionStatus CheckGraspLines(const RobotState& current, const worldmodel::ObjectModel& object,
                               const Grasp& grasp, const std::set<std::string>& ignore,
                               int max_solutions = 2, std::string* why = nullptr) const;

  /// The held object of a grasp of `object`.
  static HeldObject Held(const worldmodel::ObjectModel& object, const Grasp& grasp);

  const CollisionChecker& checker() const { return checker_; }
  const RightArmIk& ik() const { return ik_; }
  const worldmodel::WorldModel& world() const { return world_; }
  const PickPlaceParams& params() const { return params_; }

 private:
  /// The queries of a pick's grasp and approach, and of its lift (the held object off its
  /// support), from the move's query and the objects it may pass through.
  void GraspQueries(const worldmodel::ObjectModel& object, const CollisionQuery& move_q,
                    const std::set<std::string>& ignore, CollisionQuery* grasp_q,
                    CollisionQuery* lift_q) const;
  /// True when a fixed solid (a shelf) lies over the object within the lift's length.
  bool Covered(const worldmodel::ObjectModel& object) const;
  /// A pick's approach, closed fingers and lift from the grasp configuration q_grasp.
  struct GraspLines {
    MotionStatus status = MotionStatus::kTooShort;
    std::string reason;
    StraightLineResult approach, lift;
  };
  GraspLines PlanGraspLines(const RobotState& current, const worldmodel::ObjectModel& object,
                            const Grasp& g, const worldmodel::ArmJoints& q_grasp,
                            const CollisionQuery& grasp_q, const CollisionQuery& lift_q,
                            bool covered, const StraightLineParams& approach_params,
                            const StraightLineParams& lift_params) const;
  ArmMotion PlanPickTier(const RobotState& current, const worldmodel::ObjectModel& object,
                         const std::set<std::string>& ignore, const Deadline& deadline,
                         const std::vector<Grasp>* grasps = nullptr) const;
  ArmMotion PlanPickImpl(const RobotState& current, const std::string& object_id,
                         const std::set<std::string>& protect, const Deadline& deadline,
                         const std::vector<Grasp>* grasps) const;
  /// Collision-free configurations that set the held object down at X_target (an object pose in
  /// base_link): at the target itself or, when only the fingers touch the support there, released
  /// up to max_release_height_m above it in steps of release_step_m.
  struct Release {
    std::vector<worldmodel::ArmJoints> solutions;  ///< empty: none found
    double lift = 0.0;         ///< how far above X_target the object is let go, metres
    bool unreachable = false;  ///< no IK at X_target itself
    std::string touches;       ///< what the first reachable configuration at X_target touches
  };
  Release ReleaseSolutions(const RobotState& current, const Eigen::Isometry3d& X_target,
                           const Eigen::Isometry3d& X_tool_object, const std::string& support_id,
                           const CollisionQuery& place_q) const;
  ArmMotion PlanPlaceTier(const RobotState& current, const std::vector<Eigen::Isometry3d>& targets,
                          const std::string& support_id, const std::set<std::string>& ignore,
                          const Deadline& deadline) const;
  /// True when the open gripper's spheres at q touch `placed` (an object just set down).
  bool TouchesPlacedObject(double torso_m, const worldmodel::ArmJoints& q,
                           const worldmodel::Shape& placed) const;
  /// Up to `limit` (max_ik_solutions when negative) distinct collision-free IK solutions, nearest
  /// `like` first.
  std::vector<worldmodel::ArmJoints> FreeSolutions(const RobotState& like,
                                                   const Eigen::Isometry3d& X_base_tool,
                                                   const CollisionQuery& query,
                                                   int limit = -1) const;
  std::vector<std::string> CollidingMovables(const ArmMotion& motion, const RobotState& current,
                                             const std::string& handled) const;

  const worldmodel::WorldModel& world_;
  PickPlaceParams params_;
  CollisionChecker checker_;
  RightArmIk ik_;
};

}  // namespace pickplace::planning::motion
