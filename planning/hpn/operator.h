#pragma once

#include <any>
#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "planning/hpn/fluent.h"
#include "planning/hpn/goal.h"
#include "planning/hpn/world.h"

namespace pickplace::planning::hpn {

/// One choice a suggestor offers: a grasp, a motion, a placement, a parking space.
struct Candidate {
  std::string label;  ///< printable, part of the step's name, e.g. "park_1" or "motion#3"
  double cost = 0.0;  ///< added to the operator's cost (e.g. motion length in m); must be >= 0
  std::any value;     ///< the choice itself, read back with Bindings::Get<T>()
};

/// The candidates the suggestors of one operator instance chose, by suggestor name, in the
/// order of the operator's suggestors.
class Bindings {
 public:
  /// Appends `candidate` chosen by suggestor `suggestor`.
  void Add(std::string suggestor, Candidate candidate);
  /// The candidate chosen by `suggestor`, or nullptr when it has not been called (at this level).
  const Candidate* Find(const std::string& suggestor) const;
  /// The value chosen by `suggestor` as a T. Throws std::out_of_range when there is none and
  /// std::bad_any_cast when it is not a T.
  template <class T>
  const T& Get(const std::string& suggestor) const {
    const Candidate* candidate = Find(suggestor);
    if (candidate == nullptr) {
      throw std::out_of_range("hpn::Bindings: no candidate from suggestor " + suggestor);
    }
    return std::any_cast<const T&>(candidate->value);
  }
  /// Every (suggestor, candidate), in order.
  const std::vector<std::pair<std::string, Candidate>>& entries() const { return entries_; }
  /// Number of candidates.
  std::size_t size() const { return entries_.size(); }
  /// True when no suggestor was called.
  bool empty() const { return entries_.empty(); }
  /// Sum of the candidates' costs.
  double Cost() const;
  /// "park_1, motion#3"; empty when there are none.
  std::string Describe() const;

 private:
  std::vector<std::pair<std::string, Candidate>> entries_;
};

struct Operator;

/// What a suggestor is told when it is called: the current world, the goal being regressed, the
/// operator it binds for, and what the operator's earlier suggestors chose.
struct SuggestQuery {
  const World& world;
  const Goal& goal;
  const Operator& op;
  const Bindings& earlier;
};

/// A lazy sequence of candidates: each call yields the next one, std::nullopt when exhausted.
/// The search pulls only as many as it needs.
using CandidateStream = std::function<std::optional<Candidate>()>;

/// A stream over a fixed list of candidates.
CandidateStream StreamOf(std::vector<Candidate> candidates);

/// A generator of continuous choices (SuggestGrasps, SuggestPickMotion, SuggestParkingSpace),
/// called at regression time with the current world. Its candidates are cached per world (the
/// engine clears the cache after each primitive), keyed by the suggestor's name, the operator's
/// key, the earlier bindings and, when depends_on_goal, the goal.
struct Suggestor {
  std::string name;
  /// Called only when the operator instance is planned at this level or deeper.
  int from_level = 0;
  /// True when the candidates depend on the goal being regressed (e.g. a parking space clear of
  /// the regions the goal protects); the goal is then part of the cache key.
  bool depends_on_goal = false;
  std::function<CandidateStream(const SuggestQuery&)> suggest;
};

/// What precondition and side-effect functions are told: the world, the goal being regressed,
/// the level the instance is planned at and the candidates its suggestors chose at that level.
struct LevelQuery {
  const World& world;
  const Goal& goal;
  int level;
  const Bindings& bindings;
};

/// A command for the Executor: a primitive's name ("PickPrimitive"), its arguments and the
/// choices that make it concrete (the motion to run), as the operator's suggestors bound them.
struct Primitive {
  std::string name;
  std::vector<std::string> args;
  Bindings bindings;
  /// "PickPrimitive(thing0) [grasp 0, motion#2]".
  std::string Describe() const;
};

/// An operator of a domain, instantiated for its discrete arguments, as a schema returns it:
/// its result, side effects, primitive, suggestors and preconditions by abstraction level.
struct Operator {
  std::string name;               ///< "Place"
  std::vector<std::string> args;  ///< {"thing1", "loc_back"}
  /// What the operator makes true; a step achieves the goal fluents these entail.
  std::vector<Fluent> results;
  /// The deepest abstraction level; the preconditions above the planned level are postponed.
  int max_level = 0;
  /// The step's cost, before the chosen candidates' costs are added; must be >= 0.
  double cost = 1.0;
  /// Called in order; each sees the earlier ones' choices. Their product is backtracked over.
  std::vector<Suggestor> suggestors;
  /// Preconditions at a level (need not be cumulative over levels). Empty function: none.
  std::function<std::vector<Fluent>(const LevelQuery&)> preconditions;
  /// Fluents the step makes true besides its results (Holding(Nothing) after a Place, ¬LookedAt(X)
  /// as Not(LookedAt(X))): they satisfy goal fluents they entail, and a step whose side effect
  /// contradicts a goal fluent it leaves standing is pruned. List only what surely holds after
  /// the step, at every level; what it may merely destroy belongs in `clobbers`.
  std::vector<Fluent> side_effects;
  /// More side effects, computed from the level's bindings. Empty function: none.
  std::function<std::vector<Fluent>(const LevelQuery&)> side_effects_fn;
  /// True for a goal fluent the step may destroy (prunes, never satisfies), e.g. "¬LookingAt(o)
  /// for every o", or "moves the robot" for an abstract step. Empty function: none.
  std::function<bool(const Fluent&)> clobbers;
  /// The primitive's name; empty for an abstract operator (PlaceK, Clear, Remove).
  std::string primitive;
  /// The primitive's arguments; empty means the operator's own args.
  std::vector<std::string> primitive_args;

  /// The instance's key for abstraction levels and exclusion: "Place(thing1, loc_back)".
  std::string Key() const;
};

/// An operator instance in a plan: the operator, the level it was planned at, the candidates
/// bound at that level and the preconditions and side effects they gave. Immutable, shared.
struct OperatorInstance {
  std::shared_ptr<const Operator> op;
  int level = 0;
  Bindings bindings;
  std::vector<Fluent> preconditions;
  std::vector<Fluent> side_effects;
  double cost = 0.0;  ///< op->cost + bindings.Cost()

  /// The operator's key, "Place(thing1, loc_back)".
  std::string Name() const { return op->Key(); }
  /// The name with the bindings, "Place(thing1, loc_back) [motion#3]".
  std::string Label() const;
  /// True when the operator has a primitive.
  bool IsPrimitive() const { return !op->primitive.empty(); }
  /// True when planned at the operator's deepest level (nothing postponed).
  bool AtMaxLevel() const { return level >= op->max_level; }
  /// True when the step is executed as is: a primitive at its deepest level.
  bool IsExecutable() const { return IsPrimitive() && AtMaxLevel(); }
  /// The primitive to execute. Throws std::logic_error for an abstract operator.
  Primitive MakePrimitive() const;
};

/// An operator schema: for a goal fluent, the operator instances that can achieve it (their
/// results entail it), given the goal and the current world. It may return none, e.g. Clear when
/// the region is already clear, Ungrasp when the hand is empty. Suggestors are not called here:
/// the engine calls them lazily, only when the search reaches the instance.
struct OperatorSchema {
  std::string name;
  std::function<std::vector<Operator>(const Fluent& fluent, const Goal& goal, const World& world)>
      achievers;
};

/// A planning domain: its operator schemas.
struct Domain {
  std::vector<OperatorSchema> schemas;
};

}  // namespace pickplace::planning::hpn
