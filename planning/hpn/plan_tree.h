#pragma once

#include <string>
#include <vector>

namespace pickplace::planning::hpn {

/// One node of the HPN plan tree: the root (the top goal) or one step of a plan at some
/// abstraction level; a step's children are the steps of the plans that refined it.
struct PlanTreeNode {
  int id = 0;
  int parent = -1;         ///< -1 for the root
  int depth = 0;           ///< 0 for the root, 1 for the top plan's steps, ...
  int attempt = 0;         ///< which plan of the parent's refinement (0 first, 1 after a replan)
  std::string op;          ///< the step's label, "Place(thing1, loc_back) [motion#3]"; root: "GOAL"
  int level = 0;           ///< the level the step was planned at
  int max_level = 0;       ///< the operator's deepest level
  bool primitive = false;  ///< the operator has a primitive
  std::string goal;        ///< what the step is for: the fluents it achieves; root: the goal
  std::string pre_image;   ///< what must hold before the step
  std::string abstraction;  ///< the abstraction its plan was made at

  bool refined = false;    ///< planned again at the next level
  bool executed = false;   ///< its primitive was executed
  bool skipped = false;    ///< not needed: the world was already past it
  bool failed = false;     ///< its primitive failed, or refining it found no plan
  bool replanned = false;  ///< the monitor replanned its plan right after it
  bool abandoned = false;  ///< dropped by a replan before it was reached
  int exec_order = 0;      ///< 1-based order among the executed primitives; 0 if none
  std::string note;        ///< why it failed, why the plan was replanned
  std::vector<int> children;
};

/// What happened, in order.
enum class PlanTreeEventKind { kPlanned, kRefined, kExecuted, kSkipped, kFailed, kReplanned };

/// "planned", "refined", "executed", "skipped", "failed", "replanned".
const char* PlanTreeEventKindName(PlanTreeEventKind kind);

/// One event on a node.
struct PlanTreeEvent {
  int order = 0;  ///< 1-based
  int node = 0;
  PlanTreeEventKind kind = PlanTreeEventKind::kPlanned;
  std::string detail;
};

/// The HPN plan tree (the seed's Figures 3 and 4): every (operator, goal, level) node with its
/// marks and the order of events. Built by Hpn::Run.
class PlanTree {
 public:
  /// A tree with the root for `goal`.
  explicit PlanTree(std::string goal = "{}");

  /// Adds a step node under `parent`; returns its id. Throws std::out_of_range for a bad parent.
  int AddStep(int parent, PlanTreeNode node);
  /// Records an event on `node` and sets the matching mark. Throws std::out_of_range.
  void Record(int node, PlanTreeEventKind kind, std::string detail = {});
  /// Marks `node` abandoned (no event). Throws std::out_of_range.
  void MarkAbandoned(int node);

  /// Every node, by id; node 0 is the root.
  const std::vector<PlanTreeNode>& nodes() const { return nodes_; }
  /// Node `id`. Throws std::out_of_range.
  const PlanTreeNode& node(int id) const { return nodes_.at(id); }
  /// Every event, in order.
  const std::vector<PlanTreeEvent>& events() const { return events_; }
  /// Number of primitives executed so far.
  int executed_count() const { return executed_count_; }

 private:
  std::vector<PlanTreeNode> nodes_;
  std::vector<PlanTreeEvent> events_;
  int executed_count_ = 0;
};

/// The tree as Graphviz dot, top-down: each node labelled with its operator, its level and the
/// goal it is for; executable primitives filled blue and numbered in execution order ("#3"),
/// executed ones bold; skipped dashed grey; failed red; replanned orange with the reason;
/// abandoned dotted. Edges into a plan made after a replan are labelled "replan k".
std::string PlanTreeToDot(const PlanTree& tree);

/// Status of writing or rendering a plan tree.
enum class RenderStatus { kOk, kCannotWrite, kDotNotFound, kDotFailed };

/// "ok", "cannot write", "dot not found", "dot failed".
const char* RenderStatusName(RenderStatus status);

/// Outcome of writing or rendering.
struct RenderResult {
  RenderStatus status = RenderStatus::kOk;
  std::string message;
  bool ok() const { return status == RenderStatus::kOk; }
};

/// Writes PlanTreeToDot(tree) to `dot_path`. Never throws for an unwritable path.
RenderResult WritePlanTreeDot(const PlanTree& tree, const std::string& dot_path);

/// The full path of the executable `program` on PATH, or "" when there is none.
std::string FindOnPath(const std::string& program);

/// Renders the dot file `dot_path` to SVG at `svg_path` by running Graphviz's `dot -Tsvg` when it
/// is on PATH; kDotNotFound when it is not, kDotFailed when it fails. Never throws for those.
RenderResult RenderDotToSvg(const std::string& dot_path, const std::string& svg_path);

}  // namespace pickplace::planning::hpn
