#include "planning/hpn/plan_tree.h"

#include <unistd.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "planning/hpn/hpn.h"
#include "tests/planning/hpn/toy_domain.h"

namespace pickplace::planning::hpn {
namespace {

namespace fs = std::filesystem;
using toy::At;
using toy::MakeToyDomain;
using toy::ToyExecutor;
using toy::ToyOptions;
using toy::ToyWorld;

fs::path TempDir() {
  const fs::path dir = fs::temp_directory_path() / ("hpn_plan_tree_" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir;
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The surprise run of hpn_test: clears cell 3 after b falls into it, with one replan.
HpnResult SurpriseRun(ToyExecutor& executor) {
  static const Domain domain = MakeToyDomain(ToyOptions());
  bool fell = false;
  executor.surprise = [fell](ToyWorld& w, const std::string& done) mutable {
    if (!fell && done == "Move(1)") {
      w.position["b"] = 3;
      fell = true;
    }
  };
  Hpn hpn(domain);
  return hpn.Run(Goal{At("a", 3)}, executor);
}

ToyWorld Start() {
  ToyWorld w;
  w.position = {{"a", 1}, {"b", 5}};
  return w;
}

struct DotNode {
  std::string label;
  std::string attributes;
  std::string text;  // the label with its line breaks as spaces
};

std::string Unwrapped(const std::string& label) {
  return std::regex_replace(label, std::regex(R"(\\n)"), " ");
}

// Parses the dot text back: node id -> label and attributes; the edges.
void ParseDot(const std::string& dot, std::map<int, DotNode>* nodes,
              std::vector<std::pair<int, int>>* edges) {
  const std::regex node_line(R"re(^\s*n(\d+) \[label="((?:[^"\\]|\\.)*)", (.*)\];$)re");
  const std::regex edge_line(R"re(^\s*n(\d+) -> n(\d+)( \[.*\])?;$)re");
  std::istringstream lines(dot);
  std::string line;
  std::smatch match;
  while (std::getline(lines, line)) {
    if (std::regex_match(line, match, node_line)) {
      (*nodes)[std::stoi(match[1])] = DotNode{match[2], match[3], Unwrapped(match[2])};
    } else if (std::regex_match(line, match, edge_line)) {
      edges->emplace_back(std::stoi(match[1]), std::stoi(match[2]));
    }
  }
}

TEST(PlanTreeTest, RecordSetsMarksAndOrdersEvents) {
  PlanTree tree("{G}");
  PlanTreeNode step;
  step.op = "Pick(a)";
  const int a = tree.AddStep(0, step);
  const int b = tree.AddStep(a, step);
  tree.Record(b, PlanTreeEventKind::kExecuted, "Pick(a)");
  tree.Record(a, PlanTreeEventKind::kSkipped);
  tree.Record(b, PlanTreeEventKind::kFailed, "slipped");
  EXPECT_EQ(tree.node(b).depth, 2);
  EXPECT_EQ(tree.node(b).exec_order, 1);
  EXPECT_TRUE(tree.node(b).failed);
  EXPECT_EQ(tree.node(b).note, "slipped");
  EXPECT_TRUE(tree.node(a).skipped);
  ASSERT_EQ(tree.events().size(), 3u);
  EXPECT_EQ(tree.events()[1].order, 2);
  EXPECT_EQ(tree.events()[1].node, a);
  EXPECT_THROW(tree.AddStep(99, step), std::out_of_range);
  EXPECT_THROW(tree.Record(99, PlanTreeEventKind::kSkipped), std::out_of_range);
  EXPECT_STREQ(PlanTreeEventKindName(PlanTreeEventKind::kReplanned), "replanned");
}

TEST(PlanTreeTest, DotHasEveryNodeEdgeAndMark) {
  ToyExecutor executor(Start());
  const HpnResult result = SurpriseRun(executor);
  ASSERT_TRUE(result.success) << result.reason;
  const std::string dot = PlanTreeToDot(result.tree);
  std::map<int, DotNode> nodes;
  std::vector<std::pair<int, int>> edges;
  ParseDot(dot, &nodes, &edges);
  ASSERT_EQ(nodes.size(), result.tree.nodes().size());
  ASSERT_EQ(edges.size(), result.tree.nodes().size() - 1);
  for (const auto& [from, to] : edges) EXPECT_EQ(result.tree.node(to).parent, from);
  EXPECT_EQ(nodes.at(0).label.rfind("GOAL\\n{At(a,3)}", 0), 0u) << nodes.at(0).label;

  // The executed primitives are numbered #1..#n in the order the simulator ran them.
  std::map<int, std::string> numbered;
  const std::regex number(R"re(^#(\d+) ([^\\]*)\\n)re");
  std::smatch match;
  for (const auto& [id, node] : nodes) {
    if (std::regex_search(node.label, match, number)) {
      numbered[std::stoi(match[1])] = match[2];
      EXPECT_NE(node.attributes.find("fillcolor=\"#cfe2ff\""), std::string::npos);
      EXPECT_NE(node.attributes.find("penwidth=2.5"), std::string::npos);
    }
  }
  ASSERT_EQ(numbered.size(), executor.log().size());
  int k = 1;
  for (const std::string& done : executor.log()) {
    std::string label = numbered.at(k++);
    label.erase(std::remove(label.begin(), label.end(), ' '), label.end());
    EXPECT_EQ(label, done);
  }

  // Skipped, replanned and refined nodes carry their marks.
  int skipped = 0;
  int replanned = 0;
  for (const PlanTreeNode& node : result.tree.nodes()) {
    const DotNode& drawn = nodes.at(node.id);
    EXPECT_NE(drawn.label.find(node.op == "GOAL" ? "GOAL" : node.op), std::string::npos);
    if (node.parent >= 0) {
      EXPECT_NE(drawn.label.find("level " + std::to_string(node.level) + "/" +
                                 std::to_string(node.max_level)),
                std::string::npos);
    }
    if (node.skipped) {
      ++skipped;
      EXPECT_NE(drawn.label.find("skipped"), std::string::npos);
      EXPECT_NE(drawn.attributes.find("dashed"), std::string::npos);
    }
    if (node.replanned) {
      ++replanned;
      EXPECT_NE(
          drawn.text.find("REPLANNED: the world is in no pre-image of the plan after Move(1)"),
          std::string::npos)
          << drawn.text;
      EXPECT_NE(drawn.attributes.find("peripheries=2"), std::string::npos);
    }
  }
  EXPECT_GT(skipped, 0);
  EXPECT_EQ(replanned, 1);
  // The plan made by the replan hangs under its parent with a "replan 1" edge.
  EXPECT_NE(dot.find("[label=\"replan 1\""), std::string::npos);
}

// Independent of FindOnPath: is there an executable `dot` in a PATH directory?
bool DotOnPath() {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return false;
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / "dot";
    std::error_code error;
    if (fs::is_regular_file(candidate, error) && access(candidate.c_str(), X_OK) == 0) return true;
  }
  return false;
}

TEST(PlanTreeTest, WritesDotAndRendersSvgWhenDotExists) {
  ToyExecutor executor(Start());
  const HpnResult result = SurpriseRun(executor);
  const fs::path dir = TempDir();
  const fs::path dot = dir / "plan_tree.dot";
  const fs::path svg = dir / "plan_tree.svg";
  ASSERT_TRUE(WritePlanTreeDot(result.tree, dot.string()).ok());
  EXPECT_EQ(ReadFile(dot), PlanTreeToDot(result.tree));
  const RenderResult rendered = RenderDotToSvg(dot.string(), svg.string());
  EXPECT_EQ(!FindOnPath("dot").empty(), DotOnPath());
  if (DotOnPath()) {
    ASSERT_TRUE(rendered.ok()) << rendered.message;
    const std::string text = ReadFile(svg);
    EXPECT_NE(text.find("<svg"), std::string::npos);
    EXPECT_NE(text.find("Place(a, 3)"), std::string::npos);
  } else {
    EXPECT_EQ(rendered.status, RenderStatus::kDotNotFound);
  }
  fs::remove_all(dir);
}

TEST(PlanTreeTest, ReportsMissingDotUnwritablePathsAndDotFailures) {
  const PlanTree tree("{G}");
  const fs::path dir = TempDir();
  const RenderResult unwritable =
      WritePlanTreeDot(tree, (dir / "no_such_dir" / "tree.dot").string());
  EXPECT_EQ(unwritable.status, RenderStatus::kCannotWrite);
  EXPECT_NE(unwritable.message.find("no_such_dir"), std::string::npos);

  const fs::path dot = dir / "tree.dot";
  ASSERT_TRUE(WritePlanTreeDot(tree, dot.string()).ok());
  const std::string saved_path = std::getenv("PATH") != nullptr ? std::getenv("PATH") : "";
  setenv("PATH", (dir / "empty").c_str(), 1);
  const RenderResult missing = RenderDotToSvg(dot.string(), (dir / "tree.svg").string());
  setenv("PATH", saved_path.c_str(), 1);
  EXPECT_EQ(missing.status, RenderStatus::kDotNotFound);
  EXPECT_FALSE(fs::exists(dir / "tree.svg"));
  EXPECT_STREQ(RenderStatusName(missing.status), "dot not found");

  if (DotOnPath()) {
    const fs::path bad = dir / "bad.dot";
    std::ofstream(bad) << "digraph { this is not dot";
    const RenderResult failed = RenderDotToSvg(bad.string(), (dir / "bad.svg").string());
    EXPECT_EQ(failed.status, RenderStatus::kDotFailed);
    EXPECT_NE(failed.message.find("syntax error"), std::string::npos) << failed.message;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pickplace::planning::hpn
