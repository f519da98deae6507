#pragma once

#include <optional>
#include <string>
#include <vector>

#include "worldmodel/scene.h"
#include "worldmodel/world_model.h"

namespace pickplace::pipeline {

/// How far a world model is from the ground truth of a simulated scene, in metres. Used by the
/// tests and printed by `pickplace process` when a recording carries its scene.
struct SceneComparison {
  std::optional<double> table_height_error;  ///< |estimated - true| top height
  std::optional<double> front_edge_error;    ///< distance of the front edge line, along x
  struct Part {
    std::string id;
    double error;  ///< largest distance between corresponding faces of the two boxes
  };
  std::vector<Part> cabinet_parts;  ///< parts present in both
  struct Object {
    std::string true_id;
    std::string found_id;      ///< empty when no object was found near it
    double centre_error = -1;  ///< distance between centres
    bool same_shape = false;   ///< both cylinders or both boxes
  };
  std::vector<Object> objects;  ///< every movable object of the scene
};

/// Compares a world model (base_link) with the scene it was perceived in (world frame, with the
/// robot's base pose). Objects are matched to the nearest found centre within 0.1 m.
SceneComparison CompareWithScene(const worldmodel::WorldModel& world,
                                 const worldmodel::Scene& scene);

}  // namespace pickplace::pipeline
