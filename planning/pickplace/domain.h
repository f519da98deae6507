#pragma once

// The pickplace domain for the HPN engine (docs/architecture.md, "The planner and the domain"):
// nine operators (Scan, LookAt, ConfirmPosition, PlaceK, Place, Pick, Clear, Remove, Ungrasp;
// operators.h) with their results, side effects, primitives, suggestors (SuggestGrasps,
// SuggestPickMotion, SuggestPlaceMotion, SuggestParkingSpace; suggestors.h) and preconditions by
// abstraction level. planning/README.md, "The pickplace domain", maps the table row by row.

#include <set>
#include <string>
#include <vector>

#include "planning/hpn/goal.h"
#include "planning/hpn/operator.h"
#include "planning/pickplace/domain_world.h"
#include "planning/pickplace/fluents.h"
#include "planning/pickplace/parking.h"

namespace pickplace::planning::pickplace {

/// Per-operator costs (before the motion length is added); printed in reports. An abstract step
/// costs about what its refinement will (an abstract Place stands for a pick, a move and a place).
struct OperatorCosts {
  double scan = 1.0;
  double look_at = 0.5;
  double confirm_position = 0.5;
  double place_k = 0.0;
  double place = 3.0;
  double pick = 1.0;
  /// Clear's own cost: its refinement's Removes carry the work. Kept below the search's heuristic
  /// weight (1), so that a plan that clears a motion's occluders is finished before the search
  /// pulls the next (expensive) motion candidate.
  double clear = 0.5;
  double remove = 4.0;
  double ungrasp = 1.0;
};

/// Parameters of the domain; printed in reports.
struct DomainParams {
  /// In(X, R) as containment instead of overlap (docs/architecture.md, "The planner and the
  /// domain": "in" means overlaps, as in the original; containment is the option).
  bool strict_in = false;
  /// The goal order switch (planning/README.md): objects in the order they should reach their
  /// goal regions. A Place of X into a goal region costs `order_penalty` more when the goal it is
  /// regressed from still asks for In/KIn of an object ranked after X in a goal region (that
  /// object would then be placed first). Empty: no preference.
  std::vector<std::string> placement_order;
  double order_penalty = 0.5;
  OperatorCosts costs;
  /// A motion adds its joint-space length (rad) times this to its step's cost.
  double cost_per_rad = 0.05;
  /// Grasps SuggestGrasps offers per object, best first ("more grasps when it fails").
  int max_grasps = 48;
  /// Parking spaces avoid every goal region of the world (RegionKind::kGoal) besides the zones
  /// the current goal protects (the refinement goals do not name the top goal's regions;
  /// OperatorsTest.ProtectedZonesAreTheGoalsAndTheWorldsGoalRegions).
  bool parking_avoids_goal_regions = true;
  ParkingParams parking;
  /// The pick and place motions the suggestors plan (grasps, IK, straight lines, OMPL moves, the
  /// checker's padding). The executor hands one shared copy to every world revision it makes
  /// (PickPlaceWorld::motion_params), where the suggestors read it.
  motion::PickPlaceParams motion;
  /// Place into a goal region asks for HoldingFor(X, R) (a grasp X can be set down in R from)
  /// rather than Holding(X), so that an object held in a grasp that cannot be placed there is put
  /// down and picked again with another grasp instead of the same Place being replanned
  /// (OperatorsTest.PlaceIntoAGoalRegionAsksForAGraspThatFitsIt).
  bool regrasp_for_place = true;
  /// A pick whose goal asks for HoldingFor(X, R) is offered only when a place into R (movable
  /// objects aside) can follow it from the end of its lift: HoldingFor's own check, made before
  /// the pick rather than after it (OperatorsTest.PickForARegionOnlyWhenThePlaceIntoItCanFollow).
  bool pick_checks_holding_for = true;
  /// HoldingFor(X, R) may also be achieved by Pick(X, regrasp): X is first set down at a parking
  /// spot from which a forward grasp that fits R reaches it (a KIn of that spot, so a pick and a
  /// place before it), then picked there. The way out when no pick where X stands can be
  /// followed by the place into R (it was parked, put back or dropped in a bad spot); it costs
  /// the pick and place before it, so the plain Pick is planned first
  /// (OperatorsTest.PickForARegionMayGoByWayOfAParkingSpot).
  bool pick_via_parking = true;
  /// Planning time of one pick or place motion (all tiers), seconds.
  double motion_time_limit_s = 5.0;
};

/// What the suggestors did, summed over a run (all world revisions).
struct DomainStats {
  int grasp_calls = 0;            ///< SuggestGrasps streams opened
  int pick_motion_calls = 0;      ///< SuggestPickMotion streams opened
  int place_motion_calls = 0;     ///< SuggestPlaceMotion streams opened
  int parking_calls = 0;          ///< SuggestParkingSpace streams opened
  int motions_planned = 0;        ///< PlanPick / PlanPlace runs
  int motion_memo_hits = 0;       ///< motions answered from the world's per-revision memo
  int motions_failed = 0;         ///< runs that found no motion
  int picks_unfit_for_place = 0;  ///< picks dropped: no place into the HoldingFor region after
  int parking_spots_examined = 0;
  int parking_spots_offered = 0;
  ParkingSpaceGenerator::Rejections parking_rejected;  ///< why the other spots were turned down
  int planners_built = 0;            ///< collision checkers built (one per world revision used)
  double motion_cpu_s = 0.0;         ///< CPU time inside PlanPick / PlanPlace
  double planner_build_cpu_s = 0.0;  ///< CPU time building the planners (collision checkers)
  double parking_cpu_s = 0.0;        ///< CPU time in parking-space suggestion (reachability IK)
  double grasp_fit_cpu_s = 0.0;      ///< CPU time testing grasps against their destinations
  /// One line per motion planned: "pick thing0 [forward]: tier 2 through thing1 (0.12 s)"; and
  /// one per parking spot drawn: "park thing0 (revision 1, avoiding loc_back): park_a:thing0
  /// after 1 spots" ("none" when the stream ends).
  std::vector<std::string> log;
};

/// The pickplace domain. `stats` may be null; it must outlive the domain's use.
hpn::Domain MakePickPlaceDomain(const DomainParams& params = {}, DomainStats* stats = nullptr);

/// The objects a goal protects: those whose place or knowledge it constrains (In, KIn, Overlaps,
/// ¬Overlaps, LookedAt, Holding). Motions suggested for it pass through them only in the last tier.
std::set<std::string> ProtectedObjects(const hpn::Goal& goal);

/// The zones a parking space must stay clear of: every region or motion the goal names (In, KIn,
/// ClearX, Overlaps, ¬Overlaps) and, with params.parking_avoids_goal_regions, the world's goal
/// regions; each once.
std::vector<Zone> ProtectedZones(const hpn::Goal& goal, const PickPlaceWorld& world,
                                 const DomainParams& params);

/// The support a region's floor lies on: worldmodel::SupportUnder of the world's model.
std::string SupportUnder(const PickPlaceWorld& world, const worldmodel::Region& region);

}  // namespace pickplace::planning::pickplace
