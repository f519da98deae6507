#pragma once

#include <cstddef>

#include "worldmodel/point_cloud.h"

namespace pickplace::pipeline {

/// Thins a cloud to at most `max_points` by keeping every k-th row and column of an organized
/// cloud (which stays organized, with the same field of view) or every k-th point of an
/// unorganized one, with the smallest k that is enough. Pose, frame and stamp are kept. Returns
/// k (1: `out` is a copy). Throws std::invalid_argument when max_points is 0.
std::size_t ThinCloud(const worldmodel::PointCloud& cloud, std::size_t max_points,
                      worldmodel::PointCloud& out);

/// The opposite, for clouds of other resolutions with the same view (a 5-megapixel camera's from a
/// VGA recording): an organized cloud resampled to width x height. A pixel takes the bilinear mix
/// of its four source neighbours when they are finite and within 2 cm of each other (one
/// surface), else its nearest source pixel; colours come from the nearest pixel. Throws
/// std::invalid_argument for an unorganized cloud, one narrower or lower than 2 pixels, or a zero
/// size.
worldmodel::PointCloud ResampleOrganized(const worldmodel::PointCloud& cloud, std::uint32_t width,
                                         std::uint32_t height);

}  // namespace pickplace::pipeline
