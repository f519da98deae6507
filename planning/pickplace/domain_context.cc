#include "planning/pickplace/domain_context.h"

#include <ctime>

namespace pickplace::planning::pickplace::internal {

const PickPlaceWorld& Pp(const hpn::World& world) { return hpn::WorldAs<PickPlaceWorld>(world); }

double CpuNow() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

std::string SetText(const std::set<std::string>& names) {
  std::string text = "{";
  for (const std::string& name : names) text += (text.size() > 1 ? ", " : "") + name;
  return text + "}";
}

const motion::PickPlacePlanner& PlannerOf(const PickPlaceWorld& world, Context& ctx) {
  if (world.planner_built()) return world.planner();
  const double t0 = CpuNow();
  const motion::PickPlacePlanner& planner = world.planner();
  ctx.Stats().planner_build_cpu_s += CpuNow() - t0;
  ++ctx.Stats().planners_built;
  return planner;
}

}  // namespace pickplace::planning::pickplace::internal
