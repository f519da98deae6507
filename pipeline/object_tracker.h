#pragma once

#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "worldmodel/point_cloud.h"
#include "worldmodel/robot/pr2_model.h"
#include "worldmodel/world_model.h"

namespace pickplace::pipeline {

/// Parameters of the object tracker; printed in reports.
struct ObjectTrackerParams {
  /// A perceived object within this distance of a known object (seen before, or believed where
  /// the robot set it down) is that object and keeps its id, metres; nearest pairs first, a known
  /// object of the other kind (round or not) counting kind_mismatch_m farther.
  double placed_match_distance_m = 0.05;
  double kind_mismatch_m = 0.03;
  /// An object that slipped from the gripper fell somewhere under the lift: the object perceived
  /// nearest where it was picked, within this distance, is it (metres).
  double slipped_match_distance_m = 0.15;
  /// Objects the camera cannot see now (outside its view) are remembered where they were last
  /// seen, rather than forgotten.
  bool remember_unseen = true;
  /// Pixels of margin inside the image for an object's centre to count as in view.
  double view_margin_px = 20.0;
  /// A known object whose centre projects into a window of this half size (pixels) without a
  /// single stereo return lies in a hole of the frame: it is remembered, not forgotten.
  int hole_window_px = 8;
};

/// What the tracker believes of an object now. There is no state for an object seen by one
/// sensor only: objects are found in the stereo frame alone, the laser does not confirm them.
enum class TrackState {
  kSeen,        ///< perceived in the last frame
  kRemembered,  ///< not perceived: out of the camera's view, or in a hole of the stereo frame
  kSetDown,     ///< believed where a place set it down, not seen since
  kSlipped,     ///< slipped from the gripper, believed where it was picked, not seen since
  kHeld,        ///< in the gripper (picked): not in the world model
  kLost,        ///< not seen where it was believed to be; takes its id back when seen again
};

/// "seen", "remembered", "set down", "slipped", "held", "lost".
const char* TrackStateName(TrackState state);

/// One object the tracker knows, by its id.
struct TrackedObject {
  worldmodel::ObjectModel model;  ///< where it is believed to be, base_link
  TrackState state = TrackState::kSeen;
  /// The note of its last transition (empty while seen): why it is remembered, slipped or lost.
  std::string note;
  /// Set down by a place and not seen since (kept while it is remembered, held or lost): grown
  /// in the collision map by the runner (PrimitiveRunnerParams::set_down_margin_m).
  bool set_down = false;
  /// Slipped from the gripper and not seen since: frames tracked since the slip. Its match
  /// distance is slipped_match_distance_m.
  std::optional<int> frames_since_slip;
};

/// What one frame did: the notes to add to the world model, in order, and what changed against
/// the detections (a collision map built from those needs rebuilding).
struct TrackResult {
  std::vector<std::string> notes;
  bool renamed = false;     ///< an id changed, or a piece was dropped
  bool remembered = false;  ///< objects not perceived were added
  bool dropped = false;     ///< a split piece was dropped (DropSplitPieces)
  /// Ids of the resulting objects believed where a place set them down (TrackedObject::set_down).
  std::set<std::string> set_down;
};

/// The frame a detection list came from, as the tracker needs it.
struct TrackerView {
  TrackerView(const worldmodel::PointCloud& stereo_frame, std::string looked_at_id = {},
              worldmodel::NarrowStereoIntrinsics camera_model = {})
      : stereo(stereo_frame), looked_at(std::move(looked_at_id)), camera(camera_model) {}

  /// The stereo frame: its X_base_sensor is the camera pose for the in-view test, its grid the
  /// hole test's (an unorganized cloud has no holes).
  const worldmodel::PointCloud& stereo;
  /// The object the frame looked at (a LookPrimitive), else empty: a set-down object not seen is
  /// only given up by a frame that looked at it.
  std::string looked_at;
  worldmodel::NarrowStereoIntrinsics camera;  ///< the camera's model
};

/// True when `p_base` projects into the camera's image (X_base_camera its pose, `camera` its
/// model) at least `margin_px` inside its border and at least 0.3 m in front of it.
bool InCameraView(const Eigen::Vector3d& p_base, const Eigen::Isometry3d& X_base_camera,
                  const worldmodel::NarrowStereoIntrinsics& camera, double margin_px);

/// True when the organized stereo frame has no return at all in the window of half size
/// `window_px` around where `p_base` projects (a hole): the camera did not see that place. False
/// for an unorganized cloud, or a point behind the camera or outside the image.
bool InStereoHole(const worldmodel::PointCloud& stereo, const Eigen::Vector3d& p_base,
                  const worldmodel::NarrowStereoIntrinsics& camera, int window_px);

/// Perception's split pieces: of `objects` (one frame's detections; match[i] the index into
/// `known` of the known object detection i was found again as, or -1 for a new one), removes each
/// new one whose centre lies inside the box of one found again (two solids cannot stand one inside
/// the other: the segmentation split it off), and its entry of `match`. Returns a note for each
/// ("an object seen with its centre inside thing1 is taken as part of it").
std::vector<std::string> DropSplitPieces(std::vector<worldmodel::ObjectModel>& objects,
                                         std::vector<int>& match,
                                         const std::vector<worldmodel::ObjectModel>& known);

/// Object identity and permanence: which perceived object is which, and what became of the known
/// ones not perceived. Each frame's detections (Perception's objects, whose ids are its
/// frame-to-frame labels) are matched to the known objects; a match keeps the known id, a new
/// object keeps its label unless that id was ever handed out (then it gets the smallest
/// thing<N> never handed out). A known object not perceived is remembered where it was when the
/// camera could not see it (out of view, in a hole, set down and not looked at, just slipped),
/// else lost; a lost one perceived again takes its id back, so that the objects a goal names
/// keep their names through a frame that missed them. What the robot did comes in as events
/// (Picked, Slipped, SetDown): the tracker knows nothing of the robot. Thread-safe (every call
/// takes one mutex): the live node tracks its frames on its processing thread while the
/// primitive runner tracks the robot's on the planning thread. Non-copyable.
class ObjectTracker {
 public:
  explicit ObjectTracker(ObjectTrackerParams params = {});
  ObjectTracker(const ObjectTracker&) = delete;
  ObjectTracker& operator=(const ObjectTracker&) = delete;

  /// Tracks one frame: renames `objects` (its detections, base_link) to the known ids, drops
  /// split pieces and appends the remembered objects; the result's notes say what happened.
  TrackResult Track(std::vector<worldmodel::ObjectModel>& objects, const TrackerView& view);

  /// The gripper holds `id` now: it leaves the world (kHeld) until SetDown.
  void Picked(const std::string& id);
  /// `id` slipped from the gripper in a pick: believed where it was picked (kSlipped) until a
  /// frame sees it near there, or sees the place without it. Returns the note that says so.
  std::string Slipped(const std::string& id);
  /// A place set the held object down: `placed` is its model where the place put it (kSetDown).
  void SetDown(const worldmodel::ObjectModel& placed);
  /// Forgets everything (the live node's reset).
  void Reset();

  /// The objects of the world model now (seen, remembered, set down, slipped), in order.
  std::vector<worldmodel::ObjectModel> objects() const;
  /// Every tracked object: those of the world, then the lost, then the held.
  std::vector<TrackedObject> tracks() const;
  /// The lost objects with the note that says why, by id.
  std::map<std::string, std::string> lost() const;
  const ObjectTrackerParams& params() const { return params_; }

 private:
  /// Decides what became of a known object not perceived in this frame: remembered (appended
  /// to `objects` and `world`, unless one of `objects` overlaps it) or lost (into `lost`).
  void Unseen(TrackedObject old, const TrackerView& view,
              std::vector<worldmodel::ObjectModel>& objects, std::vector<TrackedObject>& world,
              std::vector<TrackedObject>& lost, TrackResult& result) const;

  ObjectTrackerParams params_;
  mutable std::mutex mutex_;
  std::vector<TrackedObject> world_;  ///< in the world model's order
  std::vector<TrackedObject> lost_;
  std::vector<TrackedObject> held_;
  std::set<std::string> known_ids_;  ///< every id handed out so far
};

}  // namespace pickplace::pipeline
