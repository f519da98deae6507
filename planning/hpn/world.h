#pragma once

#include <stdexcept>
#include <string>
#include <typeinfo>

namespace pickplace::planning::hpn {

/// The world state as the engine sees it: an opaque value that fluents and suggestors read. A
/// domain derives its own state from it (for the pickplace domain: the perceived world model
/// plus its overlap caches) and reads it back with WorldAs<T>(). The engine never copies a world;
/// the Executor owns the current one.
class World {
 public:
  virtual ~World() = default;

  /// A one-line description for progress messages and reports; empty by default.
  virtual std::string Describe() const { return {}; }

 protected:
  World() = default;
  World(const World&) = default;
  World& operator=(const World&) = default;
};

/// `world` as the domain's own type T. Throws std::invalid_argument when it is not a T (a fluent
/// or suggestor of one domain asked about another domain's world: a programming error).
template <class T>
const T& WorldAs(const World& world) {
  const T* typed = dynamic_cast<const T*>(&world);
  if (typed == nullptr) {
    throw std::invalid_argument(
        std::string("hpn::WorldAs: the world is not of the domain's type ") + typeid(T).name());
  }
  return *typed;
}

}  // namespace pickplace::planning::hpn
