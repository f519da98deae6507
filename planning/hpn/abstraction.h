#pragma once

#include <map>
#include <string>

namespace pickplace::planning::hpn {

/// An abstraction level α in the sense of HPN (Kaelbling & Lozano-Pérez, ICRA 2011): the level
/// at which each operator instance is planned, by its key (Operator::Key(), e.g. "Pick(thing0)").
/// Every instance starts at level 0; refining a step raises its own instance by one
/// (NextLevel(α, ω)), and the refined plan, its own refinements included, inherit that.
class Abstraction {
 public:
  /// The level of the instance `key`: 0 unless raised.
  int LevelOf(const std::string& key) const;
  /// α with `key` at `level` + 1: the abstraction a step of instance `key`, planned at `level`,
  /// is refined at.
  Abstraction Next(const std::string& key, int level) const;
  /// Every raised instance and its level.
  const std::map<std::string, int>& levels() const { return levels_; }
  /// "{Pick(a): 1, Place(a, 3): 2}"; "{}" at the top.
  std::string Describe() const;

 private:
  std::map<std::string, int> levels_;
};

}  // namespace pickplace::planning::hpn
