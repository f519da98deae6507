#include "planning/motion/trajectory_validity.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "planning/motion/arm_planner.h"
#include "planning/motion/path_contact.h"
#include "worldmodel/overlap.h"
#include "worldmodel/shape.h"

namespace pickplace::planning::motion {
namespace {

// FNV-1a over the bytes of the doubles and strings that define a query.
struct Hasher {
  std::uint64_t h = 1469598103934665603ull;
  void Bytes(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  }
  void Double(double d) { Bytes(&d, sizeof d); }
  void String(const std::string& s) {
    Bytes(s.data(), s.size());
    Double(static_cast<double>(s.size()));
  }
};

void AddOnce(std::vector<std::string>& v, const std::string& s) {
  if (std::find(v.begin(), v.end(), s) == v.end()) v.push_back(s);
}

}  // namespace

TrajectoryValidity::TrajectoryValidity(const worldmodel::CollisionMap& map,
                                       std::uint64_t world_revision,
                                       worldmodel::RobotCollisionParams robot, double resolution_m)
    : map_(map), revision_(world_revision), robot_(robot), resolution_m_(resolution_m) {
  if (!(resolution_m_ > 0))
    throw std::invalid_argument("trajectory validity: resolution must be positive");
}

void TrajectoryValidity::Reset(std::uint64_t world_revision) {
  revision_ = world_revision;
  cache_.clear();
}

const SweptOverlaps& TrajectoryValidity::Overlaps(const RobotState& like, const ArmPath& path,
                                                  const std::vector<worldmodel::Region>& regions) {
  Hasher key;
  key.Double(like.torso_m);
  key.Double(like.gripper_opening_m);
  for (const auto& q : path) {
    for (double v : q) key.Double(v);
  }
  if (like.held) {
    key.String(like.held->id);
    const Eigen::Isometry3d& X = worldmodel::PoseOf(like.held->shape_tool);
    for (int i = 0; i < 16; ++i) key.Double(X.matrix().data()[i]);
  }
  for (const auto& r : regions) {
    key.String(r.name);
    for (int i = 0; i < 16; ++i) key.Double(r.box.pose().matrix().data()[i]);
    for (int i = 0; i < 3; ++i) key.Double(r.box.half_extents()[i]);
  }
  const auto it = cache_.find(key.h);
  if (it != cache_.end()) {
    ++hits_;
    return it->second;
  }
  ++misses_;
  SweptOverlaps out;
  const auto& known = map_.known_objects();
  const double reach = HeldReachM(like);
  const auto sample = [&](const worldmodel::ArmJoints& q) {
    worldmodel::RobotCollisionParams rp = robot_;
    rp.gripper_opening_m = like.gripper_opening_m;
    const auto spheres = worldmodel::RightArmSpheres(like.torso_m, q, rp);
    std::optional<worldmodel::Shape> held;
    if (like.held) {
      held = worldmodel::TransformShape(like.held->shape_tool,
                                        worldmodel::RightArmToolPose(like.torso_m, q));
    }
    for (const auto& k : known) {
      if (like.held && k.id == like.held->id) continue;
      bool hit = false;
      for (const auto& s : spheres) {
        if (worldmodel::SignedDistance(k.shape, s.centre) <= s.radius_m) {
          hit = true;
          break;
        }
      }
      if (!hit && held) hit = worldmodel::Overlaps(*held, k.shape);
      if (hit) AddOnce(out.objects, k.id);
    }
    for (const auto& r : regions) {
      bool hit = false;
      for (const auto& s : spheres) {
        if (r.box.SignedDistance(s.centre) <= s.radius_m) {
          hit = true;
          break;
        }
      }
      if (!hit && held) hit = worldmodel::Overlaps(*held, worldmodel::Shape(r.box));
      if (hit) AddOnce(out.regions, r.name);
    }
  };
  WalkPath(path, {resolution_m_, reach, true}, [&](const PathStep& at) {
    sample(at.q);
    return true;
  });
  return cache_.emplace(key.h, std::move(out)).first->second;
}

}  // namespace pickplace::planning::motion
