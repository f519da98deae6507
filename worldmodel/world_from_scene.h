#pragma once

#include "worldmodel/collision_map.h"
#include "worldmodel/scene.h"
#include "worldmodel/world_model.h"

namespace pickplace::worldmodel {

/// The world model a perfect perception would build from a scene, in base_link: the table top,
/// the cabinet parts (all marked measured), every object (round ones with their cylinder, each
/// standing on the table or the shelf under it), and a collision map holding just those known
/// objects (no stereo or laser layer; table legs and the floor are left out, they lie below the
/// table top and the arm works above it). For tests, `plan-motion --truth`, and for comparing
/// what perception found. Regions are not part of a world model: see RegionsInBase.
WorldModel WorldModelFromScene(const Scene& scene, const CollisionMapParams& params = {});

/// The scene's regions moved into base_link.
std::vector<Region> RegionsInBase(const Scene& scene);

}  // namespace pickplace::worldmodel
