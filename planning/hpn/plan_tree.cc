#include "planning/hpn/plan_tree.h"

#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <utility>

extern char** environ;

namespace pickplace::planning::hpn {
namespace {

constexpr std::size_t kLabelWidth = 44;

std::string Escape(const std::string& text) {
  std::string escaped;
  escaped.reserve(text.size());
  for (char c : text) {
    if (c == '"' || c == '\\') escaped += '\\';
    if (c == '\n') {
      escaped += "\\n";
      continue;
    }
    escaped += c;
  }
  return escaped;
}

// Breaks `text` into lines of about kLabelWidth characters, at spaces.
std::string Wrap(const std::string& text) {
  std::string wrapped;
  std::size_t line = 0;
  std::size_t i = 0;
  while (i < text.size()) {
    std::size_t next = text.find(' ', i);
    next = next == std::string::npos ? text.size() : next + 1;
    const std::string word = text.substr(i, next - i);
    if (line > 0 && line + word.size() > kLabelWidth) {
      while (!wrapped.empty() && wrapped.back() == ' ') wrapped.pop_back();
      wrapped += '\n';
      line = 0;
    }
    wrapped += word;
    line += word.size();
    i = next;
  }
  return wrapped;
}

std::string NodeLabel(const PlanTreeNode& node) {
  if (node.parent < 0) return "GOAL\n" + Wrap(node.goal);
  std::string label;
  if (node.exec_order > 0) label += "#" + std::to_string(node.exec_order) + " ";
  label += node.op + "\nlevel " + std::to_string(node.level) + "/" + std::to_string(node.max_level);
  if (node.primitive && node.level >= node.max_level) label += ", primitive";
  if (!node.goal.empty()) label += "\nfor " + Wrap(node.goal);
  if (node.skipped) label += "\nskipped: already holds";
  if (node.failed) label += "\nFAILED" + (node.note.empty() ? "" : ": " + Wrap(node.note));
  if (node.replanned) label += "\nREPLANNED" + (node.note.empty() ? "" : ": " + Wrap(node.note));
  if (node.abandoned) label += "\nabandoned";
  return label;
}

std::string NodeAttributes(const PlanTreeNode& node) {
  std::ostringstream out;
  std::string style = "rounded,filled";
  std::string fill = "white";
  std::string color = "black";
  std::string font = "black";
  double pen = 1.0;
  int peripheries = 1;
  if (node.parent < 0) {
    fill = "#fff2cc";
    pen = 2.0;
  } else if (node.primitive && node.level >= node.max_level) {
    fill = "#cfe2ff";
  } else if (node.primitive) {
    fill = "#eef4ff";
  }
  if (node.executed) pen = 2.5;
  if (node.skipped) {
    style += ",dashed";
    color = "gray50";
    font = "gray35";
  }
  if (node.abandoned) {
    style += ",dotted";
    color = "gray60";
    font = "gray45";
  }
  if (node.replanned) {
    color = "darkorange";
    peripheries = 2;
    pen = std::max(pen, 2.0);
  }
  if (node.failed) {
    color = "red";
    font = "red3";
    pen = std::max(pen, 2.0);
  }
  out << "label=\"" << Escape(NodeLabel(node)) << "\", style=\"" << style << "\", fillcolor=\""
      << fill << "\", color=\"" << color << "\", fontcolor=\"" << font << "\", penwidth=" << pen;
  if (peripheries > 1) out << ", peripheries=" << peripheries;
  std::string tooltip = "pre-image: " + node.pre_image;
  if (!node.abstraction.empty()) tooltip += "\nabstraction: " + node.abstraction;
  out << ", tooltip=\"" << Escape(tooltip) << "\"";
  return out.str();
}

}  // namespace

const char* PlanTreeEventKindName(PlanTreeEventKind kind) {
  switch (kind) {
    case PlanTreeEventKind::kPlanned:
      return "planned";
    case PlanTreeEventKind::kRefined:
      return "refined";
    case PlanTreeEventKind::kExecuted:
      return "executed";
    case PlanTreeEventKind::kSkipped:
      return "skipped";
    case PlanTreeEventKind::kFailed:
      return "failed";
    case PlanTreeEventKind::kReplanned:
      return "replanned";
  }
  return "unknown";
}

PlanTree::PlanTree(std::string goal) {
  PlanTreeNode root;
  root.op = "GOAL";
  root.goal = std::move(goal);
  nodes_.push_back(std::move(root));
}

int PlanTree::AddStep(int parent, PlanTreeNode node) {
  PlanTreeNode& up = nodes_.at(parent);
  node.id = static_cast<int>(nodes_.size());
  node.parent = parent;
  node.depth = up.depth + 1;
  node.children.clear();
  up.children.push_back(node.id);
  nodes_.push_back(std::move(node));
  return nodes_.back().id;
}

void PlanTree::Record(int node, PlanTreeEventKind kind, std::string detail) {
  PlanTreeNode& marked = nodes_.at(node);
  switch (kind) {
    case PlanTreeEventKind::kPlanned:
      break;
    case PlanTreeEventKind::kRefined:
      marked.refined = true;
      break;
    case PlanTreeEventKind::kExecuted:
      marked.executed = true;
      marked.exec_order = ++executed_count_;
      break;
    case PlanTreeEventKind::kSkipped:
      marked.skipped = true;
      break;
    case PlanTreeEventKind::kFailed:
      marked.failed = true;
      marked.note = detail;
      break;
    case PlanTreeEventKind::kReplanned:
      marked.replanned = true;
      if (marked.note.empty()) marked.note = detail;
      break;
  }
  events_.push_back(
      PlanTreeEvent{static_cast<int>(events_.size()) + 1, node, kind, std::move(detail)});
}

void PlanTree::MarkAbandoned(int node) { nodes_.at(node).abandoned = true; }

std::string PlanTreeToDot(const PlanTree& tree) {
  std::ostringstream out;
  out << "digraph plan_tree {\n"
      << "  graph [rankdir=TB, ordering=out, nodesep=0.25, ranksep=0.45, fontname=\"Helvetica\"];\n"
      << "  node [shape=box, fontname=\"Helvetica\", fontsize=10, margin=\"0.12,0.06\"];\n"
      << "  edge [arrowsize=0.6, color=\"gray30\", fontname=\"Helvetica\", fontsize=9];\n";
  for (const PlanTreeNode& node : tree.nodes()) {
    out << "  n" << node.id << " [" << NodeAttributes(node) << "];\n";
  }
  for (const PlanTreeNode& node : tree.nodes()) {
    for (int child : node.children) {
      const PlanTreeNode& down = tree.node(child);
      out << "  n" << node.id << " -> n" << child;
      if (down.attempt > 0) {
        out << " [label=\"replan " << down.attempt << "\", style=dashed, color=\"darkorange\"]";
      }
      out << ";\n";
    }
  }
  out << "}\n";
  return out.str();
}

const char* RenderStatusName(RenderStatus status) {
  switch (status) {
    case RenderStatus::kOk:
      return "ok";
    case RenderStatus::kCannotWrite:
      return "cannot write";
    case RenderStatus::kDotNotFound:
      return "dot not found";
    case RenderStatus::kDotFailed:
      return "dot failed";
  }
  return "unknown";
}

RenderResult WritePlanTreeDot(const PlanTree& tree, const std::string& dot_path) {
  std::ofstream file(dot_path);
  if (!file) return {RenderStatus::kCannotWrite, "cannot open " + dot_path + " for writing"};
  file << PlanTreeToDot(tree);
  file.close();
  if (!file) return {RenderStatus::kCannotWrite, "cannot write " + dot_path};
  return {};
}

std::string FindOnPath(const std::string& program) {
  if (program.empty()) return {};
  if (program.find('/') != std::string::npos) {
    return access(program.c_str(), X_OK) == 0 ? program : std::string();
  }
  const char* path = std::getenv("PATH");
  if (path == nullptr) return {};
  std::istringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) dir = ".";
    const std::string candidate = dir + "/" + program;
    struct stat info {};
    if (stat(candidate.c_str(), &info) == 0 && S_ISREG(info.st_mode) &&
        access(candidate.c_str(), X_OK) == 0) {
      return candidate;
    }
  }
  return {};
}

RenderResult RenderDotToSvg(const std::string& dot_path, const std::string& svg_path) {
  const std::string dot = FindOnPath("dot");
  if (dot.empty()) return {RenderStatus::kDotNotFound, "Graphviz 'dot' is not on PATH"};
  std::string arg0 = dot;
  std::string arg_format = "-Tsvg";
  std::string arg_out = "-o" + svg_path;
  std::string arg_in = dot_path;
  char* argv[] = {arg0.data(), arg_format.data(), arg_out.data(), arg_in.data(), nullptr};
  // dot's complaints go into the message, not onto our stderr.
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) return {RenderStatus::kDotFailed, "cannot create a pipe for dot"};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDERR_FILENO);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[1]);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, dot.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  close(pipe_fds[1]);
  std::string errors;
  if (spawned == 0) {
    char buffer[512];
    ssize_t n = 0;
    while ((n = read(pipe_fds[0], buffer, sizeof buffer)) != 0) {
      if (n < 0) {
        if (errno == EINTR) continue;
        break;
      }
      errors.append(buffer, static_cast<std::size_t>(n));
    }
  }
  close(pipe_fds[0]);
  if (spawned != 0) {
    return {RenderStatus::kDotFailed, "cannot run " + dot + ": " + std::strerror(spawned)};
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return {RenderStatus::kDotFailed, "waiting for dot failed"};
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    while (!errors.empty() && (errors.back() == '\n' || errors.back() == '\r')) errors.pop_back();
    return {RenderStatus::kDotFailed,
            dot + " failed on " + dot_path + (errors.empty() ? std::string() : ": " + errors)};
  }
  return {};
}

}  // namespace pickplace::planning::hpn
