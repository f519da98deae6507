#pragma once

#include <stdexcept>
#include <string>

#include "worldmodel/scene.h"

namespace pickplace::worldmodel {

/// A scene file that cannot be used. The message names the file, the field (a path such as
/// `objects[1].size`) and what was expected.
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Reads a scene file (format: docs/scene_format.md). Throws SceneError on a missing file, bad
/// YAML, a missing field, a wrong type, a negative or zero size, an unknown shape, a duplicate id,
/// a non-finite number, or solids that interpenetrate by more than 1 mm (resting contact is fine).
Scene LoadScene(const std::string& path);

/// Parses scene YAML text; `origin` names the source in error messages.
Scene ParseScene(const std::string& yaml_text, const std::string& origin);

/// Checks a scene built in code by the same rules LoadScene applies; throws SceneError.
void ValidateScene(const Scene& scene, const std::string& origin);

/// Writes a scene as YAML that LoadScene reads back to the same scene (poses to 1e-9).
/// Throws SceneError when the file cannot be written.
void SaveScene(const Scene& scene, const std::string& path);

/// The YAML text SaveScene writes.
std::string SceneToYaml(const Scene& scene);

}  // namespace pickplace::worldmodel
