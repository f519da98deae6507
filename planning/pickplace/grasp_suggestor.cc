#include "planning/pickplace/suggestors.h"

#include <algorithm>
#include <memory>
#include <vector>

#include "planning/motion/grasps.h"
#include "planning/motion/straight_line.h"
#include "planning/pickplace/domain.h"
#include "worldmodel/robot/pr2_arm.h"

namespace pickplace::planning::pickplace::internal {

using hpn::Candidate;
using hpn::CandidateStream;
using hpn::Fluent;
using hpn::Goal;
using hpn::Suggestor;
using hpn::SuggestQuery;

std::vector<worldmodel::Region> Destinations(const PickPlaceWorld& world, const Goal& goal,
                                             const std::string& object) {
  std::vector<worldmodel::Region> out;
  for (const Fluent& f : goal.fluents()) {
    const auto* clear = f.As<ClearXFluent>();
    if (clear == nullptr || clear->zone().is_motion() ||
        clear->exceptions() != std::set<std::string>{object}) {
      continue;
    }
    if (!clear->zone().is_carried() && world.FindRegion(clear->zone().name()) == nullptr) continue;
    out.push_back(clear->zone().RegionIn(world));
  }
  return out;
}

namespace {

// True when, held by `grasp`, the object can be set down at the first placement in `region` (in
// either orientation there): a
// collision-free configuration there (movable objects aside) and an approach of at least its
// minimum length, as PlanPlace will need (a steep grasp cannot be placed deep under a shelf).
bool GraspFits(const PickPlaceWorld& world, const motion::PickPlacePlanner& planner,
               const worldmodel::ObjectModel& object, const motion::Grasp& grasp,
               const worldmodel::Region& region) {
  const std::vector<Eigen::Isometry3d> targets = planner.SuggestPlacements(object, region);
  if (targets.empty()) return false;
  motion::RobotState at = world.robot().arm;
  at.held = motion::PickPlacePlanner::Held(object, grasp);
  at.gripper_opening_m = std::min(grasp.width_m, worldmodel::kGripperMaxOpening);
  motion::CollisionQuery query;
  for (const auto& o : world.model().objects) {
    if (o.movable) query.arm.ignore_objects.insert(o.id);
  }
  query.held.ignore_objects = query.arm.ignore_objects;
  query.held.support_surface = SupportUnder(world, region);
  query.held.ignore_stereo_points = true;
  // The first placement centre, in each orientation SuggestPlacements gives there (the object as
  // it stands, and squared with the region).
  for (const Eigen::Isometry3d& target : targets) {
    if ((target.translation() - targets.front().translation()).norm() > 1e-9) break;
    const Eigen::Isometry3d X_base_tool = target * grasp.X_tool_object.inverse();
    int tried = 0;
    for (const auto& q : planner.ik().Solve(at.torso_m, X_base_tool)) {
      at.q = q;
      if (planner.checker().InCollision(at, query)) continue;
      if (tried++ >= world.motion_params().max_ik_solutions) break;
      if (motion::PlanApproach(planner.ik(), planner.checker(), at, motion::ApproachDirection(),
                               query, world.motion_params().approach)
              .status == motion::MotionStatus::kSolved) {
        return true;
      }
    }
  }
  return false;
}

}  // namespace

bool FitsEvery(Context& ctx, const PickPlaceWorld& world, const motion::PickPlacePlanner& planner,
               const worldmodel::ObjectModel& object, const motion::Grasp& grasp,
               const std::vector<worldmodel::Region>& destinations) {
  const double t0 = CpuNow();
  bool fits = true;
  for (const auto& region : destinations) {
    fits = fits && GraspFits(world, planner, object, grasp, region);
  }
  ctx.Stats().grasp_fit_cpu_s += CpuNow() - t0;
  return fits;
}

Suggestor GraspSuggestor(const std::shared_ptr<Context>& ctx, std::string object) {
  Suggestor s;
  s.name = kGraspSuggestor;
  s.from_level = 3;
  s.depends_on_goal = true;  // grasps that fit where the goal puts the object come first
  s.suggest = [ctx, object](const SuggestQuery& q) -> CandidateStream {
    ++ctx->Stats().grasp_calls;
    const PickPlaceWorld& world = Pp(q.world);
    const auto model = ObjectFor(world, object);
    if (!model) return hpn::StreamOf({});
    auto grasps = std::make_shared<std::vector<motion::Grasp>>(
        motion::SuggestGrasps(*model, world.model(), world.motion_params().grasps));
    if (static_cast<int>(grasps->size()) > ctx->params.max_grasps) {
      grasps->resize(static_cast<std::size_t>(std::max(0, ctx->params.max_grasps)));
    }
    const std::vector<worldmodel::Region> destinations = Destinations(world, q.goal, object);
    if (destinations.empty()) {
      std::vector<Candidate> candidates;
      for (const auto& g : *grasps) candidates.push_back(Candidate{"grasp " + g.name, 0.0, g});
      return hpn::StreamOf(std::move(candidates));
    }
    // Lazily: the grasps that fit every destination, best first; then the others.
    const motion::PickPlacePlanner& planner = PlannerOf(world, *ctx);
    auto next = std::make_shared<std::size_t>(0);
    auto rest = std::make_shared<std::vector<std::size_t>>();
    auto rest_next = std::make_shared<std::size_t>(0);
    return [ctx, &world, &planner, model = *model, destinations, grasps, next, rest,
            rest_next]() -> std::optional<Candidate> {
      while (*next < grasps->size()) {
        const motion::Grasp& g = (*grasps)[(*next)++];
        if (FitsEvery(*ctx, world, planner, model, g, destinations)) {
          return Candidate{"grasp " + g.name, 0.0, g};
        }
        rest->push_back(*next - 1);
      }
      if (*rest_next < rest->size()) {
        const motion::Grasp& g = (*grasps)[(*rest)[(*rest_next)++]];
        return Candidate{"grasp " + g.name + " (unfit)", 0.0, g};
      }
      return std::nullopt;
    };
  };
  return s;
}

}  // namespace pickplace::planning::pickplace::internal
