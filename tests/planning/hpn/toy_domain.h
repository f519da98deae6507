#pragma once

// A toy domain of the engine tests' own, shaped like the pickplace domain on purpose: a 1-D row
// of cells, a robot that moves along it and holds one object at a time, walls where nothing can
// be put down. Operators Move, Look, Pick, Place, Ungrasp (primitives) and Clear, Remove
// (abstract), with ClearCells(lo..hi, {exceptions}) entailing by subsets like ClearX, and a
// parking-cell suggestor like SuggestParkingSpace.

#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "planning/hpn/executor.h"
#include "planning/hpn/fluent.h"
#include "planning/hpn/goal.h"
#include "planning/hpn/operator.h"
#include "planning/hpn/world.h"

namespace pickplace::planning::hpn::toy {

inline constexpr const char* kNothing = "nothing";

/// The toy world: cells 0..num_cells-1.
struct ToyWorld : World {
  int num_cells = 8;
  int robot = 0;
  std::map<std::string, int> position;  ///< objects on a cell (the held one is absent)
  std::string held = kNothing;
  std::string looking;  ///< the object the robot looks at, "" for none
  std::set<int> walls;  ///< cells nothing can be put on

  /// The object on `cell`, or "".
  std::string ObjectAt(int cell) const;
  std::string Describe() const override;
};

// Fluents.
Fluent RobotAt(int cell);
Fluent Holding(const std::string& object);  // kNothing for an empty hand
Fluent At(const std::string& object, int cell);
Fluent InCells(const std::string& object, int lo, int hi);
Fluent ClearCells(int lo, int hi, std::set<std::string> exceptions);
Fluent CellOpen(int cell);
Fluent LookingAt(const std::string& object);

/// How the toy domain is built.
struct ToyOptions {
  bool hierarchical = true;           ///< false: every operator at one level (all preconditions)
  bool look_before_pick = false;      ///< Pick needs LookingAt(x) at level 1 only (non-cumulative)
  std::vector<int> parking = {6, 7};  ///< SuggestParking's candidates, in order
  std::vector<double> parking_cost;   ///< their costs (default 0)
  double abstract_cost = 1.0;         ///< cost of Clear and Remove
  /// The level from which Place needs CellOpen (its other level-2 preconditions stay at 2): at 3,
  /// a place onto a wall is found impossible only after the move to it has run.
  int open_level = 2;
};

/// What the domain's suggestors and schemas were asked, counted by the tests' own code.
struct ToyCounters {
  int suggest_calls = 0;                   ///< SuggestParking invocations
  int candidates_yielded = 0;              ///< candidates SuggestParking's streams yielded
  std::set<std::string> remove_instances;  ///< distinct Remove/Ungrasp keys the schemas offered
};

/// The toy domain. `counters` may be null; it must outlive the domain's use.
Domain MakeToyDomain(const ToyOptions& options, ToyCounters* counters = nullptr);

/// Executes Move/Look/Pick/Place on its own ToyWorld, like a simulator. A primitive whose
/// conditions do not hold fails and changes nothing. `surprise`, if set, is called after every
/// primitive with the world and the primitive's text, and may change the world.
class ToyExecutor : public Executor {
 public:
  explicit ToyExecutor(ToyWorld world) : world_(std::move(world)) {}

  const World& CurrentWorld() const override { return world_; }
  ExecutionResult Execute(const Primitive& primitive) override;

  ToyWorld& world() { return world_; }
  /// The executed primitives as text, e.g. {"Move(1)", "Pick(a)", "Place(a,3)"}.
  const std::vector<std::string>& log() const { return log_; }

  std::function<void(ToyWorld&, const std::string&)> surprise;
  /// Primitives (as logged) the executor refuses: they fail with "refused" and change nothing.
  std::set<std::string> refuse;

 private:
  ToyWorld world_;
  std::vector<std::string> log_;
};

/// Forward breadth-first search over toy worlds with the primitives Move, Pick and Place: the
/// fewest primitives that make `goal` hold, or -1 when none does within `max_depth`. An
/// independent check of the regression planner's plans.
int ShortestPrimitivePlan(const ToyWorld& start, const Goal& goal, int max_depth);

}  // namespace pickplace::planning::hpn::toy
