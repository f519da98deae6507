#pragma once

// The pickplace domain's nine operator schemas (docs/architecture.md, "The planner and the domain";
// planning/README.md, "The pickplace domain", maps them row by row): Scan, LookAt, ConfirmPosition,
// PlaceK, Place, Pick, Clear, Remove, Ungrasp. Each gives the operators that achieve a fluent, with
// their results, side effects, clobbers, primitives, suggestors (suggestors.h) and preconditions by
// level. Internal to planning/pickplace.

#include <memory>

#include "planning/hpn/operator.h"
#include "planning/pickplace/domain_context.h"

namespace pickplace::planning::pickplace::internal {

hpn::OperatorSchema ScanSchema(const std::shared_ptr<Context>& ctx);
hpn::OperatorSchema LookAtSchema(const std::shared_ptr<Context>& ctx);
hpn::OperatorSchema ConfirmPositionSchema(const std::shared_ptr<Context>& ctx);
hpn::OperatorSchema PlaceKSchema(const std::shared_ptr<Context>& ctx);
hpn::OperatorSchema PlaceSchema(const std::shared_ptr<Context>& ctx);
/// Pick(X) for Holding(X) or HoldingFor(X, R); for HoldingFor also Pick(X, regrasp), by way of a
/// parking spot (DomainParams::pick_via_parking).
hpn::OperatorSchema PickSchema(const std::shared_ptr<Context>& ctx);
/// Clear only when not already true, with the occluders of the current world.
hpn::OperatorSchema ClearSchema(const std::shared_ptr<Context>& ctx);
hpn::OperatorSchema RemoveSchema(const std::shared_ptr<Context>& ctx);
/// Ungrasp only while holding.
hpn::OperatorSchema UngraspSchema(const std::shared_ptr<Context>& ctx);

}  // namespace pickplace::planning::pickplace::internal
