#pragma once

#include <cstdint>
#include <vector>

#include "worldmodel/point_cloud.h"

namespace pickplace::drivers::sim {

/// Truth labels of a simulated point: which solid the ray hit.
inline constexpr int kNoReturn = -2;  ///< the sensor returned nothing (NaN point)
inline constexpr int kFloorHit = -1;  ///< the floor

/// A simulated cloud with its ground truth, point by point. Only tests and evaluation read the
/// truth; the perception pipeline sees `cloud` alone.
struct SimulatedCloud {
  worldmodel::PointCloud cloud;
  /// Per point: index of the solid hit (into the Raycaster's solids), kFloorHit or kNoReturn.
  std::vector<int> truth_solid;
  /// Per point: 1 for a stray stereo point floating above the table (not on any surface).
  std::vector<std::uint8_t> truth_stray;
  /// Depth-noise standard deviation the sensor model used for each point (metres, along the
  /// ray); 0 for no return.
  std::vector<float> noise_sigma_m;
};

}  // namespace pickplace::drivers::sim
