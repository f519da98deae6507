#pragma once

#include <string>

#include "worldmodel/scene.h"
#include "worldmodel/scene_yaml.h"

namespace pickplace::drivers::sim {

inline worldmodel::Scene SwapScene() {
  return worldmodel::LoadScene(std::string(PICKPLACE_DATASETS_DIR) + "/scenes/swap.yaml");
}

/// Distance from a world point to the nearest true surface: the scene's solids and the floor.
inline double DistanceToSurface(const std::vector<worldmodel::Solid>& solids,
                                const Eigen::Vector3d& p_world, double floor_half_size) {
  double d = 1e9;
  for (const auto& s : solids)
    d = std::min(d, std::abs(worldmodel::SignedDistance(s.shape, p_world)));
  // Range noise may carry a point from the floor's very edge just past it.
  const double edge = floor_half_size + 0.1;
  if (std::abs(p_world.x()) <= edge && std::abs(p_world.y()) <= edge) {
    d = std::min(d, std::abs(p_world.z()));
  }
  return d;
}

}  // namespace pickplace::drivers::sim
