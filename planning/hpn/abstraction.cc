#include "planning/hpn/abstraction.h"

namespace pickplace::planning::hpn {

int Abstraction::LevelOf(const std::string& key) const {
  const auto it = levels_.find(key);
  return it == levels_.end() ? 0 : it->second;
}

Abstraction Abstraction::Next(const std::string& key, int level) const {
  Abstraction next = *this;
  next.levels_[key] = level + 1;
  return next;
}

std::string Abstraction::Describe() const {
  std::string text = "{";
  bool first = true;
  for (const auto& [key, level] : levels_) {
    if (!first) text += ", ";
    first = false;
    text += key + ": " + std::to_string(level);
  }
  return text + "}";
}

}  // namespace pickplace::planning::hpn
