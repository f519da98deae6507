#include "planning/motion/collision_checker.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "planning/motion/collision_checker_impl.h"

// The queries: the state's spheres placed and tested against the world's layers and the body, the
// held object likewise, and the public interface.

namespace pickplace::planning::motion {
namespace {

worldmodel::OrientedBox CubeAt(const Eigen::Vector3i& cell, double cell_m) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = CellCentre(cell, cell_m);
  return worldmodel::OrientedBox(X, Eigen::Vector3d::Constant(0.5 * cell_m));
}

/// Exact overlap of a shape and a lattice cube (touching counts), with cheap rejections first.
bool ShapeTouchesCell(const Shape& s, const Eigen::Vector3i& cell, double cell_m) {
  const double sd = worldmodel::SignedDistance(s, CellCentre(cell, cell_m));
  if (sd > 0.5 * std::sqrt(3.0) * cell_m + 1e-7) return false;
  if (sd <= 0) return true;
  return worldmodel::Overlaps(Shape(CubeAt(cell, cell_m)), s);
}

}  // namespace

template <typename Sink>
bool CollisionChecker::Impl::SphereWorld(const Eigen::Vector3d& p, double r, const Rules& rules,
                                         Sink&& sink) const {
  Where w;
  const bool in_grid = Locate(p, &w);
  if (in_grid) {
    if (FreeSq(coarse[w.coarse], r, w.e2)) return false;
    // A certain contact from the coarse upper bound, when only the answer (not the part) is
    // asked for: the sink is then a plain "stop" that ignores the hit's content.
    if (kAnswerOnly<Sink> && rules.complete) {
      const std::uint8_t h = coarse_hi[w.coarse];
      const double t = r - (h + 1) * kQuantumM - 2e-7;
      if (h < kSaturated && t >= 0 && t * t >= w.e2) {
        return sink(CollisionHit{CollisionLayer::kKnownObjects, ""});
      }
    }
  }
  if (!in_grid && FarClear(p, r)) return false;
  return SphereWorldFine(p, r, rules, in_grid ? &w : nullptr, sink);
}

template <typename Sink>
bool CollisionChecker::Impl::SphereWorldFine(const Eigen::Vector3d& p, double r, const Rules& rules,
                                             const Where* w, Sink&& sink) const {
  const auto* q = w ? &grid[w->fine] : nullptr;
  if (q && FreeSq(Combined(*q, rules), r, w->e2)) return false;
  const double e = w ? std::sqrt(w->e2) : 0.0;
  // Layer 1: the objects whose channel does not prove the sphere clear.
  const bool fixed = !q || !Free((*q)[kFixed], r, e);
  const bool movable = !q || !Free((*q)[kMovable], r, e);
  if (fixed || movable) {
    const double rr = r + kEpsM;
    for (std::size_t i = 0; i < known.size(); ++i) {
      const Known& k = known[i];
      if (!(k.movable ? movable : fixed) || rules.ignored.Test(i)) continue;
      if (k.distance(p) <= rr && sink(CollisionHit{CollisionLayer::kKnownObjects, k.id})) {
        return true;
      }
    }
  }
  // Layers 2 and 3.
  if (rules.stereo && (!q || !Free((*q)[kStereo], r, e))) {
    const bool hit = (q && rules.band_surfaces.empty() && CertainHit((*q)[kStereo], r, e)) ||
                     StereoExact(p, r, rules);
    if (hit && sink(CollisionHit{CollisionLayer::kStereoPoints, ""})) return true;
  }
  if (rules.laser && (!q || !Free((*q)[kLaser], r, e))) {
    const bool hit = (q && laser_factor > 0 && rules.band_surfaces.empty() &&
                      CertainHit((*q)[kLaser], r, e, laser_slack_q)) ||
                     LaserExact(p, r, rules);
    if (hit && sink(CollisionHit{CollisionLayer::kLaserPoints, ""})) return true;
  }
  return false;
}

template <typename Sink>
bool CollisionChecker::Impl::HeldWorld(const Shape& shape, const Rules& rules, Sink&& sink) const {
  const Eigen::Vector3d centre = worldmodel::PoseOf(shape).translation();
  const double R = BoundingRadius(shape);
  double e2 = 0.0;
  const auto* q = Lookup(centre, &e2);
  if (q && FreeSq(Combined(*q, rules), R, e2)) return false;
  if (!q && FarClear(centre, R)) return false;
  const double e = std::sqrt(e2);
  for (std::size_t i = 0; i < known.size(); ++i) {
    const Known& k = known[i];
    if (rules.ignored.Test(i) || k.distance(centre) > R + 1e-7) continue;
    if (worldmodel::Overlaps(shape, k.shape) &&
        sink(CollisionHit{CollisionLayer::kKnownObjects, k.id})) {
      return true;
    }
  }
  Eigen::Vector3d lo, hi;
  internal::ShapeBounds(shape, &lo, &hi);
  lo.array() -= 1e-7;
  hi.array() += 1e-7;
  if (rules.stereo && (!q || !Free((*q)[kStereo], R, e))) {
    const Eigen::Vector3i a = CellOf(lo, cell_m), b = CellOf(hi, cell_m);
    const auto test = [&](const Eigen::Vector3i& c) {
      return ShapeTouchesCell(shape, c, cell_m) && !NearSupport(rules, CellCentre(c, cell_m));
    };
    const bool hit = stereo_bits.box().ContainsRange(a, b) ? stereo_bits.AnyInRange(a, b, test)
                                                           : stereo_sparse.AnyInRange(a, b, test);
    if (hit && sink(CollisionHit{CollisionLayer::kStereoPoints, ""})) return true;
  }
  if (rules.laser && (!q || !Free((*q)[kLaser], R, e))) {
    const double laser_m = laser_sparse.cell_m;
    const Eigen::Vector3i a = CellOf(lo, cell_m), b = CellOf(hi, cell_m);
    bool hit;
    if (laser_factor > 0 && laser_bits.box().ContainsRange(a, b)) {
      const int f = laser_factor;
      hit = laser_bits.AnyInRange(a, b, [&](const Eigen::Vector3i& c) {
        // A laser cube is the union of its sub-cubes: touching one is touching it.
        const Eigen::Vector3i parent(FloorDiv(c.x(), f), FloorDiv(c.y(), f), FloorDiv(c.z(), f));
        return ShapeTouchesCell(shape, c, cell_m) &&
               !NearSupport(rules, CellCentre(parent, laser_m));
      });
    } else {
      hit = laser_sparse.AnyInRange(CellOf(lo, laser_m), CellOf(hi, laser_m),
                                    [&](const Eigen::Vector3i& c) {
                                      return ShapeTouchesCell(shape, c, laser_m) &&
                                             !NearSupport(rules, CellCentre(c, laser_m));
                                    });
    }
    if (hit && sink(CollisionHit{CollisionLayer::kLaserPoints, ""})) return true;
  }
  return false;
}

template <typename Visit>
bool CollisionChecker::Impl::ForEachSphere(const RobotState& state, bool prune, const Rules& arm,
                                           bool check_self,
                                           const std::vector<worldmodel::OrientedBox>* slow_body,
                                           Visit&& visit) const {
  // visit(centre, radius, link, world, self) returns true to stop; `world` / `self` say which
  // tests the sphere still needs (its group's bounding sphere may have proven it clear).
  if (!fast_spheres) {
    worldmodel::RobotCollisionParams p = params.robot;
    p.gripper_opening_m = state.gripper_opening_m;
    for (const auto& s : worldmodel::RightArmSpheres(state.torso_m, state.q, p)) {
      if (visit(s.centre, s.radius_m, s.link, true, check_self)) return true;
    }
    return false;
  }
  LinkFrames frames;
  if (fast_fk) {
    FastArmFrames(pan_at_zero_torso, state.torso_m, state.q, &frames);
  } else {
    const auto poses = worldmodel::RightArmForwardKinematics(state.torso_m, state.q);
    for (int i = 0; i < worldmodel::kArmLinkCount; ++i) {
      frames.R[i] = poses.X_base_link[i].linear();
      frames.p[i] = poses.X_base_link[i].translation();
    }
  }
  std::vector<Eigen::Vector3d> finger_storage;
  const std::vector<Eigen::Vector3d>* fingers = nullptr;
  if (state.gripper_opening_m != template_opening) {
    fingers = FingerLocals(state.gripper_opening_m, &finger_storage);
  }
  const double t = state.torso_m;
  for (const auto& g : groups) {
    const Eigen::Matrix3d& R = frames.R[g.frame];
    const Eigen::Vector3d& o = frames.p[g.frame];
    bool world = true, self = check_self;
    // The group's bounding sphere (it bounds the fingers at the template opening only).
    if (prune && (!fingers || g.frame != worldmodel::kWristRollLink) && g.end - g.begin > 1) {
      const Eigen::Vector3d c = R * g.centre + o;
      world = !ProvesClear(c, g.radius, arm);
      self = self && SphereSelf(c, g.radius, t, slow_body);
      if (!world && !self) continue;
    }
    std::size_t finger_index = 0;
    for (std::size_t k = g.begin; k < g.end; ++k) {
      const TemplateSphere& s = spheres[k];
      const Eigen::Vector3d* local = &s.local;
      if (s.link == worldmodel::kGripperFingerLink && fingers) {
        if (finger_index >= fingers->size()) break;
        local = &(*fingers)[finger_index++];
      }
      if (visit(R * *local + o, s.radius, s.link, world, self)) return true;
    }
  }
  return false;
}

// ---------------------------------------------------------------------------------------------
// Public interface.

CollisionChecker::CollisionChecker(const worldmodel::CollisionMap& map,
                                   CollisionCheckerParams params)
    : params_(params) {
  if (!(params_.torso_min_m <= params_.torso_max_m) || !std::isfinite(params_.torso_min_m) ||
      !std::isfinite(params_.torso_max_m) || !(params_.grid_margin_m >= 0) ||
      !std::isfinite(params_.grid_margin_m)) {
    throw std::invalid_argument(
        "CollisionChecker: torso_min_m <= torso_max_m (finite) and grid_margin_m >= 0 expected");
  }
  const auto t0 = std::chrono::steady_clock::now();
  impl_ = std::make_unique<Impl>();
  impl_->params = params_;
  impl_->BuildRobot();
  impl_->BuildWorld(map);
  auto& s = impl_->stats;
  s.cell_m = impl_->cell_m;
  s.grid_min_base = impl_->grid_box.lo.cast<double>() * impl_->cell_m;
  s.grid_max_base = (impl_->grid_box.lo + impl_->grid_box.size).cast<double>() * impl_->cell_m;
  s.grid_cells = impl_->grid_box.Count();
  s.bytes = impl_->grid.size() * kChannels + impl_->coarse.size() + impl_->coarse_hi.size() +
            (impl_->stereo_bits.box().Count() + impl_->laser_bits.box().Count()) / 8 +
            (impl_->stereo_sparse.cells.size() + impl_->laser_sparse.cells.size()) * 40;
  s.fast_kinematics = impl_->fast_fk;
  s.fast_spheres = impl_->fast_spheres;
  s.fast_body = impl_->fast_body;
  s.build_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

CollisionChecker::~CollisionChecker() = default;
CollisionChecker::CollisionChecker(CollisionChecker&&) noexcept = default;
CollisionChecker& CollisionChecker::operator=(CollisionChecker&&) noexcept = default;

CollisionCheckerStats CollisionChecker::stats() const { return impl_->stats; }

namespace {

void CheckState(const RobotState& state) {
  bool finite = std::isfinite(state.torso_m) && std::isfinite(state.gripper_opening_m);
  for (const double v : state.q) finite = finite && std::isfinite(v);
  if (!finite) {
    throw std::invalid_argument(
        "CollisionChecker: torso, joint values and gripper opening must be finite");
  }
}

void CheckSphereArgs(const Eigen::Vector3d& c, double r) {
  if (!c.allFinite() || !(r >= 0) || !std::isfinite(r)) {
    throw std::invalid_argument("CollisionChecker: a sphere needs a finite centre and radius >= 0");
  }
}

}  // namespace

bool CollisionChecker::InCollision(const RobotState& state, const CollisionQuery& query) const {
  CheckState(state);
  const Impl& m = *impl_;
  const std::string* held_id = state.held ? &state.held->id : nullptr;
  const Rules arm = m.ResolveRules(query.arm, held_id);
  std::vector<worldmodel::OrientedBox> slow_body_storage;
  const std::vector<worldmodel::OrientedBox>* slow_body = nullptr;
  if (query.check_self && !m.fast_body) {
    slow_body_storage = worldmodel::RobotBodyBoxes(state.torso_m, params_.robot);
    slow_body = &slow_body_storage;
  }
  const StopAtFirst stop;
  if (m.ForEachSphere(state, true, arm, query.check_self, slow_body,
                      [&](const Eigen::Vector3d& c, double r, int, bool world, bool self) {
                        return (world && m.SphereWorld(c, r, arm, stop)) ||
                               (self && m.SphereSelf(c, r, state.torso_m, slow_body));
                      })) {
    return true;
  }
  if (state.held) {
    const auto X_base_tool = m.ToolPose(state);
    const Shape shape = worldmodel::TransformShape(state.held->shape_tool, X_base_tool);
    const Rules held = m.ResolveRules(query.held, held_id);
    if (m.HeldWorld(shape, held, stop)) return true;
    if (query.check_self && m.HeldSelf(shape, state.torso_m, slow_body)) return true;
  }
  return false;
}

std::vector<CollisionContact> CollisionChecker::Contacts(const RobotState& state,
                                                         const CollisionQuery& query) const {
  CheckState(state);
  const Impl& m = *impl_;
  const std::string* held_id = state.held ? &state.held->id : nullptr;
  const Rules arm = m.ResolveRules(query.arm, held_id);
  std::vector<worldmodel::OrientedBox> slow_body_storage;
  const std::vector<worldmodel::OrientedBox>* slow_body = nullptr;
  if (query.check_self && !m.fast_body) {
    slow_body_storage = worldmodel::RobotBodyBoxes(state.torso_m, params_.robot);
    slow_body = &slow_body_storage;
  }
  std::vector<CollisionContact> out;
  const auto add = [&](CollisionContact c) {
    for (const auto& o : out) {
      if (o.part == c.part && o.link == c.link && o.self == c.self && o.hit.layer == c.hit.layer &&
          o.hit.object_id == c.hit.object_id) {
        return;
      }
    }
    out.push_back(std::move(c));
  };
  m.ForEachSphere(state, false, arm, query.check_self, slow_body,
                  [&](const Eigen::Vector3d& c, double r, int link, bool, bool) {
                    m.SphereWorld(c, r, arm, [&](const CollisionHit& h) {
                      add({CollisionContact::Part::kArm, link, false, h});
                      return false;
                    });
                    if (query.check_self && m.SphereSelf(c, r, state.torso_m, slow_body)) {
                      add({CollisionContact::Part::kArm, link, true,
                           CollisionHit{CollisionLayer::kKnownObjects, kRobotBodyId}});
                    }
                    return false;
                  });
  if (state.held) {
    const auto X_base_tool = m.ToolPose(state);
    const Shape shape = worldmodel::TransformShape(state.held->shape_tool, X_base_tool);
    const Rules held = m.ResolveRules(query.held, held_id);
    m.HeldWorld(shape, held, [&](const CollisionHit& h) {
      add({CollisionContact::Part::kHeldObject, -1, false, h});
      return false;
    });
    if (query.check_self && m.HeldSelf(shape, state.torso_m, slow_body)) {
      add({CollisionContact::Part::kHeldObject, -1, true,
           CollisionHit{CollisionLayer::kKnownObjects, kRobotBodyId}});
    }
  }
  return out;
}

bool CollisionChecker::SpheresInCollision(const std::vector<worldmodel::RobotSphere>& spheres,
                                          const CollisionExceptions& except) const {
  for (const auto& s : spheres) CheckSphereArgs(s.centre, s.radius_m);
  const Rules rules = impl_->ResolveRules(except, nullptr);
  for (const auto& s : spheres) {
    if (impl_->SphereWorld(s.centre, s.radius_m, rules, StopAtFirst{})) {
      return true;
    }
  }
  return false;
}

std::vector<CollisionHit> CollisionChecker::SphereContacts(
    const Eigen::Vector3d& centre, double radius_m, const CollisionExceptions& except) const {
  CheckSphereArgs(centre, radius_m);
  const Rules rules = impl_->ResolveRules(except, nullptr);
  std::vector<CollisionHit> out;
  impl_->SphereWorld(centre, radius_m, rules, [&](const CollisionHit& h) {
    for (const auto& o : out) {
      if (o.layer == h.layer && o.object_id == h.object_id) return false;
    }
    out.push_back(h);
    return false;
  });
  return out;
}

}  // namespace pickplace::planning::motion
