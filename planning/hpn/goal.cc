#include "planning/hpn/goal.h"

#include <algorithm>
#include <ostream>

namespace pickplace::planning::hpn {

Goal::Goal(std::initializer_list<Fluent> fluents) : Goal(std::vector<Fluent>(fluents)) {}

Goal::Goal(std::vector<Fluent> fluents) {
  std::sort(fluents.begin(), fluents.end());
  fluents.erase(std::unique(fluents.begin(), fluents.end()), fluents.end());
  // Drop members entailed by another; of two equivalent members keep the first in name order.
  const std::size_t n = fluents.size();
  std::vector<bool> dropped(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n && !dropped[i]; ++j) {
      if (j == i || dropped[j] || !fluents[j].Entails(fluents[i])) continue;
      if (j < i || !fluents[i].Entails(fluents[j])) dropped[i] = true;
    }
  }
  fluents_.reserve(n);
  std::size_t hash = 0xcbf29ce484222325ULL;
  for (std::size_t i = 0; i < n; ++i) {
    if (dropped[i]) continue;
    fluents_.push_back(fluents[i]);
    hash = (hash ^ fluents[i].Hash()) * 0x100000001b3ULL;
  }
  hash_ = hash;
}

bool Goal::Holds(const World& world) const {
  return std::all_of(fluents_.begin(), fluents_.end(),
                     [&](const Fluent& f) { return f.Holds(world); });
}

bool Goal::Contains(const Fluent& fluent) const {
  return std::binary_search(fluents_.begin(), fluents_.end(), fluent);
}

bool Goal::Entails(const Fluent& fluent) const {
  return std::any_of(fluents_.begin(), fluents_.end(),
                     [&](const Fluent& f) { return f.Entails(fluent); });
}

bool Goal::Entails(const Goal& other) const {
  return std::all_of(other.fluents_.begin(), other.fluents_.end(),
                     [&](const Fluent& f) { return Entails(f); });
}

std::optional<std::pair<Fluent, Fluent>> Goal::FindContradiction() const {
  for (std::size_t i = 0; i < fluents_.size(); ++i) {
    for (std::size_t j = i + 1; j < fluents_.size(); ++j) {
      if (fluents_[i].Contradicts(fluents_[j])) return std::make_pair(fluents_[i], fluents_[j]);
    }
  }
  return std::nullopt;
}

Goal Goal::And(const Goal& other) const {
  std::vector<Fluent> all = fluents_;
  all.insert(all.end(), other.fluents_.begin(), other.fluents_.end());
  return Goal(std::move(all));
}

std::string Goal::Name() const {
  std::string name = "{";
  for (std::size_t i = 0; i < fluents_.size(); ++i) {
    if (i > 0) name += ", ";
    name += fluents_[i].Name();
  }
  return name + "}";
}

std::ostream& operator<<(std::ostream& out, const Goal& goal) { return out << goal.Name(); }

}  // namespace pickplace::planning::hpn
