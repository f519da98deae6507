#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "worldmodel/colour.h"

namespace pickplace::worldmodel {

/// A sensor's point cloud, in the sensor's own frame, with that frame's pose in base_link.
/// Organized clouds (height > 1) keep one point per pixel, row-major, NaN where the sensor had no
/// return; unorganized clouds have height 1. Colours are either empty or one per point.
/// The project's cloud type: PCL types stay behind drivers/pcd.
struct PointCloud {
  std::uint32_t width = 0;
  std::uint32_t height = 1;
  std::vector<Eigen::Vector3f> points;  ///< p_sensor, metres
  std::vector<Rgb> colours;
  /// X_base_sensor: applying it to a point gives base_link coordinates (the PCD VIEWPOINT).
  Eigen::Isometry3d X_base_sensor = Eigen::Isometry3d::Identity();
  std::string frame_id;  ///< the sensor frame's name, e.g. "narrow_stereo_optical_frame"
  double stamp_s = 0.0;  ///< acquisition time, seconds

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool organized() const { return height > 1; }
  bool has_colours() const { return !colours.empty(); }

  /// Number of points with all coordinates finite.
  std::size_t CountFinite() const;

  /// The point i in base_link.
  Eigen::Vector3d PointInBase(std::size_t i) const {
    return X_base_sensor * points[i].cast<double>();
  }

  /// Throws std::invalid_argument when width * height != size, colours are neither empty nor
  /// one per point, or the pose is not a finite rigid transform.
  void Validate() const;
};

}  // namespace pickplace::worldmodel
