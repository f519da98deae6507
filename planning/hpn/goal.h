#pragma once

#include <cstddef>
#include <initializer_list>
#include <iosfwd>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "planning/hpn/fluent.h"
#include "planning/hpn/world.h"

namespace pickplace::planning::hpn {

/// A goal: a conjunction of fluents, kept normalised so that equal conjunctions compare equal:
/// duplicates and fluents entailed by another member are dropped (ClearX(R, {a}) makes
/// ClearX(R, {a, b}) redundant), and the members are sorted by name. Immutable.
class Goal {
 public:
  /// The empty conjunction (true).
  Goal() = default;
  /// The normalised conjunction of `fluents`.
  Goal(std::initializer_list<Fluent> fluents);
  /// The normalised conjunction of `fluents`.
  explicit Goal(std::vector<Fluent> fluents);

  /// The members, sorted by name, none entailed by another.
  const std::vector<Fluent>& fluents() const { return fluents_; }
  /// Number of members.
  std::size_t size() const { return fluents_.size(); }
  /// True for the empty (always true) goal.
  bool empty() const { return fluents_.empty(); }

  /// True when every member holds in `world` (uncached).
  bool Holds(const World& world) const;
  /// True when `fluent` is a member (exactly, not by entailment).
  bool Contains(const Fluent& fluent) const;
  /// True when some member entails `fluent`.
  bool Entails(const Fluent& fluent) const;
  /// True when every member of `other` is entailed by some member of this goal.
  bool Entails(const Goal& other) const;
  /// Two members that contradict each other, if any (the goal is then unsatisfiable).
  std::optional<std::pair<Fluent, Fluent>> FindContradiction() const;
  /// True when no two members contradict.
  bool IsConsistent() const { return !FindContradiction().has_value(); }
  /// This conjunction and `other`'s, normalised.
  Goal And(const Goal& other) const;

  /// "{A, B}"; "{}" for the empty goal.
  std::string Name() const;
  /// A hash consistent with operator==.
  std::size_t Hash() const { return hash_; }

  friend bool operator==(const Goal& a, const Goal& b) {
    return a.hash_ == b.hash_ && a.fluents_ == b.fluents_;
  }
  friend bool operator!=(const Goal& a, const Goal& b) { return !(a == b); }

 private:
  std::vector<Fluent> fluents_;
  std::size_t hash_ = 0;
};

/// Hash functor for unordered containers of goals.
struct GoalHash {
  std::size_t operator()(const Goal& goal) const { return goal.Hash(); }
};

/// Prints the goal's name.
std::ostream& operator<<(std::ostream& out, const Goal& goal);

}  // namespace pickplace::planning::hpn
