#include "tests/planning/hpn/toy_domain.h"

#include <algorithm>
#include <deque>
#include <sstream>
#include <unordered_set>
#include <utility>

namespace pickplace::planning::hpn::toy {
namespace {

const ToyWorld& Toy(const World& world) { return WorldAs<ToyWorld>(world); }

int PositionOf(const ToyWorld& world, const std::string& object) {
  const auto it = world.position.find(object);
  return it == world.position.end() ? -1 : it->second;
}

std::string SetText(const std::set<std::string>& names) {
  std::string text = "{";
  for (const std::string& name : names) text += (text.size() > 1 ? "," : "") + name;
  return text + "}";
}

class RobotAtFluent : public FluentBase {
 public:
  explicit RobotAtFluent(int cell) : cell_(cell) {}
  int cell() const { return cell_; }
  std::string Name() const override { return "RobotAt(" + std::to_string(cell_) + ")"; }
  bool Holds(const World& world) const override { return Toy(world).robot == cell_; }
  bool Contradicts(const Fluent& other) const override {
    const auto* at = other.As<RobotAtFluent>();
    return at != nullptr && at->cell_ != cell_;
  }

 private:
  int cell_;
};

class AtFluent;

class HoldingFluent : public FluentBase {
 public:
  explicit HoldingFluent(std::string object) : object_(std::move(object)) {}
  const std::string& object() const { return object_; }
  std::string Name() const override { return "Holding(" + object_ + ")"; }
  bool Holds(const World& world) const override { return Toy(world).held == object_; }
  bool Contradicts(const Fluent& other) const override;

 private:
  std::string object_;
};

class InCellsFluent : public FluentBase {
 public:
  InCellsFluent(std::string object, int lo, int hi)
      : object_(std::move(object)), lo_(lo), hi_(hi) {}
  const std::string& object() const { return object_; }
  int lo() const { return lo_; }
  int hi() const { return hi_; }
  std::string Name() const override {
    return "InCells(" + object_ + "," + std::to_string(lo_) + ".." + std::to_string(hi_) + ")";
  }
  bool Holds(const World& world) const override {
    const int p = PositionOf(Toy(world), object_);
    return p >= lo_ && p <= hi_;
  }

 private:
  std::string object_;
  int lo_, hi_;
};

class AtFluent : public FluentBase {
 public:
  AtFluent(std::string object, int cell) : object_(std::move(object)), cell_(cell) {}
  const std::string& object() const { return object_; }
  int cell() const { return cell_; }
  std::string Name() const override { return "At(" + object_ + "," + std::to_string(cell_) + ")"; }
  bool Holds(const World& world) const override { return PositionOf(Toy(world), object_) == cell_; }
  bool Entails(const Fluent& other) const override {
    if (const auto* in = other.As<InCellsFluent>()) {
      return in->object() == object_ && in->lo() <= cell_ && cell_ <= in->hi();
    }
    if (const auto* negated = other.As<NotFluent>()) {
      // At(x, c) entails ¬InCells(x, lo..hi) when c is outside lo..hi.
      if (const auto* in = negated->inner().As<InCellsFluent>()) {
        return in->object() == object_ && (cell_ < in->lo() || cell_ > in->hi());
      }
    }
    return false;
  }
  bool Contradicts(const Fluent& other) const override {
    if (const auto* at = other.As<AtFluent>()) return at->object_ == object_ && at->cell_ != cell_;
    if (const auto* holding = other.As<HoldingFluent>()) return holding->object() == object_;
    return false;
  }

 private:
  std::string object_;
  int cell_;
};

bool HoldingFluent::Contradicts(const Fluent& other) const {
  if (const auto* holding = other.As<HoldingFluent>()) return holding->object_ != object_;
  return false;  // At(x, c) says it contradicts Holding(x)
}

class ClearCellsFluent : public FluentBase {
 public:
  ClearCellsFluent(int lo, int hi, std::set<std::string> exceptions)
      : lo_(lo), hi_(hi), exceptions_(std::move(exceptions)) {}
  int lo() const { return lo_; }
  int hi() const { return hi_; }
  const std::set<std::string>& exceptions() const { return exceptions_; }
  std::string Name() const override {
    return "ClearCells(" + std::to_string(lo_) + ".." + std::to_string(hi_) + " except " +
           SetText(exceptions_) + ")";
  }
  bool Holds(const World& world) const override {
    for (const auto& [object, cell] : Toy(world).position) {
      if (cell >= lo_ && cell <= hi_ && exceptions_.count(object) == 0) return false;
    }
    return true;
  }
  // Clear over lo..hi except E entails clear over any sub-range except any superset of E.
  bool Entails(const Fluent& other) const override {
    if (const auto* clear = other.As<ClearCellsFluent>()) {
      return clear->lo_ >= lo_ && clear->hi_ <= hi_ &&
             std::includes(clear->exceptions_.begin(), clear->exceptions_.end(),
                           exceptions_.begin(), exceptions_.end());
    }
    if (const auto* negated = other.As<NotFluent>()) {
      if (const auto* in = negated->inner().As<InCellsFluent>()) {
        return in->lo() >= lo_ && in->hi() <= hi_ && exceptions_.count(in->object()) == 0;
      }
    }
    return false;
  }
  bool Contradicts(const Fluent& other) const override {
    if (const auto* at = other.As<AtFluent>()) {
      return at->cell() >= lo_ && at->cell() <= hi_ && exceptions_.count(at->object()) == 0;
    }
    if (const auto* in = other.As<InCellsFluent>()) {
      return in->lo() >= lo_ && in->hi() <= hi_ && exceptions_.count(in->object()) == 0;
    }
    return false;
  }

 private:
  int lo_, hi_;
  std::set<std::string> exceptions_;
};

class CellOpenFluent : public FluentBase {
 public:
  explicit CellOpenFluent(int cell) : cell_(cell) {}
  std::string Name() const override { return "CellOpen(" + std::to_string(cell_) + ")"; }
  bool Holds(const World& world) const override { return Toy(world).walls.count(cell_) == 0; }

 private:
  int cell_;
};

class LookingAtFluent : public FluentBase {
 public:
  explicit LookingAtFluent(std::string object) : object_(std::move(object)) {}
  const std::string& object() const { return object_; }
  std::string Name() const override { return "LookingAt(" + object_ + ")"; }
  bool Holds(const World& world) const override { return Toy(world).looking == object_; }
  bool Contradicts(const Fluent& other) const override {
    const auto* looking = other.As<LookingAtFluent>();
    return looking != nullptr && looking->object_ != object_;
  }

 private:
  std::string object_;
};

bool IsRobotAt(const Fluent& fluent) { return fluent.As<RobotAtFluent>() != nullptr; }
bool IsLookingAt(const Fluent& fluent) { return fluent.As<LookingAtFluent>() != nullptr; }

std::string RangeText(int lo, int hi) { return std::to_string(lo) + ".." + std::to_string(hi); }

// SuggestParking: the option's cells in order, outside lo..hi.
Suggestor ParkingSuggestor(const ToyOptions& options, int from_level, int lo, int hi,
                           ToyCounters* counters) {
  Suggestor suggestor;
  suggestor.name = "SuggestParking";
  suggestor.from_level = from_level;
  const std::vector<int> parking = options.parking;
  const std::vector<double> costs = options.parking_cost;
  suggestor.suggest = [parking, costs, lo, hi, counters](const SuggestQuery&) {
    if (counters != nullptr) ++counters->suggest_calls;
    auto next = std::make_shared<std::size_t>(0);
    return CandidateStream([parking, costs, lo, hi, counters, next]() -> std::optional<Candidate> {
      while (*next < parking.size()) {
        const std::size_t i = (*next)++;
        const int cell = parking[i];
        if (cell >= lo && cell <= hi) continue;
        if (counters != nullptr) ++counters->candidates_yielded;
        return Candidate{"park " + std::to_string(cell), i < costs.size() ? costs[i] : 0.0, cell};
      }
      return std::nullopt;
    });
  };
  return suggestor;
}

int Park(const Bindings& bindings) { return bindings.Get<int>("SuggestParking"); }

}  // namespace

std::string ToyWorld::ObjectAt(int cell) const {
  for (const auto& [object, at] : position) {
    if (at == cell) return object;
  }
  return {};
}

std::string ToyWorld::Describe() const {
  std::ostringstream out;
  out << "robot " << robot << ", holding " << held;
  for (const auto& [object, cell] : position) out << ", " << object << "@" << cell;
  return out.str();
}

Fluent RobotAt(int cell) { return Fluent::Make<RobotAtFluent>(cell); }
Fluent Holding(const std::string& object) { return Fluent::Make<HoldingFluent>(object); }
Fluent At(const std::string& object, int cell) { return Fluent::Make<AtFluent>(object, cell); }
Fluent InCells(const std::string& object, int lo, int hi) {
  return Fluent::Make<InCellsFluent>(object, lo, hi);
}
Fluent ClearCells(int lo, int hi, std::set<std::string> exceptions) {
  return Fluent::Make<ClearCellsFluent>(lo, hi, std::move(exceptions));
}
Fluent CellOpen(int cell) { return Fluent::Make<CellOpenFluent>(cell); }
Fluent LookingAt(const std::string& object) { return Fluent::Make<LookingAtFluent>(object); }

Domain MakeToyDomain(const ToyOptions& options, ToyCounters* counters) {
  const bool hier = options.hierarchical;
  Domain domain;

  domain.schemas.push_back({"Move", [](const Fluent& fluent, const Goal&, const World&) {
                              std::vector<Operator> ops;
                              const auto* at = fluent.As<RobotAtFluent>();
                              if (at == nullptr) return ops;
                              Operator op;
                              op.name = "Move";
                              op.args = {std::to_string(at->cell())};
                              op.results = {fluent};
                              op.clobbers = IsLookingAt;  // the view changes as it moves
                              op.primitive = "Move";
                              ops.push_back(std::move(op));
                              return ops;
                            }});

  domain.schemas.push_back({"Look", [](const Fluent& fluent, const Goal&, const World&) {
                              std::vector<Operator> ops;
                              const auto* looking = fluent.As<LookingAtFluent>();
                              if (looking == nullptr) return ops;
                              Operator op;
                              op.name = "Look";
                              op.args = {looking->object()};
                              op.results = {fluent};
                              op.primitive = "Look";
                              ops.push_back(std::move(op));
                              return ops;
                            }});

  const bool look = options.look_before_pick;
  domain.schemas.push_back(
      {"Pick", [hier, look](const Fluent& fluent, const Goal&, const World& world) {
         std::vector<Operator> ops;
         const auto* holding = fluent.As<HoldingFluent>();
         if (holding == nullptr || holding->object() == kNothing) return ops;
         const std::string x = holding->object();
         // Picked from where it is now, in the now.
         const int p = PositionOf(Toy(world), x);
         if (p < 0) return ops;
         Operator op;
         op.name = "Pick";
         op.args = {x};
         op.results = {fluent};
         op.side_effects = {RobotAt(p)};  // the robot stands at the object to pick it
         op.primitive = "Pick";
         const int full = !hier ? 0 : (look ? 2 : 1);
         op.max_level = full;
         op.preconditions = [x, p, full, look](const LevelQuery& q) -> std::vector<Fluent> {
           if (q.level == full) return {Holding(kNothing), At(x, p), RobotAt(p)};
           if (look && q.level == 1) return {Holding(kNothing), LookingAt(x)};
           return {};
         };
         ops.push_back(std::move(op));
         return ops;
       }});

  domain.schemas.push_back(
      {"Ungrasp", [hier, options, counters](const Fluent& fluent, const Goal&, const World& world) {
         std::vector<Operator> ops;
         const auto* holding = fluent.As<HoldingFluent>();
         const std::string held = Toy(world).held;
         if (holding == nullptr || holding->object() != kNothing || held == kNothing) return ops;
         Operator op;
         op.name = "Ungrasp";
         op.args = {held};
         op.results = {fluent};
         op.max_level = hier ? 1 : 0;
         op.suggestors = {ParkingSuggestor(options, 0, 1, 0, counters)};
         op.side_effects_fn = [held](const LevelQuery& q) -> std::vector<Fluent> {
           return {At(held, Park(q.bindings)), RobotAt(Park(q.bindings))};
         };
         op.preconditions = [held, max = op.max_level](const LevelQuery& q) -> std::vector<Fluent> {
           if (q.level < max) return {};
           const int park = Park(q.bindings);
           return {Holding(held), RobotAt(park), CellOpen(park), ClearCells(park, park, {held})};
         };
         op.primitive = "Place";
         if (counters != nullptr) counters->remove_instances.insert(op.Key());
         ops.push_back(std::move(op));
         return ops;
       }});

  const int open_level = options.open_level;
  domain.schemas.push_back(
      {"Place", [hier, open_level](const Fluent& fluent, const Goal&, const World&) {
         std::vector<Operator> ops;
         const auto* at = fluent.As<AtFluent>();
         if (at == nullptr) return ops;
         const std::string x = at->object();
         const int p = at->cell();
         Operator op;
         op.name = "Place";
         op.args = {x, std::to_string(p)};
         op.results = {fluent};
         op.side_effects = {Holding(kNothing), RobotAt(p)};
         op.primitive = "Place";
         op.max_level = hier ? std::max(2, open_level) : 0;
         // An abstract Place stands for a pick, a move and a place: costed
         // so, it is not worth using for its side effects alone.
         op.cost = hier ? 3.0 : 1.0;
         op.preconditions = [x, p, hier, open_level](const LevelQuery& q) {
           std::vector<Fluent> pre;
           if (q.level >= 1 || !hier) pre.push_back(ClearCells(p, p, {x}));
           if (q.level >= 2 || !hier) {
             pre.push_back(Holding(x));
             pre.push_back(RobotAt(p));
           }
           if (q.level >= open_level || !hier) pre.push_back(CellOpen(p));
           return pre;
         };
         ops.push_back(std::move(op));
         return ops;
       }});

  const double abstract_cost = options.abstract_cost;
  domain.schemas.push_back(
      {"Clear", [hier, abstract_cost](const Fluent& fluent, const Goal&, const World& world) {
         std::vector<Operator> ops;
         const auto* clear = fluent.As<ClearCellsFluent>();
         // Only when not already true, as in the original Clear.
         if (clear == nullptr || fluent.Holds(world)) return ops;
         const int lo = clear->lo();
         const int hi = clear->hi();
         const std::set<std::string> exceptions = clear->exceptions();
         Operator op;
         op.name = "Clear";
         op.args = {RangeText(lo, hi), SetText(exceptions)};
         op.results = {fluent};
         op.side_effects = {Holding(kNothing)};
         op.clobbers = IsRobotAt;
         op.cost = abstract_cost;
         op.max_level = hier ? 1 : 0;
         op.preconditions = [lo, hi, exceptions, hier](const LevelQuery& q) {
           std::vector<Fluent> pre;
           if (hier && q.level == 0) return pre;
           // The occluders, in the current world.
           std::set<std::string> all = exceptions;
           for (const auto& [object, cell] : Toy(q.world).position) {
             if (cell < lo || cell > hi || exceptions.count(object) > 0) continue;
             all.insert(object);
             pre.push_back(Not(InCells(object, lo, hi)));
           }
           pre.push_back(ClearCells(lo, hi, all));
           return pre;
         };
         ops.push_back(std::move(op));
         return ops;
       }});

  domain.schemas.push_back(
      {"Remove",
       [hier, options, counters, abstract_cost](const Fluent& fluent, const Goal&, const World&) {
         std::vector<Operator> ops;
         const auto* negated = fluent.As<NotFluent>();
         const auto* in = negated != nullptr ? negated->inner().As<InCellsFluent>() : nullptr;
         if (in == nullptr) return ops;
         const std::string o = in->object();
         Operator op;
         op.name = "Remove";
         op.args = {o, RangeText(in->lo(), in->hi())};
         op.results = {fluent};
         op.clobbers = IsRobotAt;
         op.cost = abstract_cost;
         op.max_level = hier ? 1 : 0;
         op.suggestors = {ParkingSuggestor(options, hier ? 1 : 0, in->lo(), in->hi(), counters)};
         op.preconditions = [o, max = op.max_level](const LevelQuery& q) -> std::vector<Fluent> {
           if (q.level < max) return {};
           return {At(o, Park(q.bindings))};
         };
         if (counters != nullptr) counters->remove_instances.insert(op.Key());
         ops.push_back(std::move(op));
         return ops;
       }});
  return domain;
}

ExecutionResult ToyExecutor::Execute(const Primitive& primitive) {
  const ToyWorld before = world_;
  ToyWorld& w = world_;
  std::string text;
  ExecutionResult result;
  if (primitive.name == "Move") {
    w.robot = std::stoi(primitive.args.at(0));
    w.looking.clear();
    text = "Move(" + primitive.args.at(0) + ")";
  } else if (primitive.name == "Look") {
    w.looking = primitive.args.at(0);
    text = "Look(" + w.looking + ")";
  } else if (primitive.name == "Pick") {
    const std::string& x = primitive.args.at(0);
    text = "Pick(" + x + ")";
    const auto it = w.position.find(x);
    if (w.held != kNothing || it == w.position.end() || it->second != w.robot) {
      result = {false, "cannot pick " + x + " from " + std::to_string(w.robot)};
    } else {
      w.position.erase(it);
      w.held = x;
    }
  } else if (primitive.name == "Place") {
    const std::string& x = primitive.args.at(0);
    // Place(x, p) names its cell; Ungrasp's place comes from its parking suggestor.
    const int cell = primitive.args.size() > 1 ? std::stoi(primitive.args[1])
                                               : primitive.bindings.Get<int>("SuggestParking");
    text = "Place(" + x + "," + std::to_string(cell) + ")";
    if (w.held != x || w.robot != cell || w.walls.count(cell) > 0 || !w.ObjectAt(cell).empty()) {
      result = {false, "cannot place " + x + " on " + std::to_string(cell)};
    } else {
      w.position[x] = cell;
      w.held = kNothing;
    }
  } else {
    result = {false, "unknown primitive " + primitive.name};
    text = primitive.name;
  }
  log_.push_back(text);
  if (refuse.count(text) > 0) {
    world_ = before;
    return {false, "refused"};
  }
  if (surprise) surprise(w, text);
  return result;
}

namespace {

std::string StateKey(const ToyWorld& w) {
  std::string key = std::to_string(w.robot) + "|" + w.held;
  for (const auto& [object, cell] : w.position) key += "|" + object + std::to_string(cell);
  return key;
}

}  // namespace

int ShortestPrimitivePlan(const ToyWorld& start, const Goal& goal, int max_depth) {
  std::deque<std::pair<ToyWorld, int>> frontier;
  std::unordered_set<std::string> seen;
  frontier.emplace_back(start, 0);
  seen.insert(StateKey(start));
  while (!frontier.empty()) {
    auto [w, depth] = frontier.front();
    frontier.pop_front();
    if (goal.Holds(w)) return depth;
    if (depth >= max_depth) continue;
    std::vector<ToyWorld> next;
    for (int cell = 0; cell < w.num_cells; ++cell) {
      if (cell != w.robot) {
        ToyWorld moved = w;
        moved.robot = cell;
        next.push_back(moved);
      }
    }
    const std::string here = w.ObjectAt(w.robot);
    if (w.held == kNothing && !here.empty()) {
      ToyWorld picked = w;
      picked.position.erase(here);
      picked.held = here;
      next.push_back(picked);
    }
    if (w.held != kNothing && here.empty() && w.walls.count(w.robot) == 0) {
      ToyWorld placed = w;
      placed.position[w.held] = w.robot;
      placed.held = kNothing;
      next.push_back(placed);
    }
    for (ToyWorld& n : next) {
      if (seen.insert(StateKey(n)).second) frontier.emplace_back(std::move(n), depth + 1);
    }
  }
  return -1;
}

}  // namespace pickplace::planning::hpn::toy
