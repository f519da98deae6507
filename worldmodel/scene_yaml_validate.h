#pragma once

// The rules a scene must meet, for scenes from files (ParseScene, after parsing) and scenes built
// in code (ValidateScene) alike. Internal to worldmodel.

#include <string>

#include "worldmodel/scene.h"
#include "worldmodel/scene_yaml_text.h"

namespace pickplace::worldmodel::scene_yaml {

/// Checks `scene`; throws SceneError naming `origin`, the field and, when `marks` holds that
/// field or one enclosing it, the line it came from. `marks` may be null.
void Validate(const Scene& scene, const std::string& origin, const MarkMap* marks);

}  // namespace pickplace::worldmodel::scene_yaml
