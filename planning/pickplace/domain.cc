#include "planning/pickplace/domain.h"

#include <memory>
#include <unordered_set>

#include "planning/pickplace/domain_context.h"
#include "planning/pickplace/operators.h"
#include "planning/pickplace/suggestors.h"

namespace pickplace::planning::pickplace {

using hpn::Fluent;
using hpn::Goal;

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
  auto ctx = std::make_shared<internal::Context>();
  ctx->params = params;
  ctx->stats = stats;
  // HoldingFor(X, R): a place of X into R from the held grasp, any movable object aside (the
  // Clear of the place motion deals with those). A weak pointer: the check lives in the context.
  std::weak_ptr<internal::Context> weak = ctx;
  ctx->place_check = std::make_shared<const HoldingForFluent::PlaceCheck>(
      [weak](const PickPlaceWorld& world, const std::string& object, const Zone& region) {
        const std::shared_ptr<internal::Context> c = weak.lock();
        if (c == nullptr) return true;
        return internal::PlaceMotionInto(*c, world, object, region.RegionIn(world), {}).status ==
               motion::MotionStatus::kSolved;
      });
  hpn::Domain domain;
  domain.schemas = {internal::ScanSchema(ctx),
                    internal::LookAtSchema(ctx),
                    internal::ConfirmPositionSchema(ctx),
                    internal::PlaceKSchema(ctx),
                    internal::PlaceSchema(ctx),
                    internal::PickSchema(ctx),
                    internal::ClearSchema(ctx),
                    internal::RemoveSchema(ctx),
                    internal::UngraspSchema(ctx)};
  return domain;
}

}  // namespace pickplace::planning::pickplace
