#pragma once

#include <string>

#include "planning/hpn/operator.h"
#include "planning/hpn/world.h"

namespace pickplace::planning::hpn {

/// What executing one primitive came to.
struct ExecutionResult {
  bool success = true;  ///< false when the robot (or simulator) could not carry it out
  std::string message;  ///< why not, or anything worth reporting
};

/// The engine's only way to the world (docs/architecture.md, "The loop"): execute a primitive, then
/// hand back the re-perceived world. apps/ wires it to a drivers::Robot followed by
/// pipeline::Perception. The executor owns the current world.
class Executor {
 public:
  virtual ~Executor() = default;

  /// The current world, as last perceived. The reference stays valid until the next Execute.
  virtual const World& CurrentWorld() const = 0;

  /// Executes `primitive` and re-perceives, so that CurrentWorld() is the world after it (which
  /// may differ from what the planner expected). An expected failure (an unreachable pose, a
  /// dropped object) is reported in the result, not thrown.
  virtual ExecutionResult Execute(const Primitive& primitive) = 0;

 protected:
  Executor() = default;
  Executor(const Executor&) = default;
  Executor& operator=(const Executor&) = default;
};

}  // namespace pickplace::planning::hpn
