#pragma once

// The parameter profile: every tuned value of the robot's side of pickplace (perception, the
// collision map, object identity, motion, the domain, HPN) in one place. Its compiled defaults are
// the tuned values; a YAML file (`--params FILE`) overrides any of them, unknown keys and values of
// the wrong type are rejected as in scene files, and every report records the profile it ran
// with. The simulated world (sensor noise, faults) is not part of it: that is the scene's and the
// simulator's.

#include <string>

#include "executive/json_writer.h"
#include "executive/primitive_runner.h"
#include "planning/hpn/hpn.h"
#include "planning/motion/pick_place.h"
#include "planning/pickplace/domain.h"

namespace pickplace::executive {

/// Every tuned parameter, by stage.
struct Profile {
  /// Perception (crop, thinning, segmentation, the collision map) and object identity.
  PrimitiveRunnerParams runner;
  /// The domain, its motions included (domain.motion: the YAML group `motion`).
  planning::pickplace::DomainParams domain;
  planning::hpn::HpnParams hpn;
  /// Where the overrides came from ("" for the compiled defaults).
  std::string source;
};

/// The compiled defaults: the tuned values.
Profile DefaultProfile();

/// The defaults with the overrides of the YAML text `yaml` (named `source` in errors). Throws
/// std::invalid_argument naming the source, the key path and what was expected, for a document
/// that is not a mapping, an unknown key, or a value of the wrong type or out of range.
Profile ProfileFromYaml(const std::string& yaml, const std::string& source);

/// ProfileFromYaml of the file at `path`. Throws std::invalid_argument as ProfileFromYaml, and
/// for a file that cannot be read.
Profile LoadProfile(const std::string& path);

/// The profile as YAML, every key with its value (what `pickplace params` prints; a file to
/// start from).
std::string ProfileYaml(const Profile& profile);

/// Writes the profile as the JSON object `key` (every key with its value, and "source").
void WriteProfileJson(JsonWriter& j, const char* key, const Profile& profile);

}  // namespace pickplace::executive
