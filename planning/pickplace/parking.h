#pragma once

// SuggestParkingSpace's geometry: where an object can be set down out of the way.

#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "planning/pickplace/domain_world.h"
#include "planning/pickplace/fluents.h"
#include "worldmodel/region.h"
#include "worldmodel/world_model.h"

namespace pickplace::planning::pickplace {

/// Parameters of parking-space suggestion, one struct per stage of ParkingSpaceGenerator; printed
/// in reports.
struct ParkingParams {
  /// Which spots are looked at, in which order, and how many are offered.
  struct Spots {
    /// Spacing of the spots sampled over the table top, metres.
    double grid_step_m = 0.025;
    /// The world's parking regions (RegionKind::kParking) are offered first, then sampled spots.
    bool named_parking_first = true;
    /// Spots are ranked by their distance from the nearest other movable object, held object's
    /// pick-up spot or parking space the goal holds (farther first, counted up to this), in steps
    /// of spread_step_m; within a step named regions first, then the spots nearest them. Two
    /// objects parked at once then stand apart, and setting one down or fetching it does not
    /// sweep through the other.
    double spread_cap_m = 1.0;
    double spread_step_m = 0.05;
    /// Spots looked at per generator at most (a bound on its cost).
    int max_examined = 1000;
    /// Spots offered per call at most.
    int max_candidates = 6;
  };
  /// The parking space a spot gives, and how far it keeps from the table's edges and the zones
  /// to avoid.
  struct Space {
    /// A parking space is the object's own bounding box at the spot, grown by this on every side
    /// (room for the small error of a real place; the original used a fixed 3 x 3 x 30 cm box).
    double margin_m = 0.005;
    /// Free distance from other objects, from the zones to avoid (more than a placement's offset
    /// inside the space, 2 cm) and from the table's edges.
    double clearance_m = 0.02;
  };
  /// The room the collision map must leave around and above the object at the spot.
  struct Room {
    /// Free distance from anything in the collision map around the object (walls, books, other
    /// objects): room for the fingers and wrist, so that setting it down or picking it up later
    /// does not sweep through a neighbour.
    double object_clearance_m = 0.02;
    /// Free height above the object: keeps spots out of the cabinet and under nothing.
    double headroom_m = 0.25;
    /// A round object needs only this much, which lets it stand in the cabinet's bottom
    /// compartment beside the goal regions, under the shelf: the strip of table right of the
    /// cabinet holds the can and the box only at its two ends, where every grasp of one touches
    /// the other. Boxes keep headroom_m: a box that slips from a grasp under the shelf falls
    /// where the camera does not see it. Pinned by
    /// ParkingTest.ARoundObjectMayBeParkedInTheCompartmentBesideTheGoalRegions.
    double round_headroom_m = 0.12;
  };
  /// A parked object must be seen again (its position confirmed, its next pick planned on a
  /// fresh look): of the sight lines from the narrow-stereo camera, pointed at the spot, to
  /// points on the object (a 3 x 3 grid over its top, three across the middle of the side that
  /// faces the camera), at least min_sight_fraction must be free in the collision map (known
  /// objects and laser cells; stereo points only farther than 2 sight_near_m from the object,
  /// where table-top strays do not lie) up to sight_near_m short of the object, checked every
  /// sight_step_m. A spot behind the cabinet's wall, or seen past its corner, is turned down
  /// (ParkingTest.SpotsHiddenFromTheCameraAreTurnedDown).
  struct Sight {
    bool require_line_of_sight = true;
    double min_sight_fraction = 0.75;
    double sight_step_m = 0.01;
    double sight_near_m = 0.03;
  };
  /// Where the object cannot be set down as it stands, it may be turned about the vertical,
  /// half way and then all the way to where the gripper, holding it as it will (or does),
  /// points away from the right shoulder: the arm then reaches farther out
  /// (ParkingTest.ObjectsAreTurnedToFaceAwayFromTheShoulder).
  struct Turns {
    bool face_shoulder = true;
    /// Turn only round objects (turning one changes nothing but the grasp; a turned box is seen
    /// at a new angle and its later grasps may no longer fit under a shelf). Off: on the
    /// perceived swap, turning round objects only made the task succeed no more often.
    bool turn_round_objects_only = false;
    /// Turns smaller than this are left out.
    double min_turn_rad = 0.1;
  };
  /// Whether the right arm can set the object down at the spot and pick it up again there.
  struct Fetch {
    /// Spots farther than this from the right shoulder are out of reach (pan axis to tool frame
    /// 1.001 m, less the grasp's depth into the object).
    double max_reach_m = 0.95;
    /// Forward grasps of the object at the spot tried for reachability, and IK solutions of each.
    int reach_grasps = 6;
    int reach_ik_solutions = 8;
    /// A fresh grasp that reaches the spot must also have the pick's straight lines there
    /// (PickPlacePlanner::CheckGraspLines: a collision-free grasp configuration among the first
    /// grasp_line_solutions, the approach, the closed fingers, the lift, each at its minimum
    /// length; stereo points and the other movable objects count, as for the pick): at the edge
    /// of reach the IK test alone passes spots where the approach switches IK branch or the
    /// closed fingers touch the table
    /// (ParkingTest.ASpotIsFetchableOnlyWhereThePicksStraightLinesWork).
    bool check_grasp_lines = true;
    int grasp_line_solutions = 3;
    /// And a spot is fetchable only when it stays so with the object this far off it along the
    /// table, each way in x and y (0: the spot alone): a place settles a few millimetres off, and
    /// the next perception fits it afresh; a box parked 7 cm from the cabinet's right wall and
    /// seen 5 mm nearer it is reached by no grasp (all touch the wall). A larger margin turns
    /// down spots the objects need (1 cm loses park_a for the can as well, and the two objects
    /// are then set down too close together right of the cabinet). Pinned by
    /// ParkingTest.ASpotStaysFetchableWithTheObjectAFewMillimetresOff.
    double fetch_margin_m = 0.005;
  };

  Spots spots;
  Space space;
  Room room;
  Sight sight;
  Turns turns;
  Fetch fetch;
};

/// Lazily enumerates parking spaces for one object: spots on the table top (the object's bottom
/// on the table, its yaw kept) that
/// - lie inside the table top, `space.clearance_m` from its edges;
/// - are free in the collision map (no object, wall, book, stereo or laser cell) with
///   `room.object_clearance_m` around the object and `room.headroom_m` above it
///   (`room.round_headroom_m` for a round object);
/// - are clear of every zone in `avoid` (regions by the overlap test with `space.clearance_m`;
///   motions by their swept volume);
/// - the camera sees (sight.require_line_of_sight);
/// - the right arm reaches: one of the first `fetch.reach_grasps` forward grasps of the object
///   there has a collision-free IK solution, and so has the start of its approach, and
///   (fetch.check_grasp_lines) the pick's straight lines there work (for a held object, its held
///   grasp as well: it is set down in that and picked up again in a fresh one).
/// First `first` (e.g. where the held object was picked from) when it passes, then the world's
/// parking regions (at their centres) and the sampled spots, farthest from the other movable
/// objects first (up to spots.spread_cap_m), and among equals the regions, then the spots nearest
/// them (or, without any, nearest the right arm's side of the table's front edge). At a spot the
/// object is turned to face away from the shoulder (turns.face_shoulder). Each is a Region (kind
/// kParking) named "<where>:<object>" ("park_a:thing0", "table(720,-530):thing0",
/// "from(740,-170):thing1"; millimetres in base_link) whose box is the object's bounding box at the
/// spot, grown by `space.margin_m`. Builds the world's motion planner for the reachability test.
class ParkingSpaceGenerator {
 public:
  /// Throws std::invalid_argument when the world has no table.
  ParkingSpaceGenerator(const PickPlaceWorld& world, worldmodel::ObjectModel object,
                        std::vector<Zone> avoid, ParkingParams params = {},
                        std::optional<Eigen::Isometry3d> X_base_first = std::nullopt);

  /// The next parking space, or nullopt when the spots are exhausted or spots.max_candidates were
  /// given.
  std::optional<worldmodel::Region> Next();

  /// True when, picked in `grasp` where it stands as `object`, the object can be set down where
  /// it goes next.
  using GraspFit =
      std::function<bool(const worldmodel::ObjectModel& object, const motion::Grasp& grasp)>;
  /// Only spots from which a forward grasp that `fit` accepts reaches the object (as well as the
  /// held grasp, while holding): a parked object must be picked up again in a grasp it can be put
  /// where it goes (deep under a shelf, a steep grasp has no approach). Call before Next.
  void RequireFittingGrasp(GraspFit fit) { fit_ = std::move(fit); }

  /// Spots looked at so far (passing or not).
  int examined() const { return examined_; }

  /// Why the spots looked at so far were turned down.
  struct Rejections {
    int off_table = 0;         ///< not inside the table top (with clearance from its edges)
    int occupied = 0;          ///< something in the collision map there (with clearance)
    int no_headroom = 0;       ///< something above it
    int in_avoided_zone = 0;   ///< overlaps a zone to avoid
    int unreachable = 0;       ///< no forward grasp there the arm reaches
    int no_fitting_grasp = 0;  ///< reached only by grasps unfit for where the object goes next
    int out_of_sight = 0;      ///< hidden from the camera (behind a wall, a book, an object)
  };
  const Rejections& rejected() const { return rejected_; }

 private:
  struct Spot {
    std::string where;
    Eigen::Vector2d xy_base;
    bool exact = false;  ///< `first`: the recorded pose itself
    bool named = false;  ///< one of the world's parking regions
  };
  /// The spot's parking space at the first orientation that passes every test.
  std::optional<worldmodel::Region> Passes(const Spot& spot) const;
  /// The spot's parking space with the object turned by `turn` about the vertical; else why not.
  std::optional<worldmodel::Region> PassesAt(const Spot& spot, double turn, Rejections& why) const;
  // PassesAt's steps, in order; each that fails counts why.
  /// The object's pose at the spot: upright on the table, turned by `turn`; `first` itself.
  Eigen::Isometry3d PoseAt(const Spot& spot, double turn) const;
  /// Inside the table top, space.clearance_m from its edges (a recorded pose is not checked).
  bool OnTable(const Spot& spot, const worldmodel::OrientedBox& box, Rejections& why) const;
  /// Free in the collision map around the object (room.object_clearance_m) and above it.
  bool RoomAt(const worldmodel::OrientedBox& box, const worldmodel::CollisionExceptions& except,
              Rejections& why) const;
  /// The parking space: the object's box at the spot grown by space.margin_m, its floor kept.
  worldmodel::Region SpaceAt(const Spot& spot, const worldmodel::OrientedBox& box) const;
  /// Away from where the object stands (unless `held`) and clear of every zone to avoid.
  bool ClearOfAvoided(const Spot& spot, const worldmodel::Region& region, bool held,
                      Rejections& why) const;
  /// Within reach, the held grasp (when `held`) reaches it, and a fresh forward grasp fetches the
  /// object there and fetch.fetch_margin_m off it.
  bool Reachable(const Eigen::Isometry3d& X, const worldmodel::ObjectModel& moved, double turn,
                 const std::set<std::string>& ignore, bool held, Rejections& why) const;
  /// True when the camera, pointed at `moved` where it would stand, sees it (see
  /// ParkingParams::Sight).
  bool InSight(const worldmodel::ObjectModel& moved,
               const worldmodel::CollisionExceptions& except) const;
  /// The turn about the vertical that points the tool away from the right shoulder at `xy`.
  double TurnAt(const Eigen::Vector2d& xy) const;

  const PickPlaceWorld& world_;
  worldmodel::ObjectModel object_;
  std::vector<Zone> avoid_;
  ParkingParams params_;
  std::optional<Eigen::Isometry3d> X_base_first_;
  /// The tool's yaw in base_link now (held), or as a forward grasp will take the object where it
  /// stands (face-aligned, nearest straight ahead: how objects come out of the cabinet).
  double tool_yaw_now_ = 0.0;
  GraspFit fit_;
  std::vector<Spot> spots_;
  std::size_t next_ = 0;
  int given_ = 0;
  int examined_ = 0;
  mutable Rejections rejected_;
};

/// Up to params.spots.max_candidates parking spaces, in ParkingSpaceGenerator's order.
std::vector<worldmodel::Region> SuggestParkingSpaces(
    const PickPlaceWorld& world, const worldmodel::ObjectModel& object,
    const std::vector<Zone>& avoid, const ParkingParams& params = {},
    std::optional<Eigen::Isometry3d> X_base_first = std::nullopt);

/// The object moved so that its pose (ObjectPose: the cylinder's when round, else the box's) is at
/// `X_base_object`.
worldmodel::ObjectModel MovedObject(const worldmodel::ObjectModel& object,
                                    const Eigen::Isometry3d& X_base_object);

}  // namespace pickplace::planning::pickplace
