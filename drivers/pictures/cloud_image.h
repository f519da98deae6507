#pragma once

#include <stdexcept>
#include <string>

#include "worldmodel/point_cloud.h"

namespace pickplace::drivers {

/// A picture that cannot be written.
class PictureError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Writes an organized cloud side by side as a PNG: its colours as the camera saw them (left)
/// and its depth, near bright to far dark (right); pixels without a point are black.
/// Throws std::invalid_argument for an unorganized cloud, PictureError when the file cannot be
/// written.
void WriteCameraPicture(const worldmodel::PointCloud& organized, const std::string& path);

}  // namespace pickplace::drivers
