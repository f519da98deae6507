#pragma once

// The pickplace domain's suggestors (docs/architecture.md, "The planner and the domain"):
// SuggestGrasps (grasp_suggestor.cc), SuggestPickMotion and SuggestPlaceMotion
// (motion_suggestors.cc), SuggestParkingSpace (parking_suggestor.cc). Each counts what it does in
// the context's statistics. Internal to planning/pickplace.

#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "planning/hpn/goal.h"
#include "planning/hpn/operator.h"
#include "planning/motion/grasps.h"
#include "planning/motion/pick_place.h"
#include "planning/pickplace/domain_context.h"
#include "planning/pickplace/fluents.h"
#include "worldmodel/region.h"
#include "worldmodel/world_model.h"

namespace pickplace::planning::pickplace::internal {

/// Where the goal will put `object` down: the regions R of its ClearX(R, {object}) fluents (Place's
/// level-1 precondition travels with the goal through the pick that serves it).
std::vector<worldmodel::Region> Destinations(const PickPlaceWorld& world, const hpn::Goal& goal,
                                             const std::string& object);

/// True when, held by `grasp`, the object can be set down at the first placement in every one of
/// `destinations` (GraspFits in grasp_suggestor.cc); its CPU time counted in the statistics.
bool FitsEvery(Context& ctx, const PickPlaceWorld& world, const motion::PickPlacePlanner& planner,
               const worldmodel::ObjectModel& object, const motion::Grasp& grasp,
               const std::vector<worldmodel::Region>& destinations);

/// SuggestGrasps for Pick(X): the object's grasps, at most DomainParams::max_grasps; those that fit
/// every destination of the goal first (lazily), then the others.
hpn::Suggestor GraspSuggestor(const std::shared_ptr<Context>& ctx, std::string object);

/// SuggestPickMotion for Pick(X) in the grasp bound by SuggestGrasps, through no object the goal
/// protects but X; for a goal's HoldingFor(X, R), only a pick that a place into R can follow
/// (DomainParams::pick_checks_holding_for).
hpn::Suggestor PickMotionSuggestor(const std::shared_ptr<Context>& ctx, std::string object);

/// The place of the held `object` into `target` from where the arm is (memoised per revision),
/// passing through no object of `protect`.
motion::ArmMotion PlaceMotionInto(Context& ctx, const PickPlaceWorld& world,
                                  const std::string& object, const worldmodel::Region& target,
                                  const std::set<std::string>& protect);

/// SuggestPlaceMotion for Place(X, R) (region fixed) or Ungrasp (region from the parking binding).
hpn::Suggestor PlaceMotionSuggestor(const std::shared_ptr<Context>& ctx, std::string object,
                                    std::optional<Zone> region, int from_level);

/// SuggestParkingSpace for Remove (put_back_first false) and Ungrasp (true: where the held object
/// was picked from first): ParkingSpaceGenerator's spots, clear of the zones the goal protects.
hpn::Suggestor ParkingSuggestor(const std::shared_ptr<Context>& ctx, std::string object,
                                bool put_back_first, int from_level);

/// The parking suggestor for Pick(X, regrasp): its spots (those a grasp fitting the goal's
/// region reaches), but not the one X stands in now (picking there is what failed).
hpn::Suggestor RegraspSpotSuggestor(const std::shared_ptr<Context>& ctx, std::string object);

}  // namespace pickplace::planning::pickplace::internal
