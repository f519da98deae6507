#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "segmentation/object_segmenter.h"
#include "segmentation/object_shape.h"
#include "segmentation/surface_samples.h"
#include "segmentation/table_finder.h"
#include "worldmodel/colour.h"
#include "worldmodel/point_cloud.h"

namespace pickplace::segmentation {

/// Per-point labels of a segmentation.
inline constexpr std::uint32_t kUnassignedLabel = 0;
inline constexpr std::uint32_t kTableLabel = 1;
inline constexpr std::uint32_t kFirstObjectLabel = 2;

/// Everything the tabletop segmentation can be tuned with; the defaults are for Kinect-class
/// and stereo 640 x 480 clouds of table tops at 0.5-2 m.
struct SegmentationParams {
  WorkFrame frame = WorkFrame::kSensor;
  SamplingParams sampling;
  TableFinderParams table;
  ObjectSegmenterParams objects;
  ShapeParams shapes;
  /// Segment, SegmentOnTable (without samples): an organized cloud of more points than this is
  /// sampled k times more coarsely (grid_stride x k, the smallest k that brings it down to this
  /// size's sample count), and the point counts of `objects` (convexity.min_segment_points,
  /// filter.min_points, appendages.max_points) grow by k^2 to match, with a note: a 5-megapixel
  /// cloud segments like a VGA one of the same view, in bounded time, and every input point is
  /// still labelled. 0 disables.
  std::size_t max_organized_points = 4 * 640 * 480;

  /// Throws std::invalid_argument when a value is out of range.
  void Validate() const;
};

/// One object on the table.
struct SegmentedObject {
  std::uint32_t label = kFirstObjectLabel;             ///< its label in SegmentationResult::labels
  std::vector<std::uint32_t> indices;                  ///< its input points
  ObjectShape shape;                                   ///< work frame
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< of its points, work frame
  double top_height_m = 0.0;                           ///< above the table
  worldmodel::Rgb mean_colour;
};

enum class SegmentationStatus {
  kOk,             ///< a table was found (possibly with no objects on it)
  kNoValidPoints,  ///< empty cloud, or no finite point
  kNoTable,        ///< no supporting plane in view
};

/// "ok", "no valid points", "no table".
std::string SegmentationStatusName(SegmentationStatus status);

/// Wall-clock time of each stage (milliseconds, one thread).
struct SegmentationTimings {
  double sampling_ms = 0.0;  ///< grid or voxel samples, normals, neighbour graph
  double table_ms = 0.0;     ///< plane RANSAC, refit, extent
  double objects_ms = 0.0;   ///< pieces, convexity, occlusion joins
  double labels_ms = 0.0;    ///< per-point labels at full resolution
  double shapes_ms = 0.0;    ///< boxes and cylinders
  double total_ms = 0.0;
};

/// The result of segmenting a cloud.
struct SegmentationResult {
  SegmentationStatus status = SegmentationStatus::kNoValidPoints;
  std::optional<Table> table;  ///< when status == kOk
  std::vector<SegmentedObject> objects;
  /// One label per input point, same order: kUnassignedLabel, kTableLabel, or the object's label
  /// (kFirstObjectLabel + its index in `objects`).
  std::vector<std::uint32_t> labels;
  /// With params.objects.report_parts: the same points labelled by part (kFirstObjectLabel + the
  /// part's index), the convex segments before the joins that make objects of them (a mug and
  /// its handle are two parts of one object). Empty otherwise.
  std::vector<std::uint32_t> part_labels;
  SegmentationTimings timings;
  ObjectSamples diagnostics;       ///< sample-level object ids and counts (pieces, joins)
  std::vector<std::string> notes;  ///< how the input was handled (coarser sampling), for people
};

/// Segments a cloud (organized or not) into the table and the objects on it: finds the table
/// (see FindTable), then the objects above it, labels every point and fits each object's shape.
/// Works in params.frame; with params.table.up it takes that as up, otherwise up is the normal of
/// the dominant plane, turned towards the sensor. Deterministic. Throws std::invalid_argument for
/// an inconsistent cloud or invalid parameters; no points or no table give a status.
SegmentationResult Segment(const worldmodel::PointCloud& cloud,
                           const SegmentationParams& params = {});

/// Segments the objects standing on a table that is already known (e.g. chosen among several
/// planes by the robot-frame logic), given in params.frame. Throws as Segment.
SegmentationResult SegmentOnTable(const worldmodel::PointCloud& cloud, const Table& table,
                                  const SegmentationParams& params = {});

/// As above, on surface samples already taken from `cloud` with params.sampling (so that a
/// caller that searched the samples for planes does not sample twice). Throws
/// std::invalid_argument when the samples do not belong to the cloud, or as above.
SegmentationResult SegmentOnTable(const worldmodel::PointCloud& cloud,
                                  const SurfaceSamples& samples, const Table& table,
                                  const SegmentationParams& params = {});

}  // namespace pickplace::segmentation
