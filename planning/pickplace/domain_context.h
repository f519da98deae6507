#pragma once

// What the pickplace domain's operators (operators.h) and suggestors (suggestors.h) share: the
// domain's parameters and statistics, and the world's planner with its construction timed. Internal
// to planning/pickplace.

#include <memory>
#include <set>
#include <string>

#include "planning/hpn/world.h"
#include "planning/pickplace/domain.h"
#include "planning/pickplace/domain_world.h"
#include "planning/pickplace/fluents.h"

namespace pickplace::planning::pickplace::internal {

/// The world of a query, as the pickplace domain's world.
const PickPlaceWorld& Pp(const hpn::World& world);

/// The process's CPU time, seconds.
double CpuNow();

/// The names as "{a, b}".
std::string SetText(const std::set<std::string>& names);

/// The shared state of the schemas and suggestors.
struct Context {
  DomainParams params;
  DomainStats* stats = nullptr;
  DomainStats scratch;  // counted here when the caller passes none
  /// HoldingFor's check: a place motion into the region from the held grasp (MakePickPlaceDomain).
  std::shared_ptr<const HoldingForFluent::PlaceCheck> place_check;

  DomainStats& Stats() { return stats != nullptr ? *stats : scratch; }
};

/// The world's planner, its construction timed once per revision.
const motion::PickPlacePlanner& PlannerOf(const PickPlaceWorld& world, Context& ctx);

}  // namespace pickplace::planning::pickplace::internal
