#include "planning/pickplace/operators.h"

#include <algorithm>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "planning/pickplace/domain.h"
#include "planning/pickplace/suggestors.h"
#include "worldmodel/overlap.h"

namespace pickplace::planning::pickplace::internal {

using hpn::Fluent;
using hpn::Goal;
using hpn::LevelQuery;
using hpn::Operator;

namespace {

bool IsLookingAt(const Fluent& fluent) { return fluent.As<LookingAtFluent>() != nullptr; }

// In, KIn or Overlaps of `object` (over any zone).
bool IsPlaceOf(const Fluent& fluent, const std::string& object) {
  if (const auto* f = fluent.As<InFluent>()) return f->object() == object;
  if (const auto* f = fluent.As<KInFluent>()) return f->object() == object;
  if (const auto* f = fluent.As<OverlapsFluent>()) return f->object() == object;
  return false;
}

const OverlapsFluent* NegatedOverlaps(const Fluent& fluent) {
  const auto* negated = fluent.As<hpn::NotFluent>();
  return negated != nullptr ? negated->inner().As<OverlapsFluent>() : nullptr;
}

// True when X, put anywhere "in" region `region`, may overlap `zone`: the region grown by X's
// half size (a placement's centre lies in the region) against the zone's box or swept volume.
bool MayOverlap(const PickPlaceWorld& world, const std::string& object,
                const worldmodel::Region& region, const Zone& zone) {
  double grow = 0.1;
  if (const auto model = ObjectFor(world, object)) grow = model->box.half_extents().maxCoeff();
  worldmodel::Region grown{
      "probe", worldmodel::RegionKind::kOther,
      worldmodel::OrientedBox(region.box.pose(),
                              region.box.half_extents() + Eigen::Vector3d::Constant(grow))};
  if (!zone.is_motion()) return worldmodel::Overlaps(grown.box, zone.RegionIn(world).box);
  const MotionVolume& m = *zone.motion();
  // After the place the arm has left the motion's start and the object its old place: the
  // motion's free-space moves are stale and do not count for it (SweptObjects).
  for (std::size_t i = 0; i < m.motion.segments.size(); ++i) {
    if (m.motion.segments[i].name == "move") continue;
    if (!world.validity()
             .Overlaps(m.segment_states[i], m.motion.segments[i].path, {grown})
             .regions.empty()) {
      return true;
    }
  }
  return false;
}

// The fluents of `goal` a Place (or Ungrasp) of `object` into `region` may destroy, by name.
std::set<std::string> PlaceClobbers(const PickPlaceWorld& world, const std::string& object,
                                    const worldmodel::Region& region, const Goal& goal) {
  std::set<std::string> names;
  for (const Fluent& g : goal.fluents()) {
    const Zone* zone = ZoneOf(g);
    if (zone == nullptr || zone->name() == region.name) continue;
    if (IsPlaceOf(g, object)) {
      names.insert(g.Name());  // it moves
    } else if (const auto* overlaps = NegatedOverlaps(g)) {
      if (overlaps->object() == object && MayOverlap(world, object, region, *zone)) {
        names.insert(g.Name());
      }
    } else if (const auto* clear = g.As<ClearXFluent>()) {
      if (clear->exceptions().count(object) == 0 && MayOverlap(world, object, region, *zone)) {
        names.insert(g.Name());
      }
    }
  }
  return names;
}

// The rank of `object` in the placement order, or -1.
int Rank(const std::vector<std::string>& order, const std::string& object) {
  const auto it = std::find(order.begin(), order.end(), object);
  return it == order.end() ? -1 : static_cast<int>(it - order.begin());
}

bool IsGoalRegion(const PickPlaceWorld& world, const Zone& zone) {
  if (zone.is_motion() || zone.is_carried()) return false;
  const worldmodel::Region* region = world.FindRegion(zone.name());
  return region != nullptr && region->kind == worldmodel::RegionKind::kGoal;
}

// The goal order switch: Place(X, R) into a goal region, regressed from a goal that still asks
// for an object ranked after X to be in a goal region, would put that object first.
double OrderPenalty(const Context& ctx, const PickPlaceWorld& world, const std::string& object,
                    const Zone& region, const Goal& goal) {
  const auto& order = ctx.params.placement_order;
  const int rank = Rank(order, object);
  if (rank < 0 || !IsGoalRegion(world, region)) return 0.0;
  for (const Fluent& g : goal.fluents()) {
    const Zone* zone = nullptr;
    std::string other;
    if (const auto* in = g.As<InFluent>()) {
      zone = &in->region();
      other = in->object();
    } else if (const auto* kin = g.As<KInFluent>()) {
      zone = &kin->region();
      other = kin->object();
    }
    if (zone == nullptr || other == object || !IsGoalRegion(world, *zone)) continue;
    if (Rank(order, other) > rank) return ctx.params.order_penalty;
  }
  return 0.0;
}

std::shared_ptr<const MotionVolume> BoundPick(const LevelQuery& q, const std::string& object) {
  return PickMotionVolume(Pp(q.world), object,
                          q.bindings.Get<motion::ArmMotion>(kPickMotionSuggestor));
}

std::shared_ptr<const MotionVolume> BoundPlace(const LevelQuery& q) {
  return PlaceMotionVolume(Pp(q.world), q.bindings.Get<motion::ArmMotion>(kPlaceMotionSuggestor));
}

}  // namespace

hpn::OperatorSchema ScanSchema(const std::shared_ptr<Context>& ctx) {
  return {"Scan", [ctx](const Fluent& fluent, const Goal&, const hpn::World&) {
            std::vector<Operator> ops;
            if (fluent.As<ScannedTableFluent>() == nullptr) return ops;
            Operator op;
            op.name = "Scan";
            op.results = {fluent};
            op.cost = ctx->params.costs.scan;
            op.primitive = kScanPrimitive;
            ops.push_back(std::move(op));
            return ops;
          }};
}

hpn::OperatorSchema LookAtSchema(const std::shared_ptr<Context>& ctx) {
  return {"LookAt", [ctx](const Fluent& fluent, const Goal&, const hpn::World&) {
            std::vector<Operator> ops;
            const auto* looking = fluent.As<LookingAtFluent>();
            if (looking == nullptr) return ops;
            Operator op;
            op.name = "LookAt";
            op.args = {looking->object()};
            op.results = {fluent};
            op.cost = ctx->params.costs.look_at;
            op.primitive = kLookPrimitive;
            op.preconditions = [](const LevelQuery&) {
              return std::vector<Fluent>{ScannedTable()};
            };
            ops.push_back(std::move(op));
            return ops;
          }};
}

hpn::OperatorSchema ConfirmPositionSchema(const std::shared_ptr<Context>& ctx) {
  return {"ConfirmPosition", [ctx](const Fluent& fluent, const Goal&, const hpn::World&) {
            std::vector<Operator> ops;
            const auto* looked = fluent.As<LookedAtFluent>();
            if (looked == nullptr) return ops;
            Operator op;
            op.name = "ConfirmPosition";
            op.args = {looked->object()};
            op.results = {fluent};
            op.cost = ctx->params.costs.confirm_position;
            op.primitive = kLookPrimitive;
            op.preconditions = [](const LevelQuery&) {
              return std::vector<Fluent>{ScannedTable()};
            };
            ops.push_back(std::move(op));
            return ops;
          }};
}

hpn::OperatorSchema PlaceKSchema(const std::shared_ptr<Context>& ctx) {
  return {"PlaceK", [ctx](const Fluent& fluent, const Goal&, const hpn::World&) {
            std::vector<Operator> ops;
            const auto* kin = fluent.As<KInFluent>();
            if (kin == nullptr) return ops;
            Operator op;
            op.name = "PlaceK";
            op.args = {kin->object(), kin->region().name()};
            op.results = {fluent};
            op.cost = ctx->params.costs.place_k;
            const Fluent in = kin->in();
            const Fluent looked = LookedAt(kin->object());
            op.preconditions = [in, looked](const LevelQuery&) {
              return std::vector<Fluent>{in, looked};
            };
            ops.push_back(std::move(op));
            return ops;
          }};
}

hpn::OperatorSchema PlaceSchema(const std::shared_ptr<Context>& ctx) {
  return {"Place", [ctx](const Fluent& fluent, const Goal& goal, const hpn::World& w) {
            std::vector<Operator> ops;
            const auto* in = fluent.As<InFluent>();
            if (in == nullptr) return ops;
            const PickPlaceWorld& world = Pp(w);
            const std::string x = in->object();
            const Zone r = in->region();
            const worldmodel::Region& region = r.RegionIn(world);
            Operator op;
            op.name = "Place";
            op.args = {x, r.name()};
            op.results = {fluent};
            op.max_level = 4;
            op.cost = ctx->params.costs.place + OrderPenalty(*ctx, world, x, r, goal);
            op.side_effects = {Holding(kNothing), hpn::Not(LookedAt(x))};
            const std::set<std::string> clobbered = PlaceClobbers(world, x, region, goal);
            op.clobbers = [clobbered](const Fluent& f) {
              return IsLookingAt(f) || clobbered.count(f.Name()) > 0;
            };
            op.primitive = kPlacePrimitive;
            op.suggestors = {PlaceMotionSuggestor(ctx, x, r, 3)};
            // Into a goal region: held in a grasp it can be set down there from.
            const Fluent holding = ctx->params.regrasp_for_place && IsGoalRegion(world, r)
                                       ? HoldingFor(x, r, ctx->place_check)
                                       : Holding(x);
            op.preconditions = [x, r, holding](const LevelQuery& q) {
              std::vector<Fluent> pre = {ScannedTable()};
              if (q.level >= 1) pre.push_back(ClearX(r, {x}));
              if (q.level >= 2) pre.push_back(holding);
              if (q.level >= 3) pre.push_back(ClearX(Zone::Swept(BoundPlace(q)), {x}));
              // Level 4 (ours, like Pick's C4): the motion suggested again in the now, from where
              // the arm is after whatever level 3 put before the place.
              if (q.level >= 4) pre.push_back(ArmAtStartOf(BoundPlace(q)));
              return pre;
            };
            ops.push_back(std::move(op));
            return ops;
          }};
}

hpn::OperatorSchema PickSchema(const std::shared_ptr<Context>& ctx) {
  return {
      "Pick", [ctx](const Fluent& fluent, const Goal&, const hpn::World& w) {
        std::vector<Operator> ops;
        // Holding(X), or HoldingFor(X, R): the grasps that fit where X goes come first.
        std::string x;
        if (const auto* holding = fluent.As<HoldingFluent>()) {
          if (!holding->nothing()) x = holding->object();
        } else if (const auto* holding_for = fluent.As<HoldingForFluent>()) {
          x = holding_for->object();
        }
        if (x.empty() || !ObjectFor(Pp(w), x)) return ops;
        Operator op;
        op.name = "Pick";
        op.args = {x};
        op.results = {fluent};
        op.max_level = 4;
        op.cost = ctx->params.costs.pick;
        op.primitive = kPickPrimitive;
        op.suggestors = {GraspSuggestor(ctx, x), PickMotionSuggestor(ctx, x)};
        // Not cumulative (docs/architecture.md, "The planner and the domain"): the motion is
        // suggested while looking at X with an empty hand (C2); once it exists, looking is no
        // longer needed (C3, C4).
        const auto preconditions = [x](const LevelQuery& q) -> std::vector<Fluent> {
          switch (q.level) {
            case 0:
              return {ScannedTable()};
            case 1:
              return {ScannedTable(), Holding(kNothing)};
            case 2:
              return {ScannedTable(), Holding(kNothing), LookingAt(x)};
            case 3:
              return {ScannedTable(), ClearX(Zone::Swept(BoundPick(q, x)), {x})};
            default: {
              const auto motion = BoundPick(q, x);
              return {ScannedTable(), ClearX(Zone::Swept(motion), {x}), Holding(kNothing),
                      ArmAtStartOf(motion)};
            }
          }
        };
        op.preconditions = preconditions;
        // For a region, also by way of a spot where a grasp that fits it reaches X: X is set
        // down there first (its KIn), then picked (planning/README.md).
        const bool via = ctx->params.pick_via_parking && fluent.As<HoldingForFluent>();
        Operator regrasp;
        if (via) {
          regrasp = op;
          regrasp.args = {x, "regrasp"};
          // The pick and place it implies, so that the search opens its (costly) parking
          // suggestor only when no plan with the plain Pick is as cheap.
          regrasp.cost = op.cost + ctx->params.costs.pick + ctx->params.costs.place;
          regrasp.primitive_args = {x};
          regrasp.suggestors = {RegraspSpotSuggestor(ctx, x), GraspSuggestor(ctx, x),
                                PickMotionSuggestor(ctx, x)};
          const bool strict = ctx->params.strict_in;
          regrasp.preconditions = [x, strict,
                                   preconditions](const LevelQuery& q) -> std::vector<Fluent> {
            std::vector<Fluent> pre = preconditions(q);
            if (q.level >= 1) {
              pre.push_back(KIn(
                  x, Zone::Carried(q.bindings.Get<worldmodel::Region>(kParkingSuggestor)), strict));
            }
            return pre;
          };
        }
        ops.push_back(std::move(op));
        if (via) ops.push_back(std::move(regrasp));
        return ops;
      }};
}

hpn::OperatorSchema ClearSchema(const std::shared_ptr<Context>& ctx) {
  return {"Clear", [ctx](const Fluent& fluent, const Goal&, const hpn::World& w) {
            std::vector<Operator> ops;
            const auto* clear = fluent.As<ClearXFluent>();
            // Only when not already true.
            if (clear == nullptr || fluent.Holds(w)) return ops;
            const Zone zone = clear->zone();
            const std::set<std::string> exceptions = clear->exceptions();
            std::set<std::string> occluders;
            for (const std::string& id : ObjectsInZone(Pp(w), zone)) {
              if (exceptions.count(id) == 0) occluders.insert(id);
            }
            Operator op;
            op.name = "Clear";
            op.args = {zone.name(), SetText(exceptions)};
            op.results = {fluent};
            op.max_level = 1;
            op.cost = ctx->params.costs.clear;
            op.side_effects = {Holding(kNothing)};
            op.clobbers = [occluders](const Fluent& f) {
              if (IsLookingAt(f)) return true;
              for (const std::string& o : occluders) {
                if (IsPlaceOf(f, o)) return true;
              }
              return false;
            };
            op.preconditions = [zone, exceptions](const LevelQuery& q) {
              std::vector<Fluent> pre;
              if (q.level < 1) return pre;
              std::set<std::string> all = exceptions;
              for (const std::string& id : ObjectsInZone(Pp(q.world), zone)) {
                if (exceptions.count(id) > 0) continue;
                all.insert(id);
                pre.push_back(hpn::Not(Overlaps(id, zone)));
              }
              pre.push_back(ClearX(zone, all));
              return pre;
            };
            ops.push_back(std::move(op));
            return ops;
          }};
}

hpn::OperatorSchema RemoveSchema(const std::shared_ptr<Context>& ctx) {
  return {"Remove", [ctx](const Fluent& fluent, const Goal&, const hpn::World&) {
            std::vector<Operator> ops;
            const OverlapsFluent* overlaps = NegatedOverlaps(fluent);
            if (overlaps == nullptr) return ops;
            const std::string x = overlaps->object();
            const bool strict = ctx->params.strict_in;
            Operator op;
            op.name = "Remove";
            op.args = {x, overlaps->zone().name()};
            op.results = {fluent};
            op.max_level = 1;
            op.cost = ctx->params.costs.remove;
            // It picks X up and parks it: X's place changes, the hand ends empty, the view moves.
            op.clobbers = [x](const Fluent& f) {
              if (IsLookingAt(f) || IsPlaceOf(f, x)) return true;
              const auto* holding = f.As<HoldingFluent>();
              return holding != nullptr && !holding->nothing();
            };
            op.suggestors = {ParkingSuggestor(ctx, x, false, 1)};
            op.preconditions = [x, strict](const LevelQuery& q) -> std::vector<Fluent> {
              if (q.level < 1) return {};
              return {KIn(x, Zone::Carried(q.bindings.Get<worldmodel::Region>(kParkingSuggestor)),
                          strict)};
            };
            ops.push_back(std::move(op));
            return ops;
          }};
}

hpn::OperatorSchema UngraspSchema(const std::shared_ptr<Context>& ctx) {
  return {"Ungrasp", [ctx](const Fluent& fluent, const Goal&, const hpn::World& w) {
            std::vector<Operator> ops;
            const auto* holding = fluent.As<HoldingFluent>();
            const PickPlaceWorld& world = Pp(w);
            // Only while holding.
            if (holding == nullptr || !holding->nothing() || !world.robot().arm.held) return ops;
            const std::string held = world.robot().arm.held->id;
            Operator op;
            op.name = "Ungrasp";
            op.args = {held};
            op.results = {fluent};
            op.max_level = 1;
            op.cost = ctx->params.costs.ungrasp;
            op.side_effects = {hpn::Not(LookedAt(held))};
            // Its spot is clear of the zones the goal protects, so only the view is clobbered.
            op.clobbers = IsLookingAt;
            op.primitive = kPlacePrimitive;
            op.primitive_args = {held, kUngraspRegion};
            op.suggestors = {ParkingSuggestor(ctx, held, true, 1),
                             PlaceMotionSuggestor(ctx, held, std::nullopt, 1)};
            op.preconditions = [held](const LevelQuery& q) {
              std::vector<Fluent> pre = {ScannedTable()};
              if (q.level >= 1) {
                const auto motion = BoundPlace(q);
                pre.push_back(ClearX(Zone::Swept(motion), {held}));
                pre.push_back(Holding(held));
                pre.push_back(ArmAtStartOf(motion));
              }
              return pre;
            };
            ops.push_back(std::move(op));
            return ops;
          }};
}

}  // namespace pickplace::planning::pickplace::internal
