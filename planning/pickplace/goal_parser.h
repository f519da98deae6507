#pragma once

// Goals as people write them: "KIn(thing1, loc_back) ∧ KIn(thing0, loc_front)".

#include <string>
#include <vector>

#include "planning/hpn/fluent.h"
#include "planning/hpn/goal.h"
#include "planning/pickplace/domain_world.h"

namespace pickplace::planning::pickplace {

/// How goal text is read.
struct GoalParseOptions {
  /// In and KIn as strict containment (DomainParams::strict_in).
  bool strict_in = false;
};

/// The fluents of a goal, in the order written. Grammar:
///   goal   := fluent (and fluent)*          and := "∧" | "&" | "&&" | "and" (any case)
///   fluent := ["¬" | "!" | "not"] atom      (negation only of Overlaps)
///   atom   := ScannedTable | LookingAt(X) | LookedAt(X) | In(X, R) | KIn(X, R) | Holding(X)
///           | Holding(Nothing) | ClearX(R) | ClearX(R, {X, ...}) | Overlaps(X, R)
/// Names are letters, digits, '_', '-', '.'; fluent names are case-sensitive as written above
/// ("Nothing" and "nothing" both mean the empty hand). Regions are the world's, by name (check
/// them with ValidateGoal). Throws std::invalid_argument for anything else, saying what was
/// expected and where: 'goal "KIn(thing1 loc_back)": expected ',' or ')' at character 11'
/// (characters counted from 1, a multi-byte "∧" or "¬" as one).
std::vector<hpn::Fluent> ParseGoalFluents(const std::string& text, GoalParseOptions options = {});

/// ParseGoalFluents as a normalised conjunction. Throws as ParseGoalFluents.
hpn::Goal ParseGoal(const std::string& text, GoalParseOptions options = {});

/// Throws std::invalid_argument naming the first object or region of `goal` that `world` does
/// not know (objects: the world model's or the held one; regions: the world's named regions).
void ValidateGoal(const hpn::Goal& goal, const PickPlaceWorld& world);

/// Which way the goal order switch runs.
enum class GoalOrder {
  kAsWritten,  ///< the objects reach their goal regions in the order the goal names them
  kReversed,   ///< the other way round
};

/// "as-written", "reversed".
const char* GoalOrderName(GoalOrder order);

/// DomainParams::placement_order for a goal written as `fluents`: the objects of its In and KIn
/// fluents, each once, in the written order or reversed. For the swap goal
/// "KIn(thing1, loc_back) ∧ KIn(thing0, loc_front)", kAsWritten is box first and kReversed soup
/// first.
std::vector<std::string> PlacementOrder(const std::vector<hpn::Fluent>& fluents, GoalOrder order);

}  // namespace pickplace::planning::pickplace
