#include "planning/pickplace/suggestors.h"

#include <cmath>
#include <map>
#include <memory>
#include <utility>

#include "planning/pickplace/domain.h"
#include "planning/pickplace/parking.h"

namespace pickplace::planning::pickplace::internal {

using hpn::Candidate;
using hpn::CandidateStream;
using hpn::Suggestor;
using hpn::SuggestQuery;

Suggestor ParkingSuggestor(const std::shared_ptr<Context>& ctx, std::string object,
                           bool put_back_first, int from_level) {
  Suggestor s;
  s.name = kParkingSuggestor;
  s.from_level = from_level;
  s.depends_on_goal = true;  // clear of the zones the goal protects
  s.suggest = [ctx, object, put_back_first](const SuggestQuery& q) -> CandidateStream {
    ++ctx->Stats().parking_calls;
    const PickPlaceWorld& world = Pp(q.world);
    const auto model = ObjectFor(world, object);
    if (!model || !world.model().table) return hpn::StreamOf({});
    PlannerOf(world, *ctx);  // the reachability test needs it; its construction is counted apart
    std::optional<Eigen::Isometry3d> first;
    if (put_back_first) first = world.robot().X_base_picked_from;
    const std::vector<Zone> avoid = ProtectedZones(q.goal, world, ctx->params);
    std::string avoided;
    for (const Zone& z : avoid) avoided += (avoided.empty() ? "" : ", ") + z.name();
    auto generator =
        std::make_shared<ParkingSpaceGenerator>(world, *model, avoid, ctx->params.parking, first);
    // Parked on the way somewhere (the goal's ClearX(R, {X})): only where X can be picked up again
    // in a grasp that fits R. GraspFits depends on the grasp relative to the object only, so it
    // is remembered by that.
    const std::vector<worldmodel::Region> destinations = Destinations(world, q.goal, object);
    if (!destinations.empty()) {
      const motion::PickPlacePlanner& planner = PlannerOf(world, *ctx);
      auto known = std::make_shared<std::map<std::string, bool>>();
      generator->RequireFittingGrasp(
          [ctx, &world, &planner, destinations, known](const worldmodel::ObjectModel& moved,
                                                       const motion::Grasp& g) {
            const Eigen::Matrix4d X = g.X_tool_object.matrix();
            std::string key;
            for (int i = 0; i < 12; ++i) {
              key += std::to_string(std::lround(X(i % 3, i / 3) * 1e4)) + ",";
            }
            const auto it = known->find(key);
            if (it != known->end()) return it->second;
            const bool fits = FitsEvery(*ctx, world, planner, moved, g, destinations);
            (*known)[key] = fits;
            return fits;
          });
    }
    const std::string what = "park " + object + " (revision " + std::to_string(world.revision()) +
                             ", avoiding " + avoided + ")";
    return [ctx, generator, what]() -> std::optional<Candidate> {
      const double t0 = CpuNow();
      const int before = generator->examined();
      const ParkingSpaceGenerator::Rejections r0 = generator->rejected();
      std::optional<worldmodel::Region> spot = generator->Next();
      DomainStats& stats = ctx->Stats();
      stats.parking_cpu_s += CpuNow() - t0;
      stats.parking_spots_examined += generator->examined() - before;
      const ParkingSpaceGenerator::Rejections& r1 = generator->rejected();
      stats.parking_rejected.off_table += r1.off_table - r0.off_table;
      stats.parking_rejected.occupied += r1.occupied - r0.occupied;
      stats.parking_rejected.no_headroom += r1.no_headroom - r0.no_headroom;
      stats.parking_rejected.in_avoided_zone += r1.in_avoided_zone - r0.in_avoided_zone;
      stats.parking_rejected.unreachable += r1.unreachable - r0.unreachable;
      stats.parking_rejected.no_fitting_grasp += r1.no_fitting_grasp - r0.no_fitting_grasp;
      stats.parking_rejected.out_of_sight += r1.out_of_sight - r0.out_of_sight;
      std::string line = what + ": " + (spot ? spot->name : std::string("none")) + " after " +
                         std::to_string(generator->examined()) + " spots";
      if (!spot) {
        // Why: the generator's rejections over all its spots.
        const std::pair<const char*, int> why[] = {
            {"off the table", r1.off_table},          {"occupied", r1.occupied},
            {"no headroom", r1.no_headroom},          {"in an avoided zone", r1.in_avoided_zone},
            {"out of sight", r1.out_of_sight},        {"unreachable", r1.unreachable},
            {"no fitting grasp", r1.no_fitting_grasp}};
        std::string reasons;
        for (const auto& [name, n] : why) {
          if (n > 0) reasons += (reasons.empty() ? "" : ", ") + std::to_string(n) + " " + name;
        }
        if (!reasons.empty()) line += " (" + reasons + ")";
      }
      stats.log.push_back(line);
      if (!spot) return std::nullopt;
      ++stats.parking_spots_offered;
      const std::string label = spot->name;
      return Candidate{label, 0.0, std::move(*spot)};
    };
  };
  return s;
}

Suggestor RegraspSpotSuggestor(const std::shared_ptr<Context>& ctx, std::string object) {
  Suggestor s = ParkingSuggestor(ctx, object, false, 1);
  s.suggest = [ctx, object, parking = s.suggest](const SuggestQuery& q) -> CandidateStream {
    const auto model = ObjectFor(Pp(q.world), object);
    CandidateStream spots = parking(q);
    if (!model) return spots;
    const Eigen::Vector3d here = model->box.center();
    return [spots, here]() -> std::optional<Candidate> {
      for (;;) {
        std::optional<Candidate> c = spots();
        if (!c) return c;
        const auto& spot = std::any_cast<const worldmodel::Region&>(c->value);
        if (!spot.box.Contains(here, 0.03)) return c;
      }
    };
  };
  return s;
}

}  // namespace pickplace::planning::pickplace::internal
