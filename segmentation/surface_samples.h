#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "worldmodel/colour.h"
#include "worldmodel/point_cloud.h"

namespace pickplace::segmentation {

/// How noisy the sensor is and how far apart neighbouring samples may be on one surface. Depth
/// noise of triangulating sensors (Kinect, stereo) grows with the square of the range
/// (Khoshelham & Elberink 2012), so every distance threshold here is range dependent.
struct NoiseModel {
  /// Standard deviation of the range noise at 1 m (metres); scaled by range^2.
  double sigma_at_1m_m = 0.0015;
  /// Neighbouring samples are on one surface when they are closer than this many sample spacings
  /// (4: a surface seen up to ~76 degrees from head-on) plus three noise deviations.
  double max_jump_spacings = 4.0;

  double Sigma(double range_m) const { return sigma_at_1m_m * range_m * range_m; }
};

/// Parameters of the sampling stage.
struct SamplingParams {
  /// Organized clouds: one sample per grid_stride x grid_stride pixel block (>= 1).
  int grid_stride = 2;
  /// Organized clouds: half size (in samples) of the box over which normals are averaged; it
  /// shrinks near depth discontinuities so that normals never mix two surfaces (the idea of PCL's
  /// IntegralImageNormalEstimation with its depth-change map, Holzer et al. 2012).
  int normal_radius = 3;
  /// Unorganized clouds: voxel size of the sampling grid (metres).
  double voxel_size_m = 0.005;
  /// Unorganized clouds: radius of the neighbourhood a normal is fitted to (metres).
  double normal_radius_m = 0.015;
  NoiseModel noise;
};

/// The representation every segmentation stage works on: a sub-sampled set of surface samples
/// (grid cells of an organized cloud, voxels of an unorganized one) with positions, normals,
/// colours and a graph of neighbouring samples that lie on one surface. Positions are in the
/// cloud's sensor frame, where the sensor sits at the origin.
struct SurfaceSamples {
  bool organized = false;
  /// Organized: the sample grid (sample index = row * grid_width + column); unorganized: 0.
  int grid_width = 0;
  int grid_height = 0;
  int stride = 1;
  /// Sample spacing per metre of range: the lateral distance between neighbouring samples at
  /// range r is r * spacing_per_m (organized: measured from the pixel rays; unorganized: 0, the
  /// voxel size applies instead).
  double spacing_per_m = 0.0;
  double voxel_size_m = 0.0;

  std::vector<std::uint8_t> valid;         ///< 1 where the sample has a finite position
  std::vector<Eigen::Vector3f> position;   ///< sensor frame, metres (NaN when invalid)
  std::vector<Eigen::Vector3f> normal;     ///< unit, facing the sensor; NaN when unknown
  std::vector<worldmodel::Rgb> colour;     ///< mean colour (grey when the cloud has none)
  std::vector<float> range;                ///< |position|, metres
  std::vector<std::uint32_t> point_count;  ///< input points that fell into the sample
  /// Pairs of neighbouring samples on one surface (4-neighbours of the grid without a depth
  /// discontinuity; voxels within 1.8 voxel sizes), each pair once, first < second.
  std::vector<std::array<std::uint32_t, 2>> edges;
  /// Per input point: its sample, or -1 for a non-finite point.
  std::vector<std::int32_t> sample_of_point;

  std::size_t size() const { return position.size(); }
  /// Largest distance (metres) between neighbouring samples on one surface at this range.
  double MaxJump(double range_m, const NoiseModel& noise) const {
    return noise.max_jump_spacings * Spacing(range_m) + 3.0 * noise.Sigma(range_m);
  }
  /// Lateral distance between neighbouring samples at this range (metres).
  double Spacing(double range_m) const {
    return organized ? range_m * spacing_per_m : voxel_size_m;
  }
};

/// Samples a cloud (organized or not). Throws std::invalid_argument for an inconsistent cloud
/// (see PointCloud::Validate) or invalid parameters. An empty or all-NaN cloud gives samples
/// that are all invalid (or none).
SurfaceSamples SampleSurface(const worldmodel::PointCloud& cloud, const SamplingParams& params);

}  // namespace pickplace::segmentation
