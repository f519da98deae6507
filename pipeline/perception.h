#pragma once

#include <optional>
#include <string>
#include <vector>

#include "pipeline/sensor_frame.h"
#include "segmentation/scene_segmenter.h"
#include "worldmodel/collision_map.h"
#include "worldmodel/world_model.h"

namespace pickplace::pipeline {

/// Parameters of the perception pipeline; printed in reports.
struct PerceptionParams {
  /// Crop: points outside this box of base_link (metres) are dropped before anything else.
  Eigen::Vector3d crop_min = {-0.5, -2.0, -0.2};
  Eigen::Vector3d crop_max = {3.0, 2.0, 2.2};
  /// Clouds with more points than this are thinned on input (every k-th row and column of an
  /// organized cloud, every k-th point otherwise; see ThinCloud), with a note saying so: time and
  /// memory stay bounded whatever the sensor sends. The stereo default is four 640 x 480 frames'
  /// worth, which keeps a 5-megapixel cloud's update near a second and its memory near 200 MB.
  std::size_t max_stereo_points = 4 * 640 * 480;
  std::size_t max_laser_points = 1'000'000;
  segmentation::SceneSegmenterParams segmenter;
  worldmodel::CollisionMapParams collision_map;
  /// A frame in which no table is found (a large hole in the stereo frame, the camera turned
  /// away) keeps the table and cabinet of the last frame that found them, with a note: they do
  /// not move while the base stands still, and without them their laser returns would become
  /// obstacles in the laser layer, the table top under every placement among them.
  bool keep_unseen_furniture = true;
};

/// Wall-clock time of each stage, milliseconds.
struct PerceptionTimings {
  double crop_ms = 0.0;
  double segmentation_ms = 0.0;
  double collision_map_ms = 0.0;
  double total_ms = 0.0;
};

/// One update's result.
struct PerceptionResult {
  worldmodel::WorldModel world;
  /// Its stereo_labels are per point of the stereo cloud as segmented: the input's, or the
  /// thinned one's when stereo_thinning > 1.
  segmentation::SceneSegmentation segmentation;
  PerceptionTimings timings;
  /// 1, or k when the stereo cloud was thinned to every k-th row and column (point).
  std::size_t stereo_thinning = 1;
};

/// The perception pipeline: crop -> filter -> segmentation -> collision map, in one call
/// (docs/architecture.md, "The loop"). Keeps the last frame's objects, so that an object that stays
/// put keeps its id (a frame-to-frame label: SegmentScene's `previous`), and the last laser sweep
/// so that a stereo-only frame still has a laser layer. Which object is which across views, picks
/// and places (object permanence) is not decided here but by pipeline::ObjectTracker, which takes
/// these labels only as the names of new objects. Non-copyable.
class Perception {
 public:
  explicit Perception(PerceptionParams params = {});
  Perception(const Perception&) = delete;
  Perception& operator=(const Perception&) = delete;

  /// Builds a new world model from a frame. Throws std::invalid_argument for an inconsistent
  /// cloud (see PointCloud::Validate); a frame without a table gives a world model without one
  /// and a note saying so, unless an earlier frame found one (keep_unseen_furniture).
  PerceptionResult Update(const SensorFrame& frame);

  const PerceptionParams& params() const { return params_; }

 private:
  PerceptionParams params_;
  std::vector<worldmodel::ObjectModel> previous_objects_;  ///< the last frame's, for the labels
  std::optional<worldmodel::TableModel> last_table_;
  std::optional<worldmodel::CabinetModel> last_cabinet_;
  std::optional<worldmodel::PointCloud> last_laser_;
  std::vector<Eigen::Vector3d> last_laser_base_;  ///< its kept points in base_link
  // Per-frame buffers, reused so that a stream of frames does not allocate them each time: the
  // cropped stereo cloud, and the kept stereo points followed by the laser's in base_link.
  worldmodel::PointCloud stereo_;
  std::vector<Eigen::Vector3d> points_base_;
  worldmodel::PointCloud thinned_;  ///< an oversized input, thinned
};

/// Keeps glibc from handing the per-frame buffers (several MB of clouds, samples and labels) back
/// to the kernel after each update, which otherwise makes every frame fault them in again: raises
/// the malloc mmap and trim thresholds (mallopt) for the whole process. Programs that run
/// Perception::Update on a stream of frames call it once at start (the pickplace command does);
/// perception_bench measures with and without it. Returns false where mallopt is unavailable.
bool TuneAllocatorForRepeatedFrames();

}  // namespace pickplace::pipeline
