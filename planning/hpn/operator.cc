#include "planning/hpn/operator.h"

#include <memory>

namespace pickplace::planning::hpn {
namespace {

std::string CallText(const std::string& name, const std::vector<std::string>& args) {
  std::string text = name + "(";
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (i > 0) text += ", ";
    text += args[i];
  }
  return text + ")";
}

}  // namespace

void Bindings::Add(std::string suggestor, Candidate candidate) {
  entries_.emplace_back(std::move(suggestor), std::move(candidate));
}

const Candidate* Bindings::Find(const std::string& suggestor) const {
  for (const auto& [name, candidate] : entries_) {
    if (name == suggestor) return &candidate;
  }
  return nullptr;
}

double Bindings::Cost() const {
  double cost = 0.0;
  for (const auto& entry : entries_) cost += entry.second.cost;
  return cost;
}

std::string Bindings::Describe() const {
  std::string text;
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    if (i > 0) text += ", ";
    text += entries_[i].second.label;
  }
  return text;
}

CandidateStream StreamOf(std::vector<Candidate> candidates) {
  auto list = std::make_shared<std::vector<Candidate>>(std::move(candidates));
  auto next = std::make_shared<std::size_t>(0);
  return [list, next]() -> std::optional<Candidate> {
    if (*next >= list->size()) return std::nullopt;
    return (*list)[(*next)++];
  };
}

std::string Primitive::Describe() const {
  std::string text = CallText(name, args);
  if (!bindings.empty()) text += " [" + bindings.Describe() + "]";
  return text;
}

std::string Operator::Key() const { return CallText(name, args); }

std::string OperatorInstance::Label() const {
  std::string label = Name();
  if (!bindings.empty()) label += " [" + bindings.Describe() + "]";
  return label;
}

Primitive OperatorInstance::MakePrimitive() const {
  if (!IsPrimitive()) {
    throw std::logic_error("hpn::OperatorInstance::MakePrimitive: " + Name() + " is abstract");
  }
  Primitive primitive;
  primitive.name = op->primitive;
  primitive.args = op->primitive_args.empty() ? op->args : op->primitive_args;
  primitive.bindings = bindings;
  return primitive;
}

}  // namespace pickplace::planning::hpn
