#pragma once

// The fluents of the pickplace domain (docs/architecture.md, "The planner and the domain"):
// ScannedTable, LookingAt(X), LookedAt(X), In(X, R), KIn(X, R), Holding(X | Nothing), ClearX(R,
// {exceptions}), Overlaps(X, R), and ArmAtStartOf(M), the monitor's check that a motion starts
// where the arm is. Holds() reads a PickPlaceWorld.
//
// Conventions, as in the original system: "in" means overlaps (strict containment is an option);
// only movable objects count for ClearX; the held object is in no region and overlaps nothing (it
// moves with the arm); a region is a named region of the world, a region carried by the fluent (a
// parking space) or the swept volume of a pick or place motion.

#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planning/hpn/fluent.h"
#include "planning/motion/pick_place.h"
#include "planning/pickplace/domain_world.h"
#include "worldmodel/region.h"

namespace pickplace::planning::pickplace {

/// Holding(kNothing) is the empty hand.
inline constexpr char kNothing[] = "Nothing";

/// A pick or place motion as a region: what the arm (and what it carries) sweeps through along the
/// motion's segments. Immutable; shared by the fluents that name it.
struct MotionVolume {
  std::string id;      ///< "PickMotion(thing0)#3f2a1c": the kind, the object, a hash of the path
  std::string object;  ///< the object picked or placed
  bool place = false;  ///< a place (else a pick)
  motion::ArmMotion motion;
  /// The robot along each segment of `motion` (torso, gripper opening, held object).
  std::vector<motion::RobotState> segment_states;
  /// Where the motion starts: the arm, gripper and held object before it.
  motion::RobotState start;
  /// Movable objects the arm already touches where the motion starts (the one it has just
  /// released, within the collision padding): the motion departs from them, so they are not in
  /// its way (unless it passes through them later, as motion.colliding_objects says).
  std::set<std::string> released;
  /// Movable objects the free-space moves pass through where the motion was planned (a tier
  /// that may), with their centres then. Once the arm has left the start, the moves are stale:
  /// the motion is planned again from wherever the arm is and goes round what is in their way
  /// now. They then count only for these objects, where they still stand.
  std::map<std::string, Eigen::Vector3d> move_through;
};

/// The volume of a pick of `object` planned in `world` (the object as it stands there is what the
/// lift carries). Throws std::invalid_argument for an unsolved motion or an unknown object.
std::shared_ptr<const MotionVolume> PickMotionVolume(const PickPlaceWorld& world,
                                                     const std::string& object,
                                                     const motion::ArmMotion& pick);
/// The volume of a place of the object `world`'s robot holds. Throws std::invalid_argument for an
/// unsolved motion or an empty hand.
std::shared_ptr<const MotionVolume> PlaceMotionVolume(const PickPlaceWorld& world,
                                                      const motion::ArmMotion& place);

/// The region of a fluent: a named region of the world (looked up when read), a region the fluent
/// carries (a parking space), or a motion's swept volume. Identified by its name.
class Zone {
 public:
  /// The world's region `name` (goal locations, parking areas), resolved when read.
  static Zone Named(std::string name);
  /// A region carried along, named by region.name (which must be unique in the domain).
  static Zone Carried(worldmodel::Region region);
  /// The swept volume of a motion. Throws std::invalid_argument for null.
  static Zone Swept(std::shared_ptr<const MotionVolume> motion);

  const std::string& name() const { return name_; }
  bool is_motion() const { return motion_ != nullptr; }
  /// The motion, or nullptr for a region.
  const MotionVolume* motion() const { return motion_.get(); }
  const std::shared_ptr<const MotionVolume>& motion_ptr() const { return motion_; }
  /// True for a region that the fluent carries.
  bool is_carried() const { return carried_ != nullptr; }

  /// The region: carried, or the world's region of that name. Throws std::invalid_argument for an
  /// unknown name or a motion.
  const worldmodel::Region& RegionIn(const PickPlaceWorld& world) const;

 private:
  std::string name_;
  std::shared_ptr<const worldmodel::Region> carried_;
  std::shared_ptr<const MotionVolume> motion_;
};

/// The movable objects of `world`, other than the held one, that overlap `zone` (a region: the
/// world model's exact overlap test; a motion: its swept volume through TrajectoryValidity, cached
/// per revision), in world order. Throws std::invalid_argument as Zone::RegionIn.
std::vector<std::string> ObjectsInZone(const PickPlaceWorld& world, const Zone& zone);

/// True when `object` (movable or not, not held) overlaps `zone`; false for an unknown or held
/// object. With `strict`, a region must contain it (motions: overlap).
bool ObjectInZone(const PickPlaceWorld& world, const std::string& object, const Zone& zone,
                  bool strict = false);

/// The model of the held object where the arm holds it (from the arm's tool pose and the held
/// shape), or nullopt for an empty hand.
std::optional<worldmodel::ObjectModel> HeldObjectModel(const PickPlaceWorld& world);

/// The object `id` as the planner should see it: the held one where the hand holds it, any other
/// from the world model; nullopt when unknown.
std::optional<worldmodel::ObjectModel> ObjectFor(const PickPlaceWorld& world,
                                                 const std::string& id);

/// True when the arm is where `motion` starts (joints within `tolerance_rad`, same torso within
/// 1 mm, holding what the motion expects).
bool ArmIsAtStart(const PickPlaceWorld& world, const MotionVolume& motion,
                  double tolerance_rad = 1e-3);

// ---------------------------------------------------------------------------------------------
// Fluent kinds (schemas dispatch on them with Fluent::As<T>()).

/// ScannedTable: the table has been scanned.
class ScannedTableFluent : public hpn::FluentBase {
 public:
  std::string Name() const override { return "ScannedTable"; }
  bool Holds(const hpn::World& world) const override;
};

/// LookingAt(X): the head points at X. Contradicts LookingAt(Y) for Y != X.
class LookingAtFluent : public hpn::FluentBase {
 public:
  explicit LookingAtFluent(std::string object) : object_(std::move(object)) {}
  const std::string& object() const { return object_; }
  std::string Name() const override { return "LookingAt(" + object_ + ")"; }
  bool Holds(const hpn::World& world) const override;
  bool Contradicts(const hpn::Fluent& other) const override;

 private:
  std::string object_;
};

/// LookedAt(X): X's position was confirmed by a look since it last moved.
class LookedAtFluent : public hpn::FluentBase {
 public:
  explicit LookedAtFluent(std::string object) : object_(std::move(object)) {}
  const std::string& object() const { return object_; }
  std::string Name() const override { return "LookedAt(" + object_ + ")"; }
  bool Holds(const hpn::World& world) const override;

 private:
  std::string object_;
};

/// Overlaps(X, R): X (not held) overlaps region R or lies in motion R's swept volume.
class OverlapsFluent : public hpn::FluentBase {
 public:
  OverlapsFluent(std::string object, Zone zone)
      : object_(std::move(object)), zone_(std::move(zone)) {}
  const std::string& object() const { return object_; }
  const Zone& zone() const { return zone_; }
  std::string Name() const override { return "Overlaps(" + object_ + ", " + zone_.name() + ")"; }
  bool Holds(const hpn::World& world) const override;

 private:
  std::string object_;
  Zone zone_;
};

/// In(X, R): X (not held) overlaps region R (strict: R contains X). Entails Overlaps(X, R) and
/// the overlap In(X, R) when strict; contradicts Holding(X) and ClearX(R, E) for X not in E.
class InFluent : public hpn::FluentBase {
 public:
  InFluent(std::string object, Zone region, bool strict);
  const std::string& object() const { return object_; }
  const Zone& region() const { return region_; }
  bool strict() const { return strict_; }
  std::string Name() const override;
  bool Holds(const hpn::World& world) const override;
  bool Entails(const hpn::Fluent& other) const override;
  bool Contradicts(const hpn::Fluent& other) const override;

 private:
  std::string object_;
  Zone region_;
  bool strict_;
};

/// KIn(X, R): known to be in R, i.e. In(X, R) and LookedAt(X). Entails both (and what In entails).
class KInFluent : public hpn::FluentBase {
 public:
  KInFluent(std::string object, Zone region, bool strict);
  const std::string& object() const { return object_; }
  const Zone& region() const { return region_; }
  bool strict() const { return strict_; }
  /// The In(X, R) it entails.
  const hpn::Fluent& in() const { return in_; }
  std::string Name() const override;
  bool Holds(const hpn::World& world) const override;
  bool Entails(const hpn::Fluent& other) const override;
  bool Contradicts(const hpn::Fluent& other) const override;

 private:
  std::string object_;
  Zone region_;
  bool strict_;
  hpn::Fluent in_;
};

/// Holding(X), or Holding(Nothing) for the empty hand. Contradicts Holding(Y) for Y != X; a
/// Holding(X) of an object contradicts In, KIn and Overlaps of X.
class HoldingFluent : public hpn::FluentBase {
 public:
  explicit HoldingFluent(std::string object) : object_(std::move(object)) {}
  const std::string& object() const { return object_; }
  bool nothing() const { return object_ == kNothing; }
  std::string Name() const override { return "Holding(" + object_ + ")"; }
  bool Holds(const hpn::World& world) const override;
  bool Contradicts(const hpn::Fluent& other) const override;

 private:
  std::string object_;
};

/// HoldingFor(X, R): holding X in a grasp from which X can be set down in R, as the domain's check
/// says (a place motion into R exists, movable objects aside). It entails Holding(X) and
/// contradicts what Holding(X) contradicts (In, KIn and Overlaps of X, another Holding). Place into
/// a goal region asks for it rather than for Holding(X): an object picked in a grasp that cannot
/// set it down there is then put down and picked again (Ungrasp, Pick) instead of the same Place
/// being replanned. Without a check it holds as Holding(X) does.
class HoldingForFluent : public hpn::FluentBase {
 public:
  /// True when the held object can be set down in `region` from the grasp it is held in.
  using PlaceCheck = std::function<bool(const PickPlaceWorld& world, const std::string& object,
                                        const Zone& region)>;
  HoldingForFluent(std::string object, Zone region, std::shared_ptr<const PlaceCheck> check);
  const std::string& object() const { return object_; }
  const Zone& region() const { return region_; }
  std::string Name() const override;
  bool Holds(const hpn::World& world) const override;
  bool Entails(const hpn::Fluent& other) const override;
  bool Contradicts(const hpn::Fluent& other) const override;

 private:
  std::string object_;
  Zone region_;
  std::shared_ptr<const PlaceCheck> check_;
};

/// ClearX(R, {exceptions}): no movable object but the exceptions (and the held one) overlaps R.
/// ClearX(R, E) entails ClearX(R, E') for E a subset of E', and ¬Overlaps(o, R) for o not in E;
/// it contradicts In, KIn and Overlaps of any o not in E over R.
class ClearXFluent : public hpn::FluentBase {
 public:
  ClearXFluent(Zone zone, std::set<std::string> exceptions)
      : zone_(std::move(zone)), exceptions_(std::move(exceptions)) {}
  const Zone& zone() const { return zone_; }
  const std::set<std::string>& exceptions() const { return exceptions_; }
  std::string Name() const override;
  bool Holds(const hpn::World& world) const override;
  bool Entails(const hpn::Fluent& other) const override;
  bool Contradicts(const hpn::Fluent& other) const override;

 private:
  Zone zone_;
  std::set<std::string> exceptions_;
};

/// ArmAtStartOf(M): the arm is where motion M starts, holding what M expects. The deepest level of
/// Pick, Place and Ungrasp requires it and no operator achieves it: a motion planned before other
/// steps moved the arm makes the execution monitor replan, and the replan suggests the motion
/// again from where the arm is (docs/architecture.md, "Motion": a motion always starts where the
/// arm is).
class ArmAtStartOfFluent : public hpn::FluentBase {
 public:
  explicit ArmAtStartOfFluent(std::shared_ptr<const MotionVolume> motion);
  const MotionVolume& motion() const { return *motion_; }
  std::string Name() const override { return "ArmAtStartOf(" + motion_->id + ")"; }
  bool Holds(const hpn::World& world) const override;

 private:
  std::shared_ptr<const MotionVolume> motion_;
};

// ---------------------------------------------------------------------------------------------
// Constructors.

hpn::Fluent ScannedTable();
hpn::Fluent LookingAt(const std::string& object);
hpn::Fluent LookedAt(const std::string& object);
/// In(X, R) over the world's region `region` (or a carried one through the Zone overload).
hpn::Fluent In(const std::string& object, const std::string& region, bool strict = false);
hpn::Fluent In(const std::string& object, Zone region, bool strict = false);
hpn::Fluent KIn(const std::string& object, const std::string& region, bool strict = false);
hpn::Fluent KIn(const std::string& object, Zone region, bool strict = false);
/// Holding(X); Holding(kNothing) for the empty hand.
hpn::Fluent Holding(const std::string& object);
hpn::Fluent HoldingFor(const std::string& object, Zone region,
                       std::shared_ptr<const HoldingForFluent::PlaceCheck> check);
hpn::Fluent ClearX(Zone zone, std::set<std::string> exceptions);
hpn::Fluent ClearX(const std::string& region, std::set<std::string> exceptions);
hpn::Fluent Overlaps(const std::string& object, Zone zone);
hpn::Fluent Overlaps(const std::string& object, const std::string& region);
hpn::Fluent ArmAtStartOf(std::shared_ptr<const MotionVolume> motion);

/// The object a fluent is about (In, KIn, Overlaps, ¬Overlaps, LookedAt, LookingAt, Holding of an
/// object), or "" for none (ScannedTable, ClearX, Holding(Nothing), ArmAtStartOf).
std::string ObjectOf(const hpn::Fluent& fluent);

/// The zone a fluent is about (In, KIn, ClearX, Overlaps, ¬Overlaps), or nullptr.
const Zone* ZoneOf(const hpn::Fluent& fluent);

}  // namespace pickplace::planning::pickplace
