#include "pipeline/object_tracker.h"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <utility>

#include "worldmodel/overlap.h"

namespace pickplace::pipeline {
namespace {

// Removes the track of `id` from `tracks` into `out`; false when there is none.
bool Take(std::vector<TrackedObject>& tracks, const std::string& id, TrackedObject* out) {
  for (auto it = tracks.begin(); it != tracks.end(); ++it) {
    if (it->model.id != id) continue;
    *out = std::move(*it);
    tracks.erase(it);
    return true;
  }
  return false;
}

}  // namespace

const char* TrackStateName(TrackState state) {
  switch (state) {
    case TrackState::kSeen:
      return "seen";
    case TrackState::kRemembered:
      return "remembered";
    case TrackState::kSetDown:
      return "set down";
    case TrackState::kSlipped:
      return "slipped";
    case TrackState::kHeld:
      return "held";
    case TrackState::kLost:
      return "lost";
  }
  return "?";
}

bool InCameraView(const Eigen::Vector3d& p_base, const Eigen::Isometry3d& X_base_camera,
                  const worldmodel::NarrowStereoIntrinsics& camera, double margin_px) {
  const worldmodel::NarrowStereoIntrinsics& k = camera;
  const Eigen::Vector3d p = X_base_camera.inverse() * p_base;
  if (p.z() < 0.3) return false;
  const double u = k.cx + k.focal_px * p.x() / p.z();
  const double v = k.cy + k.focal_px * p.y() / p.z();
  const double m = margin_px;
  return u >= m && v >= m && u <= k.width - m && v <= k.height - m;
}

bool InStereoHole(const worldmodel::PointCloud& stereo, const Eigen::Vector3d& p_base,
                  const worldmodel::NarrowStereoIntrinsics& camera, int window_px) {
  if (!stereo.organized() || stereo.points.size() != std::size_t{stereo.width} * stereo.height) {
    return false;
  }
  const worldmodel::NarrowStereoIntrinsics& k = camera;
  const Eigen::Vector3d p = stereo.X_base_sensor.inverse() * p_base;
  if (p.z() < 0.3) return false;
  const int u = static_cast<int>(std::lround(k.cx + k.focal_px * p.x() / p.z()));
  const int v = static_cast<int>(std::lround(k.cy + k.focal_px * p.y() / p.z()));
  const int w = window_px;
  const int width = static_cast<int>(stereo.width), height = static_cast<int>(stereo.height);
  if (u < 0 || v < 0 || u >= width || v >= height) return false;
  for (int y = std::max(0, v - w); y <= std::min(height - 1, v + w); ++y) {
    for (int x = std::max(0, u - w); x <= std::min(width - 1, u + w); ++x) {
      if (stereo.points[static_cast<std::size_t>(y) * width + x].allFinite()) return false;
    }
  }
  return true;
}

std::vector<std::string> DropSplitPieces(std::vector<worldmodel::ObjectModel>& objects,
                                         std::vector<int>& match,
                                         const std::vector<worldmodel::ObjectModel>& known) {
  std::vector<std::string> notes;
  for (std::size_t i = objects.size(); i-- > 0;) {
    if (match[i] >= 0) continue;
    const Eigen::Vector3d c = objects[i].box.center();
    std::string inside;
    for (std::size_t j = 0; j < objects.size() && inside.empty(); ++j) {
      if (j != i && match[j] >= 0 && objects[j].box.Contains(c)) inside = known[match[j]].id;
    }
    if (inside.empty()) continue;
    notes.push_back("an object seen with its centre inside " + inside + " is taken as part of it");
    objects.erase(objects.begin() + static_cast<long>(i));
    match.erase(match.begin() + static_cast<long>(i));
  }
  return notes;
}

ObjectTracker::ObjectTracker(ObjectTrackerParams params) : params_(std::move(params)) {}

TrackResult ObjectTracker::Track(std::vector<worldmodel::ObjectModel>& objects,
                                 const TrackerView& view) {
  std::lock_guard<std::mutex> lock(mutex_);
  TrackResult result;
  // Stable ids: each perceived object takes the id of the known object (seen before, remembered,
  // or believed where a place set it down) nearest it, within the match distance, nearest pairs
  // first; one of the other kind (a can seen at the edge of the view, or half hidden, can look
  // like a box) counts kind_mismatch_m farther. Perception's own ids are not relied on: it reuses
  // the id of an object that left its view for whatever it sees next.
  // The objects lost earlier (not seen where they were believed to be) come after the current
  // ones: matched, they are found again; unmatched, they stay lost.
  std::vector<TrackedObject> tracks = world_;
  const std::size_t current = tracks.size();
  tracks.insert(tracks.end(), lost_.begin(), lost_.end());
  std::vector<worldmodel::ObjectModel> known;
  known.reserve(tracks.size());
  for (const auto& t : tracks) known.push_back(t.model);
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    for (std::size_t k = 0; k < known.size(); ++k) {
      const bool same_kind = objects[i].cylinder.has_value() == known[k].cylinder.has_value();
      const double d = (objects[i].box.center() - known[k].box.center()).norm();
      const double limit = tracks[k].frames_since_slip ? params_.slipped_match_distance_m
                                                       : params_.placed_match_distance_m;
      if (d <= limit) {
        pairs.emplace_back(d + (same_kind ? 0.0 : params_.kind_mismatch_m), i, k);
      }
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<int> match(objects.size(), -1);
  std::vector<bool> known_matched(known.size(), false);
  for (const auto& [d, i, k] : pairs) {
    if (match[i] >= 0 || known_matched[k]) continue;
    match[i] = static_cast<int>(k);
    known_matched[k] = true;
  }
  const std::vector<std::string> pieces = DropSplitPieces(objects, match, known);
  result.dropped = !pieces.empty();
  result.renamed = result.dropped;  // the known objects change
  result.notes.insert(result.notes.end(), pieces.begin(), pieces.end());
  std::vector<TrackedObject> world;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    auto& o = objects[i];
    std::string id;
    if (match[i] >= 0) {
      id = known[match[i]].id;
    } else {
      id = o.id;  // a new object: perception's id unless it is taken
      int next = 0;
      while (known_ids_.count(id)) id = "thing" + std::to_string(next++);
    }
    known_ids_.insert(id);
    if (id != o.id) result.renamed = true;
    o.id = id;
    // Seen: no longer believed where it was set down or where it slipped.
    TrackedObject seen;
    if (match[i] >= 0) seen = tracks[match[i]];
    seen.model = o;
    seen.state = TrackState::kSeen;
    seen.note.clear();
    seen.set_down = false;
    seen.frames_since_slip.reset();
    world.push_back(std::move(seen));
  }
  // Known objects not seen now: remembered where they were when the camera cannot see that place.
  std::vector<TrackedObject> lost;
  for (std::size_t k = current; k < known.size(); ++k) {
    if (!known_matched[k]) lost.push_back(tracks[k]);
  }
  for (std::size_t k = 0; k < current; ++k) {
    if (!known_matched[k]) Unseen(tracks[k], view, objects, world, lost, result);
  }
  for (auto* list : {&world, &lost, &held_}) {
    for (auto& t : *list) {
      if (t.frames_since_slip) ++*t.frames_since_slip;
    }
  }
  world_ = std::move(world);
  lost_ = std::move(lost);
  for (const auto& t : world_) {
    if (t.set_down) result.set_down.insert(t.model.id);
  }
  return result;
}

void ObjectTracker::Unseen(TrackedObject old, const TrackerView& view,
                           std::vector<worldmodel::ObjectModel>& objects,
                           std::vector<TrackedObject>& world, std::vector<TrackedObject>& lost,
                           TrackResult& result) const {
  const std::string& id = old.model.id;
  bool covered = false;  // something else is seen there now
  for (const auto& o : objects) {
    if (worldmodel::Overlaps(o.box, old.model.box)) covered = true;
  }
  const Eigen::Vector3d centre = old.model.box.center();
  const bool in_hole = InStereoHole(view.stereo, centre, view.camera, params_.hole_window_px);
  const bool in_view =
      InCameraView(centre, view.stereo.X_base_sensor, view.camera, params_.view_margin_px);
  // A slipped object is believed where it was picked for the frame taken with the arm still
  // over it; after that, a frame that sees the place and not the object has lost it (it fell
  // farther, off the table perhaps).
  const bool slipped =
      old.frames_since_slip && (*old.frames_since_slip == 0 || in_hole || !in_view);
  if (old.frames_since_slip && !slipped) {
    old.note = id +
               " slipped from the gripper and is not seen on the table where it "
               "was picked nor within " +
               std::to_string(std::lround(100 * params_.slipped_match_distance_m)) +
               " cm of it: lost (it may have fallen off the table)";
    result.notes.push_back(old.note);
    old.state = TrackState::kLost;
    old.frames_since_slip.reset();
    lost.push_back(std::move(old));
    return;
  }
  // Set down by the arm and not seen since, in a frame that did not look at it (at the edge of
  // a view that has too little of the table around it to find it on): remembered until a look
  // at it decides. Forgotten, it would be lost for good: nothing looks for it again. Pinned by
  // PrimitiveRunnerTest.ASetDownObjectUnseenIsRememberedUntilALookAtIt.
  const bool unlooked = old.set_down && view.looked_at != id;
  if (params_.remember_unseen && !covered && (slipped || in_hole || !in_view || unlooked)) {
    objects.push_back(old.model);
    old.note = id + (slipped   ? " slipped from the gripper and is not seen: believed where it "
                                 "was picked"
                     : in_hole ? " lies in a hole of the stereo frame: remembered where it was"
                     : in_view ? " is not seen where it was set down, in a frame that did not look "
                                 "at it: remembered there until a look at it"
                               : " is out of view: remembered where it was last seen or set down");
    result.notes.push_back(old.note);
    result.remembered = true;
    old.state = slipped        ? TrackState::kSlipped
                : old.set_down ? TrackState::kSetDown
                               : TrackState::kRemembered;
    world.push_back(std::move(old));
  } else {
    old.note = id + " was not seen where it was believed to be";
    result.notes.push_back(old.note);
    old.state = TrackState::kLost;
    lost.push_back(std::move(old));
  }
}

void ObjectTracker::Picked(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  TrackedObject t;
  if (!Take(world_, id, &t) && !Take(lost_, id, &t)) return;
  t.state = TrackState::kHeld;
  t.note.clear();
  held_.push_back(std::move(t));
}

std::string ObjectTracker::Slipped(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::string note = id +
                           " slipped from the gripper: nothing is held; believed where it "
                           "was picked until perception sees it again";
  for (auto* list : {&world_, &lost_, &held_}) {
    for (auto& t : *list) {
      if (t.model.id != id) continue;
      t.frames_since_slip = 0;
      if (list == &world_) {
        t.state = TrackState::kSlipped;
        t.note = note;
      }
    }
  }
  return note;
}

void ObjectTracker::SetDown(const worldmodel::ObjectModel& placed) {
  std::lock_guard<std::mutex> lock(mutex_);
  TrackedObject t;
  Take(held_, placed.id, &t);
  TrackedObject stale;  // an older belief of the same object, should a frame have seen it since
  while (Take(world_, placed.id, &stale) || Take(lost_, placed.id, &stale)) {
  }
  t.model = placed;
  t.state = TrackState::kSetDown;
  t.note.clear();
  t.set_down = true;
  known_ids_.insert(placed.id);
  world_.push_back(std::move(t));
}

void ObjectTracker::Reset() {
  std::lock_guard<std::mutex> lock(mutex_);
  world_.clear();
  lost_.clear();
  held_.clear();
  known_ids_.clear();
}

std::vector<worldmodel::ObjectModel> ObjectTracker::objects() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<worldmodel::ObjectModel> out;
  out.reserve(world_.size());
  for (const auto& t : world_) out.push_back(t.model);
  return out;
}

std::vector<TrackedObject> ObjectTracker::tracks() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<TrackedObject> out = world_;
  out.insert(out.end(), lost_.begin(), lost_.end());
  out.insert(out.end(), held_.begin(), held_.end());
  return out;
}

std::map<std::string, std::string> ObjectTracker::lost() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::map<std::string, std::string> out;
  for (const auto& t : lost_) out[t.model.id] = t.note;
  return out;
}

}  // namespace pickplace::pipeline
