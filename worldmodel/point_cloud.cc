#include "worldmodel/point_cloud.h"

#include <stdexcept>

#include "worldmodel/pose.h"

namespace pickplace::worldmodel {

std::size_t PointCloud::CountFinite() const {
  std::size_t n = 0;
  for (const auto& p : points) n += p.allFinite() ? 1 : 0;
  return n;
}

void PointCloud::Validate() const {
  if (static_cast<std::size_t>(width) * height != points.size()) {
    throw std::invalid_argument("point cloud: width " + std::to_string(width) + " x height " +
                                std::to_string(height) + " does not match its " +
                                std::to_string(points.size()) + " points");
  }
  if (!colours.empty() && colours.size() != points.size()) {
    throw std::invalid_argument("point cloud: " + std::to_string(colours.size()) + " colours for " +
                                std::to_string(points.size()) + " points");
  }
  if (!IsRigidTransform(X_base_sensor, 1e-4)) {
    throw std::invalid_argument("point cloud: sensor pose is not a finite rigid transform");
  }
}

}  // namespace pickplace::worldmodel
