#include "planning/pickplace/fluents.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "worldmodel/overlap.h"
#include "worldmodel/robot/pr2_arm.h"
#include "worldmodel/robot/pr2_model.h"
#include "worldmodel/shape.h"

namespace pickplace::planning::pickplace {
namespace {

// An object whose centre moved by no more than this still stands where it stood.
constexpr double kStillThereM = 0.01;

const PickPlaceWorld& Pp(const hpn::World& world) { return hpn::WorldAs<PickPlaceWorld>(world); }

// FNV-1a over a motion's waypoints and what it carries: a short, deterministic id.
std::string MotionHash(const motion::ArmMotion& m, const std::string& held) {
  std::uint64_t h = 1469598103934665603ull;
  const auto bytes = [&h](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  };
  for (const auto& segment : m.segments) {
    for (const auto& q : segment.path) bytes(q.data(), sizeof(double) * q.size());
  }
  bytes(held.data(), held.size());
  char text[16];
  std::snprintf(text, sizeof text, "%06llx", static_cast<unsigned long long>(h & 0xffffffull));
  return text;
}

std::shared_ptr<const MotionVolume> MakeVolume(const PickPlaceWorld& world,
                                               const std::string& object,
                                               const motion::ArmMotion& m, bool place,
                                               const std::optional<motion::HeldObject>& lifted) {
  if (m.status != motion::MotionStatus::kSolved || m.segments.empty() ||
      m.segments.front().path.empty()) {
    throw std::invalid_argument("MotionVolume: the motion for " + object + " is not solved");
  }
  auto volume = std::make_shared<MotionVolume>();
  volume->object = object;
  volume->place = place;
  volume->motion = m;
  volume->start = world.robot().arm;
  volume->start.q = m.segments.front().path.front();
  for (const auto& segment : m.segments) {
    motion::RobotState s = volume->start;
    if (segment.holding) {
      if (!place) {
        s.held = lifted;
        s.gripper_opening_m = std::min(m.grasp ? m.grasp->width_m : s.gripper_opening_m,
                                       worldmodel::kGripperMaxOpening);
      }
    } else {
      s.held.reset();
      // Approaching for a grasp and retreating from a place, the gripper is open.
      if (place || segment.name == "approach") s.gripper_opening_m = worldmodel::kGripperMaxOpening;
    }
    volume->segment_states.push_back(std::move(s));
  }
  // What the arm touches where it starts (only the first waypoint of the swept volume).
  const motion::SweptOverlaps& at_start =
      world.validity().Overlaps(volume->segment_states.front(), {volume->start.q}, {});
  for (const auto& id : at_start.objects) {
    const worldmodel::ObjectModel* o = world.model().FindObject(id);
    if (o == nullptr || !o->movable || id == object) continue;
    if (std::find(m.colliding_objects.begin(), m.colliding_objects.end(), id) !=
        m.colliding_objects.end()) {
      continue;
    }
    volume->released.insert(id);
  }
  // The movable objects its moves were planned through, and where they stood.
  if (!m.colliding_objects.empty()) {
    for (std::size_t i = 0; i < m.segments.size(); ++i) {
      if (m.segments[i].name != "move") continue;
      const motion::SweptOverlaps& o =
          world.validity().Overlaps(volume->segment_states[i], m.segments[i].path, {});
      for (const auto& id : o.objects) {
        const worldmodel::ObjectModel* obj = world.model().FindObject(id);
        if (obj == nullptr || !obj->movable || id == object) continue;
        volume->move_through.emplace(id, obj->box.center());
      }
    }
  }
  volume->id = std::string(place ? "PlaceMotion(" : "PickMotion(") + object + ")#" +
               MotionHash(m, volume->start.held ? volume->start.held->id : std::string());
  return volume;
}

// The known objects a motion's swept volume reaches, over its segments. Once the arm has left the
// motion's start, its free-space moves are stale (MotionVolume::move_through): they count only
// for the objects they were planned through, where those still stand; the straight lines at the
// object stay as they are.
std::vector<std::string> SweptObjects(const PickPlaceWorld& world, const MotionVolume& volume) {
  std::vector<std::string> out;
  motion::TrajectoryValidity& validity = world.validity();
  const bool at_start = ArmIsAtStart(world, volume);
  const auto still_through = [&](const std::string& id) {
    const auto it = volume.move_through.find(id);
    if (it == volume.move_through.end()) return false;
    const worldmodel::ObjectModel* o = world.model().FindObject(id);
    return o != nullptr && (o->box.center() - it->second).norm() <= kStillThereM;
  };
  for (std::size_t i = 0; i < volume.motion.segments.size(); ++i) {
    const bool stale = !at_start && volume.motion.segments[i].name == "move";
    if (stale && volume.move_through.empty()) continue;
    const motion::SweptOverlaps& o =
        validity.Overlaps(volume.segment_states[i], volume.motion.segments[i].path, {});
    for (const auto& id : o.objects) {
      if (stale && !still_through(id)) continue;
      if (std::find(out.begin(), out.end(), id) == out.end()) out.push_back(id);
    }
  }
  return out;
}

std::string HeldId(const PickPlaceWorld& world) {
  return world.robot().arm.held ? world.robot().arm.held->id : std::string();
}

std::string SetText(const std::set<std::string>& names) {
  std::string text = "{";
  for (const std::string& name : names) text += (text.size() > 1 ? ", " : "") + name;
  return text + "}";
}

bool SameZone(const Zone& a, const Zone& b) { return a.name() == b.name(); }

}  // namespace

std::shared_ptr<const MotionVolume> PickMotionVolume(const PickPlaceWorld& world,
                                                     const std::string& object,
                                                     const motion::ArmMotion& pick) {
  const worldmodel::ObjectModel* model = world.model().FindObject(object);
  if (model == nullptr) {
    throw std::invalid_argument("PickMotionVolume: no object '" + object + "' in the world model");
  }
  std::optional<motion::HeldObject> lifted;
  if (pick.grasp) lifted = motion::PickPlacePlanner::Held(*model, *pick.grasp);
  return MakeVolume(world, object, pick, false, lifted);
}

std::shared_ptr<const MotionVolume> PlaceMotionVolume(const PickPlaceWorld& world,
                                                      const motion::ArmMotion& place) {
  if (!world.robot().arm.held) {
    throw std::invalid_argument("PlaceMotionVolume: the robot holds nothing");
  }
  return MakeVolume(world, world.robot().arm.held->id, place, true, std::nullopt);
}

Zone Zone::Named(std::string name) {
  Zone zone;
  zone.name_ = std::move(name);
  return zone;
}

Zone Zone::Carried(worldmodel::Region region) {
  Zone zone;
  zone.name_ = region.name;
  zone.carried_ = std::make_shared<const worldmodel::Region>(std::move(region));
  return zone;
}

Zone Zone::Swept(std::shared_ptr<const MotionVolume> motion) {
  if (motion == nullptr) throw std::invalid_argument("Zone::Swept: null motion");
  Zone zone;
  zone.name_ = motion->id;
  zone.motion_ = std::move(motion);
  return zone;
}

const worldmodel::Region& Zone::RegionIn(const PickPlaceWorld& world) const {
  if (motion_) throw std::invalid_argument("Zone " + name_ + " is a motion, not a region");
  if (carried_) return *carried_;
  const worldmodel::Region* region = world.FindRegion(name_);
  if (region == nullptr) {
    throw std::invalid_argument("no region '" + name_ + "' in the world (" +
                                std::to_string(world.regions().size()) + " regions known)");
  }
  return *region;
}

std::optional<worldmodel::ObjectModel> HeldObjectModel(const PickPlaceWorld& world) {
  const motion::RobotState& arm = world.robot().arm;
  if (!arm.held) return std::nullopt;
  worldmodel::ObjectModel object;
  if (const worldmodel::ObjectModel* known = world.model().FindObject(arm.held->id))
    object = *known;
  object.id = arm.held->id;
  const worldmodel::Shape shape = worldmodel::TransformShape(
      arm.held->shape_tool, worldmodel::RightArmToolPose(arm.torso_m, arm.q));
  object.box = worldmodel::BoundingBox(shape);
  object.cylinder.reset();
  if (const auto* cylinder = std::get_if<worldmodel::Cylinder>(&shape)) object.cylinder = *cylinder;
  object.movable = true;
  if (object.support.empty()) object.support = "table";
  return object;
}

std::optional<worldmodel::ObjectModel> ObjectFor(const PickPlaceWorld& world,
                                                 const std::string& id) {
  if (id == HeldId(world)) return HeldObjectModel(world);
  if (const worldmodel::ObjectModel* known = world.model().FindObject(id)) return *known;
  return std::nullopt;
}

std::vector<std::string> ObjectsInZone(const PickPlaceWorld& world, const Zone& zone) {
  const std::string held = HeldId(world);
  std::vector<std::string> out;
  if (zone.is_motion()) {
    const MotionVolume& m = *zone.motion();
    for (const std::string& id : SweptObjects(world, m)) {
      const worldmodel::ObjectModel* o = world.model().FindObject(id);
      if (o != nullptr && o->movable && id != held && m.released.count(id) == 0) out.push_back(id);
    }
    return out;
  }
  const worldmodel::Shape region(zone.RegionIn(world).box);
  for (const auto& o : world.model().objects) {
    if (!o.movable || o.id == held) continue;
    if (worldmodel::Overlaps(o.shape(), region)) out.push_back(o.id);
  }
  return out;
}

bool ObjectInZone(const PickPlaceWorld& world, const std::string& object, const Zone& zone,
                  bool strict) {
  if (object == HeldId(world)) return false;
  const worldmodel::ObjectModel* o = world.model().FindObject(object);
  if (o == nullptr) return false;
  if (zone.is_motion()) {
    if (zone.motion()->released.count(object) > 0) return false;
    const std::vector<std::string> swept = SweptObjects(world, *zone.motion());
    return std::find(swept.begin(), swept.end(), object) != swept.end();
  }
  const worldmodel::OrientedBox& box = zone.RegionIn(world).box;
  return strict ? worldmodel::ContainedIn(o->shape(), box)
                : worldmodel::Overlaps(o->shape(), worldmodel::Shape(box));
}

bool ArmIsAtStart(const PickPlaceWorld& world, const MotionVolume& motion, double tolerance_rad) {
  const motion::RobotState& arm = world.robot().arm;
  if (std::abs(arm.torso_m - motion.start.torso_m) > 1e-3) return false;
  if (motion::JointDistance(arm.q, motion.start.q) > tolerance_rad) return false;
  const std::string expected = motion.start.held ? motion.start.held->id : std::string();
  return HeldId(world) == expected;
}

// --- Fluents ------------------------------------------------------------------------------------

bool ScannedTableFluent::Holds(const hpn::World& world) const {
  return Pp(world).knowledge().scanned;
}

bool LookingAtFluent::Holds(const hpn::World& world) const {
  const auto& looking = Pp(world).knowledge().looking_at;
  return looking && *looking == object_;
}

bool LookingAtFluent::Contradicts(const hpn::Fluent& other) const {
  const auto* looking = other.As<LookingAtFluent>();
  return looking != nullptr && looking->object_ != object_;
}

bool LookedAtFluent::Holds(const hpn::World& world) const {
  return Pp(world).knowledge().looked_at.count(object_) > 0;
}

bool OverlapsFluent::Holds(const hpn::World& world) const {
  return ObjectInZone(Pp(world), object_, zone_);
}

InFluent::InFluent(std::string object, Zone region, bool strict)
    : object_(std::move(object)), region_(std::move(region)), strict_(strict) {
  if (region_.is_motion()) {
    throw std::invalid_argument("In(" + object_ + ", ...): a motion is not a region to be in");
  }
}

std::string InFluent::Name() const {
  return "In(" + object_ + ", " + region_.name() + (strict_ ? ", strict)" : ")");
}

bool InFluent::Holds(const hpn::World& world) const {
  return ObjectInZone(Pp(world), object_, region_, strict_);
}

bool InFluent::Entails(const hpn::Fluent& other) const {
  if (const auto* overlaps = other.As<OverlapsFluent>()) {
    return overlaps->object() == object_ && SameZone(overlaps->zone(), region_);
  }
  if (const auto* in = other.As<InFluent>()) {
    // Contained entails overlapping.
    return strict_ && !in->strict_ && in->object_ == object_ && SameZone(in->region_, region_);
  }
  return false;
}

bool InFluent::Contradicts(const hpn::Fluent& other) const {
  if (const auto* holding = other.As<HoldingFluent>()) return holding->object() == object_;
  if (const auto* clear = other.As<ClearXFluent>()) {
    return SameZone(clear->zone(), region_) && clear->exceptions().count(object_) == 0;
  }
  return false;
}

KInFluent::KInFluent(std::string object, Zone region, bool strict)
    : object_(object), region_(region), strict_(strict), in_(In(object, region, strict)) {}

std::string KInFluent::Name() const {
  return "KIn(" + object_ + ", " + region_.name() + (strict_ ? ", strict)" : ")");
}

bool KInFluent::Holds(const hpn::World& world) const {
  return Pp(world).knowledge().looked_at.count(object_) > 0 && in_.Holds(world);
}

bool KInFluent::Entails(const hpn::Fluent& other) const {
  if (const auto* looked = other.As<LookedAtFluent>()) return looked->object() == object_;
  if (const auto* kin = other.As<KInFluent>()) {
    return strict_ && !kin->strict_ && kin->object_ == object_ && SameZone(kin->region_, region_);
  }
  return in_.Entails(other);
}

bool KInFluent::Contradicts(const hpn::Fluent& other) const {
  return in_.impl().Contradicts(other);
}

bool HoldingFluent::Holds(const hpn::World& world) const {
  const std::string held = HeldId(Pp(world));
  return nothing() ? held.empty() : held == object_;
}

bool HoldingFluent::Contradicts(const hpn::Fluent& other) const {
  if (const auto* holding = other.As<HoldingFluent>()) return holding->object_ != object_;
  if (nothing()) return false;
  if (const auto* overlaps = other.As<OverlapsFluent>()) return overlaps->object() == object_;
  // In and KIn say so themselves.
  return false;
}

HoldingForFluent::HoldingForFluent(std::string object, Zone region,
                                   std::shared_ptr<const PlaceCheck> check)
    : object_(std::move(object)), region_(std::move(region)), check_(std::move(check)) {}

std::string HoldingForFluent::Name() const {
  return "HoldingFor(" + object_ + ", " + region_.name() + ")";
}

bool HoldingForFluent::Holds(const hpn::World& world) const {
  const PickPlaceWorld& w = Pp(world);
  if (HeldId(w) != object_) return false;
  return check_ == nullptr || (*check_)(w, object_, region_);
}

bool HoldingForFluent::Entails(const hpn::Fluent& other) const {
  const auto* holding = other.As<HoldingFluent>();
  return holding != nullptr && holding->object() == object_;
}

bool HoldingForFluent::Contradicts(const hpn::Fluent& other) const {
  if (const auto* holding = other.As<HoldingFluent>()) return holding->object() != object_;
  if (const auto* holding = other.As<HoldingForFluent>()) return holding->object_ != object_;
  if (const auto* overlaps = other.As<OverlapsFluent>()) return overlaps->object() == object_;
  if (const auto* in = other.As<InFluent>()) return in->object() == object_;
  if (const auto* kin = other.As<KInFluent>()) return kin->object() == object_;
  return false;
}

std::string ClearXFluent::Name() const {
  return "ClearX(" + zone_.name() + ", " + SetText(exceptions_) + ")";
}

bool ClearXFluent::Holds(const hpn::World& world) const {
  for (const std::string& id : ObjectsInZone(Pp(world), zone_)) {
    if (exceptions_.count(id) == 0) return false;
  }
  return true;
}

bool ClearXFluent::Entails(const hpn::Fluent& other) const {
  if (const auto* clear = other.As<ClearXFluent>()) {
    return SameZone(clear->zone_, zone_) &&
           std::includes(clear->exceptions_.begin(), clear->exceptions_.end(), exceptions_.begin(),
                         exceptions_.end());
  }
  if (const auto* negated = other.As<hpn::NotFluent>()) {
    if (const auto* overlaps = negated->inner().As<OverlapsFluent>()) {
      return SameZone(overlaps->zone(), zone_) && exceptions_.count(overlaps->object()) == 0;
    }
  }
  return false;
}

bool ClearXFluent::Contradicts(const hpn::Fluent& other) const {
  if (const auto* overlaps = other.As<OverlapsFluent>()) {
    return SameZone(overlaps->zone(), zone_) && exceptions_.count(overlaps->object()) == 0;
  }
  // In and KIn say so themselves.
  return false;
}

ArmAtStartOfFluent::ArmAtStartOfFluent(std::shared_ptr<const MotionVolume> motion)
    : motion_(std::move(motion)) {
  if (motion_ == nullptr) throw std::invalid_argument("ArmAtStartOf: null motion");
}

bool ArmAtStartOfFluent::Holds(const hpn::World& world) const {
  return ArmIsAtStart(Pp(world), *motion_);
}

// --- Constructors -------------------------------------------------------------------------------

hpn::Fluent ScannedTable() { return hpn::Fluent::Make<ScannedTableFluent>(); }
hpn::Fluent LookingAt(const std::string& object) {
  return hpn::Fluent::Make<LookingAtFluent>(object);
}
hpn::Fluent LookedAt(const std::string& object) {
  return hpn::Fluent::Make<LookedAtFluent>(object);
}
hpn::Fluent In(const std::string& object, const std::string& region, bool strict) {
  return In(object, Zone::Named(region), strict);
}
hpn::Fluent In(const std::string& object, Zone region, bool strict) {
  return hpn::Fluent::Make<InFluent>(object, std::move(region), strict);
}
hpn::Fluent KIn(const std::string& object, const std::string& region, bool strict) {
  return KIn(object, Zone::Named(region), strict);
}
hpn::Fluent KIn(const std::string& object, Zone region, bool strict) {
  return hpn::Fluent::Make<KInFluent>(object, std::move(region), strict);
}
hpn::Fluent Holding(const std::string& object) { return hpn::Fluent::Make<HoldingFluent>(object); }
hpn::Fluent HoldingFor(const std::string& object, Zone region,
                       std::shared_ptr<const HoldingForFluent::PlaceCheck> check) {
  return hpn::Fluent::Make<HoldingForFluent>(object, std::move(region), std::move(check));
}
hpn::Fluent ClearX(Zone zone, std::set<std::string> exceptions) {
  return hpn::Fluent::Make<ClearXFluent>(std::move(zone), std::move(exceptions));
}
hpn::Fluent ClearX(const std::string& region, std::set<std::string> exceptions) {
  return ClearX(Zone::Named(region), std::move(exceptions));
}
hpn::Fluent Overlaps(const std::string& object, Zone zone) {
  return hpn::Fluent::Make<OverlapsFluent>(object, std::move(zone));
}
hpn::Fluent Overlaps(const std::string& object, const std::string& region) {
  return Overlaps(object, Zone::Named(region));
}
hpn::Fluent ArmAtStartOf(std::shared_ptr<const MotionVolume> motion) {
  return hpn::Fluent::Make<ArmAtStartOfFluent>(std::move(motion));
}

std::string ObjectOf(const hpn::Fluent& fluent) {
  if (const auto* f = fluent.As<InFluent>()) return f->object();
  if (const auto* f = fluent.As<KInFluent>()) return f->object();
  if (const auto* f = fluent.As<OverlapsFluent>()) return f->object();
  if (const auto* f = fluent.As<LookedAtFluent>()) return f->object();
  if (const auto* f = fluent.As<LookingAtFluent>()) return f->object();
  if (const auto* f = fluent.As<HoldingFluent>()) return f->nothing() ? std::string() : f->object();
  if (const auto* f = fluent.As<HoldingForFluent>()) return f->object();
  if (const auto* f = fluent.As<hpn::NotFluent>()) {
    if (f->inner().As<OverlapsFluent>() != nullptr) return ObjectOf(f->inner());
  }
  return {};
}

const Zone* ZoneOf(const hpn::Fluent& fluent) {
  if (const auto* f = fluent.As<InFluent>()) return &f->region();
  if (const auto* f = fluent.As<KInFluent>()) return &f->region();
  if (const auto* f = fluent.As<OverlapsFluent>()) return &f->zone();
  if (const auto* f = fluent.As<ClearXFluent>()) return &f->zone();
  if (const auto* f = fluent.As<hpn::NotFluent>()) {
    if (f->inner().As<OverlapsFluent>() != nullptr) return ZoneOf(f->inner());
  }
  return nullptr;
}

}  // namespace pickplace::planning::pickplace
