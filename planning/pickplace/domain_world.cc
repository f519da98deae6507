#include "planning/pickplace/domain_world.h"

#include <stdexcept>
#include <utility>

namespace pickplace::planning::pickplace {

Knowledge AfterPrimitive(const Knowledge& before, const hpn::Primitive& primitive, bool success) {
  Knowledge after = before;
  const std::string object = primitive.args.empty() ? std::string() : primitive.args.front();
  if (primitive.name == kScanPrimitive) {
    if (success) after.scanned = true;
  } else if (primitive.name == kLookPrimitive) {
    if (primitive.args.empty()) {
      throw std::invalid_argument("AfterPrimitive: LookPrimitive needs the object it looks at");
    }
    if (success) {
      after.looked_at.insert(object);
      after.looking_at = object;
    }
  } else if (primitive.name == kPickPrimitive) {
    if (primitive.args.empty()) {
      throw std::invalid_argument("AfterPrimitive: PickPrimitive needs the object it picks");
    }
    // A failed pick may have pushed the object: its position is no longer known.
    if (!success) after.looked_at.erase(object);
  } else if (primitive.name == kPlacePrimitive) {
    if (primitive.args.empty()) {
      throw std::invalid_argument("AfterPrimitive: PlacePrimitive needs the object it places");
    }
    // Placed (or dropped trying): it settles somewhere not yet seen, and the arm has swept
    // through the view.
    after.looked_at.erase(object);
    after.looking_at.reset();
  } else {
    throw std::invalid_argument("AfterPrimitive: unknown primitive '" + primitive.name + "'");
  }
  return after;
}

namespace {

std::shared_ptr<const motion::PickPlaceParams> DefaultMotionParams() {
  static const auto defaults = std::make_shared<const motion::PickPlaceParams>();
  return defaults;
}

}  // namespace

PickPlaceWorld::PickPlaceWorld(worldmodel::WorldModel model,
                               std::vector<worldmodel::Region> regions, RobotKnowledge robot,
                               Knowledge knowledge, std::uint64_t revision,
                               std::shared_ptr<const motion::PickPlaceParams> motion_params)
    : model_(std::move(model)),
      regions_(std::move(regions)),
      robot_(std::move(robot)),
      knowledge_(std::move(knowledge)),
      revision_(revision),
      motion_params_(motion_params ? std::move(motion_params) : DefaultMotionParams()) {}

PickPlaceWorld::~PickPlaceWorld() = default;

const worldmodel::Region* PickPlaceWorld::FindRegion(const std::string& name) const {
  for (const auto& region : regions_) {
    if (region.name == name) return &region;
  }
  return nullptr;
}

const motion::PickPlacePlanner& PickPlaceWorld::planner() const {
  if (!planner_) planner_ = std::make_unique<motion::PickPlacePlanner>(model_, *motion_params_);
  return *planner_;
}

motion::TrajectoryValidity& PickPlaceWorld::validity() const {
  if (!validity_) {
    validity_ = std::make_unique<motion::TrajectoryValidity>(
        model_.collision_map, revision_, motion_params_->checker.robot,
        motion_params_->move.check_resolution_m);
  }
  return *validity_;
}

std::size_t PickPlaceWorld::swept_overlaps_computed() const {
  return validity_ ? validity_->cache_misses() : 0;
}

std::size_t PickPlaceWorld::swept_overlaps_cached() const {
  return validity_ ? validity_->cache_hits() : 0;
}

const std::any* PickPlaceWorld::FindSuggestion(const std::string& key) const {
  const auto it = suggestions_.find(key);
  return it == suggestions_.end() ? nullptr : &it->second;
}

void PickPlaceWorld::StoreSuggestion(const std::string& key, std::any value) const {
  suggestions_[key] = std::move(value);
}

std::string PickPlaceWorld::Describe() const {
  std::string text = "revision " + std::to_string(revision_) + ":";
  bool first = true;
  for (const auto& object : model_.objects) {
    if (!object.movable) continue;
    text += (first ? " " : ", ") + object.id;
    first = false;
  }
  if (first) text += " no movable objects";
  text += "; holding " + (robot_.arm.held ? robot_.arm.held->id : std::string("nothing"));
  return text;
}

}  // namespace pickplace::planning::pickplace
