#include "planning/motion/arm_planner.h"

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/est/BiEST.h>
#include <ompl/geometric/planners/est/EST.h>
#include <ompl/geometric/planners/kpiece/BKPIECE1.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/kpiece/LBKPIECE1.h>
#include <ompl/geometric/planners/pdst/PDST.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/rrt/BiTRRT.h>
#include <ompl/geometric/planners/rrt/LazyRRT.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/geometric/planners/sbl/SBL.h>
#include <ompl/geometric/planners/stride/STRIDE.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "planning/motion/path_contact.h"
#include "worldmodel/robot/pr2_model.h"
#include "worldmodel/shape.h"

namespace pickplace::planning::motion {
namespace ob = ompl::base;
namespace og = ompl::geometric;
namespace {

// Mixes `value` into the running seed `h` (a hash-combine step, then splitmix64's finaliser), so
// that nearby joint values give unrelated seeds.
std::uint64_t Mix(std::uint64_t h, std::uint64_t value) {
  std::uint64_t z = h ^ (value + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2));
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::uint64_t Bits(double v) {
  std::uint64_t b = 0;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

// OMPL's random number generators (one per sampler, planner and simplifier) take their seeds, in
// order of construction, from one process-wide sequence; a move then depended on every move
// planned before it in the process. These give each generator a seed of its own, made from the
// caller's seed and the query.
std::uint32_t LocalSeed(std::uint64_t query_seed, std::uint64_t stream) {
  const auto s = static_cast<std::uint32_t>(Mix(query_seed, stream));
  return s == 0 ? 1u : s;
}

class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint32_t seed)
      : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

// A planner whose own generator (goal bias, and the like) is seeded; `P` keeps it as `rng_`.
template <class P>
class Seeded : public P {
 public:
  Seeded(const ob::SpaceInformationPtr& si, std::uint32_t seed) : P(si) {
    this->rng_.setLocalSeed(seed);
  }
};

class SeededSimplifier : public og::PathSimplifier {
 public:
  SeededSimplifier(const ob::SpaceInformationPtr& si, std::uint32_t seed) : og::PathSimplifier(si) {
    rng_.setLocalSeed(seed);
  }
};

// Makes a planner; the seed is for its own generator, where it keeps one we can reach.
using Factory = std::function<ob::PlannerPtr(const ob::SpaceInformationPtr&, std::uint32_t)>;

template <class P>
Factory Plain() {
  return [](const ob::SpaceInformationPtr& si, std::uint32_t) { return std::make_shared<P>(si); };
}

template <class P>
Factory WithSeed() {
  return [](const ob::SpaceInformationPtr& si, std::uint32_t seed) {
    return std::make_shared<Seeded<P>>(si, seed);
  };
}

const std::map<std::string, Factory>& Planners() {
  static const std::map<std::string, Factory> kPlanners = {
      {"RRTConnect", WithSeed<og::RRTConnect>()}, {"RRT", WithSeed<og::RRT>()},
      {"RRTstar", WithSeed<og::RRTstar>()},       {"BiTRRT", Plain<og::BiTRRT>()},
      {"LazyRRT", WithSeed<og::LazyRRT>()},       {"PRM", WithSeed<og::PRM>()},
      {"KPIECE1", WithSeed<og::KPIECE1>()},       {"BKPIECE1", WithSeed<og::BKPIECE1>()},
      {"LBKPIECE1", WithSeed<og::LBKPIECE1>()},   {"EST", WithSeed<og::EST>()},
      {"BiEST", WithSeed<og::BiEST>()},           {"SBL", WithSeed<og::SBL>()},
      {"STRIDE", WithSeed<og::STRIDE>()},         {"PDST", WithSeed<og::PDST>()},
  };
  return kPlanners;
}

// OMPL keeps one process-wide seed; it takes effect only before the first random number.
void SeedOmplOnce(unsigned seed) {
  static std::once_flag once;
  std::call_once(once, [seed] {
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    ompl::RNG::setSeed(seed);
  });
}

worldmodel::ArmJoints ToJoints(const ob::State* s) {
  const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  worldmodel::ArmJoints q;
  for (int j = 0; j < 7; ++j) q[j] = v->values[j];
  return q;
}

bool StateValid(const CollisionChecker& checker, const RobotState& like,
                const worldmodel::ArmJoints& q, const CollisionQuery& query) {
  RobotState s = like;
  s.q = q;
  return !checker.InCollision(s, query);
}

// The first state along `path` (its first waypoint too when `include_start`) that collides.
std::optional<PathStep> FirstCollision(const CollisionChecker& checker, const RobotState& like,
                                       const ArmPath& path, const CollisionQuery& query,
                                       double resolution_m, double held_reach_m,
                                       bool include_start) {
  return FirstContactStep(
      path, {resolution_m, held_reach_m, include_start},
      [&](const worldmodel::ArmJoints& q) { return !StateValid(checker, like, q, query); });
}

bool SegmentValid(const CollisionChecker& checker, const RobotState& like,
                  const worldmodel::ArmJoints& a, const worldmodel::ArmJoints& b,
                  const CollisionQuery& query, double resolution_m, double held_reach_m,
                  double* last_valid_t = nullptr) {
  const auto hit = FirstCollision(checker, like, {a, b}, query, resolution_m, held_reach_m, false);
  if (!hit) return true;
  if (last_valid_t) *last_valid_t = static_cast<double>(hit->step - 1) / hit->steps;
  return false;
}

// OMPL's default motion validator steps by a fraction of the space's extent (0.111 rad here with
// the two roll joints' 2 pi ranges), which lets paths cut through thin obstacles; this one steps
// by the Cartesian displacement bound instead.
class DenseMotionValidator : public ob::MotionValidator {
 public:
  DenseMotionValidator(const ob::SpaceInformationPtr& si, const CollisionChecker& checker,
                       const RobotState& like, const CollisionQuery& query, double resolution_m,
                       double held_reach_m)
      : ob::MotionValidator(si),
        checker_(checker),
        like_(like),
        query_(query),
        resolution_m_(resolution_m),
        held_reach_m_(held_reach_m) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    if (!si_->isValid(s2)) {
      ++invalid_;
      return false;
    }
    const bool ok = SegmentValid(checker_, like_, ToJoints(s1), ToJoints(s2), query_, resolution_m_,
                                 held_reach_m_);
    ok ? ++valid_ : ++invalid_;
    return ok;
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    double t = 0.0;
    const bool ok = SegmentValid(checker_, like_, ToJoints(s1), ToJoints(s2), query_, resolution_m_,
                                 held_reach_m_, &t);
    if (!ok) {
      if (last_valid.first) si_->getStateSpace()->interpolate(s1, s2, t, last_valid.first);
      last_valid.second = t;
      ++invalid_;
    } else {
      ++valid_;
    }
    return ok;
  }

 private:
  const CollisionChecker& checker_;
  RobotState like_;
  CollisionQuery query_;
  double resolution_m_;
  double held_reach_m_;
};

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

std::vector<std::string> MovePlannerNames() {
  std::vector<std::string> names;
  for (const auto& [name, factory] : Planners()) names.push_back(name);
  return names;
}

double HeldReachM(const RobotState& state) {
  if (!state.held) return 0.0;
  const worldmodel::OrientedBox box = worldmodel::BoundingBox(state.held->shape_tool);
  double reach = 0.0;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d corner(c & 1 ? 1 : -1, c & 2 ? 1 : -1, c & 4 ? 1 : -1);
    reach = std::max(reach, (box.pose() * corner.cwiseProduct(box.half_extents())).norm());
  }
  return reach;
}

bool PathIsValid(const CollisionChecker& checker, const RobotState& like, const ArmPath& path,
                 const CollisionQuery& query, double resolution_m, int* first_bad) {
  if (first_bad) *first_bad = -1;
  if (path.empty()) return true;
  // Within the joints' limits (with the robot's own 1e-6 rad slack): a straight segment between
  // two such waypoints stays within them.
  const auto& limits = worldmodel::Pr2RightArmJoints();
  for (std::size_t i = 0; i < path.size(); ++i) {
    for (int j = 0; j < 7; ++j) {
      if (!worldmodel::WithinLimits(limits[j], path[i][j], 1e-6)) {
        if (first_bad) *first_bad = static_cast<int>(i == 0 ? 0 : i - 1);
        return false;
      }
    }
  }
  const double reach = HeldReachM(like);
  // The first waypoint, then every segment's steps: the failing segment, or 0 for the start.
  const auto hit = FirstCollision(checker, like, path, query, resolution_m, reach, true);
  if (!hit) return true;
  if (first_bad) *first_bad = static_cast<int>(hit->segment);
  return false;
}

MoveResult PlanMove(const CollisionChecker& checker, const RobotState& start,
                    const worldmodel::ArmJoints& goal, const CollisionQuery& query,
                    const MoveParams& params, const Deadline& deadline) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto planner_it = Planners().find(params.planner);
  if (planner_it == Planners().end()) {
    throw std::invalid_argument("move: unknown planner '" + params.planner + "'");
  }
  for (int j = 0; j < 7; ++j) {
    if (!std::isfinite(start.q[j]) || !std::isfinite(goal[j])) {
      throw std::invalid_argument("move: start and goal joints must be finite");
    }
  }
  if (!(params.check_resolution_m > 0)) {
    throw std::invalid_argument("move: check_resolution_m must be positive");
  }
  MoveResult result;
  const auto done = [&](MotionStatus status) {
    result.status = status;
    result.planning_time_s = Seconds(t0);
    return result;
  };
  if (!StateValid(checker, start, start.q, query)) return done(MotionStatus::kStartInCollision);
  if (!StateValid(checker, start, goal, query)) return done(MotionStatus::kGoalInCollision);
  const double reach = HeldReachM(start);
  // Already there, or a straight joint-space line works: no planner needed.
  if (SegmentValid(checker, start, start.q, goal, query, params.check_resolution_m, reach)) {
    result.path = {start.q, goal};
    result.attempts = 0;
    return done(MotionStatus::kSolved);
  }

  SeedOmplOnce(params.seed);
  std::uint64_t query_seed = Mix(0, params.seed);
  for (int j = 0; j < 7; ++j) query_seed = Mix(Mix(query_seed, Bits(start.q[j])), Bits(goal[j]));
  auto space = std::make_shared<ob::RealVectorStateSpace>(7);
  auto samplers = std::make_shared<std::uint64_t>(0);
  space->setStateSamplerAllocator([query_seed, samplers](const ob::StateSpace* s) {
    return std::make_shared<SeededSampler>(s, LocalSeed(query_seed, 1000 + (*samplers)++));
  });
  ob::RealVectorBounds bounds(7);
  const auto& joints = worldmodel::Pr2RightArmJoints();
  for (int j = 0; j < 7; ++j) {
    // Continuous joints get one turn around their current value range (-pi, pi]; the start and
    // goal must lie inside it.
    const double lo = joints[j].continuous ? -M_PI - 1e-9 : joints[j].lower;
    const double hi = joints[j].continuous ? M_PI + 1e-9 : joints[j].upper;
    bounds.setLow(j, std::min(lo, std::min(start.q[j], goal[j])));
    bounds.setHigh(j, std::max(hi, std::max(start.q[j], goal[j])));
  }
  space->setBounds(bounds);
  og::SimpleSetup setup(space);
  const ob::SpaceInformationPtr si = setup.getSpaceInformation();
  setup.setStateValidityChecker([&checker, &start, &query](const ob::State* s) {
    return StateValid(checker, start, ToJoints(s), query);
  });
  si->setMotionValidator(std::make_shared<DenseMotionValidator>(si, checker, start, query,
                                                                params.check_resolution_m, reach));
  ob::ScopedState<> s0(space), s1(space);
  for (int j = 0; j < 7; ++j) {
    s0[j] = start.q[j];
    s1[j] = goal[j];
  }
  setup.setStartAndGoalStates(s0, s1);

  for (int attempt = 1; attempt <= std::max(1, params.max_attempts); ++attempt) {
    if (deadline.Passed()) return done(MotionStatus::kTimedOut);
    result.attempts = attempt;
    ob::PlannerPtr planner = planner_it->second(si, LocalSeed(query_seed, 2 * attempt));
    if (params.range_rad > 0) {
      if (auto* rrtc = dynamic_cast<og::RRTConnect*>(planner.get()))
        rrtc->setRange(params.range_rad);
      if (auto* rrt = dynamic_cast<og::RRT*>(planner.get())) rrt->setRange(params.range_rad);
    }
    setup.setPlanner(planner);
    setup.clear();
    const ob::PlannerStatus status = setup.solve(ob::plannerOrTerminationCondition(
        ob::timedPlannerTerminationCondition(std::min(params.max_time_s, deadline.RemainingS())),
        ob::exactSolnPlannerTerminationCondition(setup.getProblemDefinition())));
    if (status != ob::PlannerStatus::EXACT_SOLUTION) {
      if (deadline.Passed()) return done(MotionStatus::kTimedOut);
      continue;
    }
    og::PathGeometric raw = setup.getSolutionPath();
    ArmPath unsimplified;
    for (std::size_t i = 0; i < raw.getStateCount(); ++i)
      unsimplified.push_back(ToJoints(raw.getState(i)));
    ArmPath path = unsimplified;
    if (params.simplify) {
      og::PathGeometric simplified = raw;
      SeededSimplifier simplifier(si, LocalSeed(query_seed, 2 * attempt + 1));
      const double budget = std::min(params.simplify_time_s, deadline.RemainingS());
      const auto ts = std::chrono::steady_clock::now();
      simplifier.reduceVertices(simplified);
      if (Seconds(ts) < budget) simplifier.shortcutPath(simplified);
      if (Seconds(ts) < budget) simplifier.smoothBSpline(simplified, 3);
      path.clear();
      for (std::size_t i = 0; i < simplified.getStateCount(); ++i) {
        path.push_back(ToJoints(simplified.getState(i)));
      }
    }
    // The returned path is re-validated at twice the density, independently of OMPL.
    const double recheck = 0.5 * params.check_resolution_m;
    if (PathIsValid(checker, start, path, query, recheck)) {
      result.path = std::move(path);
      return done(MotionStatus::kSolved);
    }
    ++result.simplified_rejected;
    if (PathIsValid(checker, start, unsimplified, query, recheck)) {
      result.path = std::move(unsimplified);
      return done(MotionStatus::kSolved);
    }
  }
  return done(deadline.Passed() ? MotionStatus::kTimedOut : MotionStatus::kNoPath);
}

}  // namespace pickplace::planning::motion
