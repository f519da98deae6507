#include "pipeline/object_tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace pickplace::pipeline {
namespace {

using worldmodel::ObjectModel;

// A camera at base_link's origin looking along +x (optical frame: z forward, x right, y down).
Eigen::Isometry3d LookingAlongX() {
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, -1, 0);
  R.col(1) = Eigen::Vector3d(0, 0, -1);
  R.col(2) = Eigen::Vector3d(1, 0, 0);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  return X;
}

// The same camera turned to look along +y: the objects ahead along +x are out of its view.
Eigen::Isometry3d LookingAlongY() {
  return Eigen::Isometry3d(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())) * LookingAlongX();
}

// An unorganized stereo frame (no holes) from `X_base_camera`.
worldmodel::PointCloud Stereo(const Eigen::Isometry3d& X_base_camera) {
  worldmodel::PointCloud c;
  c.X_base_sensor = X_base_camera;
  return c;
}

// An organized 640 x 480 frame without a single return: everything in view lies in a hole.
worldmodel::PointCloud HoleFrame(const Eigen::Isometry3d& X_base_camera) {
  worldmodel::PointCloud c;
  c.width = 640;
  c.height = 480;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  c.points.assign(std::size_t{640} * 480, Eigen::Vector3f(nan, nan, nan));
  c.X_base_sensor = X_base_camera;
  return c;
}

ObjectModel Box(const std::string& id, double x, double y, double half = 0.03) {
  ObjectModel o;
  o.id = id;
  o.box = worldmodel::OrientedBox(Eigen::Isometry3d(Eigen::Translation3d(x, y, 0.0)),
                                  Eigen::Vector3d(half, half, 0.035));
  return o;
}

ObjectModel Can(const std::string& id, double x, double y) {
  ObjectModel o = Box(id, x, y);
  o.cylinder = worldmodel::Cylinder(o.box.pose(), 0.03, 0.07);
  return o;
}

const TrackedObject* Find(const std::vector<TrackedObject>& tracks, const std::string& id) {
  for (const auto& t : tracks) {
    if (t.model.id == id) return &t;
  }
  return nullptr;
}

bool Has(const std::vector<std::string>& notes, const std::string& text) {
  return std::any_of(notes.begin(), notes.end(),
                     [&](const std::string& n) { return n.find(text) != std::string::npos; });
}

TEST(ObjectTrackerTest, IdsAreKeptAcrossFramesWhateverPerceptionCallsThem) {
  ObjectTracker tracker;
  const auto camera = Stereo(LookingAlongX());
  std::vector<ObjectModel> first = {Box("thing0", 1.0, 0.1), Can("thing1", 1.0, -0.1)};
  const TrackResult r1 = tracker.Track(first, {camera});
  EXPECT_FALSE(r1.renamed);
  EXPECT_EQ(first[0].id, "thing0");
  EXPECT_EQ(first[1].id, "thing1");
  // Perception swaps its labels and sees a new object under a label already handed out.
  std::vector<ObjectModel> second = {Can("thing0", 1.01, -0.1), Box("thing1", 1.0, 0.11),
                                     Box("thing0", 1.0, 0.4)};
  const TrackResult r2 = tracker.Track(second, {camera});
  EXPECT_TRUE(r2.renamed);
  EXPECT_EQ(second[0].id, "thing1");  // the can
  EXPECT_EQ(second[1].id, "thing0");  // the box
  EXPECT_EQ(second[2].id, "thing2");  // new: the smallest id never handed out
  for (const auto& t : tracker.tracks()) EXPECT_EQ(t.state, TrackState::kSeen) << t.model.id;
  // A box 1.4 cm from the can is the can: the other kind counts kind_mismatch_m farther, still
  // within the match distance.
  std::vector<ObjectModel> third = {Box("x", 1.0, -0.09), Box("y", 1.0, 0.11), Box("z", 1.0, 0.4)};
  tracker.Track(third, {camera});
  EXPECT_EQ(third[0].id, "thing1");
  EXPECT_EQ(third[1].id, "thing0");
  EXPECT_EQ(third[2].id, "thing2");
}

TEST(ObjectTrackerTest, AnObjectOutOfViewIsRememberedAndOneInViewNotSeenIsLost) {
  ObjectTracker tracker;
  std::vector<ObjectModel> first = {Box("thing0", 1.0, 0.0)};
  tracker.Track(first, {Stereo(LookingAlongX())});
  // The camera turns away: the box is out of view, remembered where it was.
  std::vector<ObjectModel> away;
  const TrackResult r = tracker.Track(away, {Stereo(LookingAlongY())});
  EXPECT_TRUE(r.remembered);
  ASSERT_EQ(away.size(), 1u);
  EXPECT_EQ(away[0].id, "thing0");
  EXPECT_TRUE(away[0].box.center().isApprox(Eigen::Vector3d(1.0, 0.0, 0.0)));
  EXPECT_TRUE(Has(r.notes, "thing0 is out of view: remembered where it was last seen or set down"));
  const auto tracks = tracker.tracks();
  ASSERT_NE(Find(tracks, "thing0"), nullptr);
  EXPECT_EQ(Find(tracks, "thing0")->state, TrackState::kRemembered);
  EXPECT_TRUE(tracker.lost().empty());
  // Back in view and not seen: lost, with the note that says so.
  std::vector<ObjectModel> none;
  const TrackResult lost = tracker.Track(none, {Stereo(LookingAlongX())});
  EXPECT_TRUE(none.empty());
  EXPECT_FALSE(lost.remembered);
  ASSERT_EQ(tracker.lost().count("thing0"), 1u);
  EXPECT_EQ(tracker.lost().at("thing0"), "thing0 was not seen where it was believed to be");
  EXPECT_EQ(Find(tracker.tracks(), "thing0")->state, TrackState::kLost);
  // Without remember_unseen an object out of view is lost at once.
  ObjectTrackerParams forget;
  forget.remember_unseen = false;
  ObjectTracker forgetful(forget);
  std::vector<ObjectModel> again = {Box("thing0", 1.0, 0.0)};
  forgetful.Track(again, {Stereo(LookingAlongX())});
  std::vector<ObjectModel> gone;
  forgetful.Track(gone, {Stereo(LookingAlongY())});
  EXPECT_TRUE(gone.empty());
  EXPECT_EQ(forgetful.lost().count("thing0"), 1u);
}

TEST(ObjectTrackerTest, AnObjectInAHoleOfTheStereoFrameIsRemembered) {
  const Eigen::Isometry3d X = LookingAlongX();
  const worldmodel::NarrowStereoIntrinsics camera;
  EXPECT_TRUE(InCameraView({1.0, 0.0, 0.0}, X, camera, 20.0));
  EXPECT_FALSE(InCameraView({1.0, 2.0, 0.0}, X, camera, 20.0));   // far off to the side
  EXPECT_FALSE(InCameraView({-1.0, 0.0, 0.0}, X, camera, 20.0));  // behind
  EXPECT_TRUE(InStereoHole(HoleFrame(X), {1.0, 0.0, 0.0}, camera, 8));
  EXPECT_FALSE(InStereoHole(Stereo(X), {1.0, 0.0, 0.0}, camera, 8));  // unorganized: no holes
  worldmodel::PointCloud seen = HoleFrame(X);
  seen.points[240 * 640 + 322] = Eigen::Vector3f(0.0f, 0.0f, 1.0f);  // one return in the window
  EXPECT_FALSE(InStereoHole(seen, {1.0, 0.0, 0.0}, camera, 8));

  ObjectTracker tracker;
  std::vector<ObjectModel> first = {Box("thing0", 1.0, 0.0)};
  tracker.Track(first, {Stereo(X)});
  std::vector<ObjectModel> holed;
  const TrackResult r = tracker.Track(holed, {HoleFrame(X)});
  ASSERT_EQ(holed.size(), 1u);
  EXPECT_TRUE(Has(r.notes, "thing0 lies in a hole of the stereo frame: remembered where it was"));
  EXPECT_EQ(Find(tracker.tracks(), "thing0")->state, TrackState::kRemembered);
}

TEST(ObjectTrackerTest, AnObjectSetDownKeepsItsIdWhereItIsSeenAnew) {
  ObjectTracker tracker;
  const auto camera = Stereo(LookingAlongX());
  std::vector<ObjectModel> first = {Box("thing0", 1.0, 0.0), Can("thing1", 1.0, 0.2)};
  tracker.Track(first, {camera});
  tracker.Picked("thing0");
  EXPECT_EQ(tracker.objects().size(), 1u);  // held: not in the world
  EXPECT_EQ(Find(tracker.tracks(), "thing0")->state, TrackState::kHeld);
  // The frame with the arm over it: the held box is not there, and is not lost.
  std::vector<ObjectModel> lifted = {Can("thing1", 1.0, 0.2)};
  tracker.Track(lifted, {camera});
  EXPECT_TRUE(tracker.lost().empty());
  tracker.SetDown(Box("thing0", 1.0, -0.2));
  EXPECT_EQ(Find(tracker.tracks(), "thing0")->state, TrackState::kSetDown);
  // Not seen by a frame that did not look at it: remembered there.
  std::vector<ObjectModel> unlooked = {Can("thing0", 1.0, 0.2)};
  const TrackResult r = tracker.Track(unlooked, {camera, "thing1"});
  ASSERT_EQ(unlooked.size(), 2u);
  EXPECT_EQ(unlooked[0].id, "thing1");
  EXPECT_EQ(unlooked[1].id, "thing0");
  EXPECT_TRUE(unlooked[1].box.center().isApprox(Eigen::Vector3d(1.0, -0.2, 0.0)));
  EXPECT_TRUE(Has(r.notes,
                  "thing0 is not seen where it was set down, in a frame that did not "
                  "look at it: remembered there until a look at it"));
  EXPECT_EQ(r.set_down, (std::set<std::string>{"thing0"}));
  EXPECT_EQ(Find(tracker.tracks(), "thing0")->state, TrackState::kSetDown);
  // Seen anew 2 cm from where it was set down, under another label: it keeps its id.
  std::vector<ObjectModel> seen = {Can("thing1", 1.0, 0.201), Box("thing2", 1.02, -0.2)};
  const TrackResult s = tracker.Track(seen, {camera});
  EXPECT_EQ(seen[0].id, "thing1");
  EXPECT_EQ(seen[1].id, "thing0");
  EXPECT_TRUE(s.set_down.empty());
  const std::vector<TrackedObject> tracks = tracker.tracks();  // a copy: Find points into it
  const TrackedObject* box = Find(tracks, "thing0");
  EXPECT_EQ(box->state, TrackState::kSeen);
  EXPECT_FALSE(box->set_down);
}

TEST(ObjectTrackerTest, AnUnseenSetDownObjectIsLostByAFrameThatLooksAtIt) {
  ObjectTracker tracker;
  const auto camera = Stereo(LookingAlongX());
  std::vector<ObjectModel> first = {Box("thing0", 1.0, 0.0)};
  tracker.Track(first, {camera});
  tracker.Picked("thing0");
  tracker.SetDown(Box("thing0", 1.0, -0.2));
  std::vector<ObjectModel> looked;
  tracker.Track(looked, {camera, "thing0"});
  EXPECT_TRUE(looked.empty());
  EXPECT_EQ(tracker.lost().count("thing0"), 1u);
}

TEST(ObjectTrackerTest, ASlippedObjectIsFoundNearWhereItWasPicked) {
  ObjectTracker tracker;
  const auto camera = Stereo(LookingAlongX());
  std::vector<ObjectModel> first = {Box("thing0", 1.0, 0.0)};
  tracker.Track(first, {camera});
  EXPECT_EQ(tracker.Slipped("thing0"),
            "thing0 slipped from the gripper: nothing is held; believed where it was picked "
            "until perception sees it again");
  EXPECT_EQ(Find(tracker.tracks(), "thing0")->state, TrackState::kSlipped);
  // It fell 10 cm back: beyond the placed match distance, within the slipped one.
  std::vector<ObjectModel> fallen = {Box("thing3", 0.9, 0.0)};
  tracker.Track(fallen, {camera});
  EXPECT_EQ(fallen[0].id, "thing0");
  const std::vector<TrackedObject> tracks = tracker.tracks();  // a copy: Find points into it
  const TrackedObject* box = Find(tracks, "thing0");
  EXPECT_EQ(box->state, TrackState::kSeen);
  EXPECT_FALSE(box->frames_since_slip.has_value());
  // An object seen as far from one not slipped is a new one.
  std::vector<ObjectModel> moved = {Box("thing3", 0.8, 0.0)};
  tracker.Track(moved, {camera});
  EXPECT_EQ(moved[0].id, "thing3");
}

TEST(ObjectTrackerTest, ASlippedObjectNotSeenIsBelievedForOneFrameThenLost) {
  ObjectTracker tracker;
  const auto camera = Stereo(LookingAlongX());
  std::vector<ObjectModel> first = {Box("thing0", 1.0, 0.0)};
  tracker.Track(first, {camera});
  tracker.Slipped("thing0");
  // The frame taken with the arm over it.
  std::vector<ObjectModel> under_arm;
  const TrackResult r = tracker.Track(under_arm, {camera});
  ASSERT_EQ(under_arm.size(), 1u);
  EXPECT_TRUE(Has(r.notes,
                  "thing0 slipped from the gripper and is not seen: believed where it "
                  "was picked"));
  EXPECT_EQ(Find(tracker.tracks(), "thing0")->state, TrackState::kSlipped);
  // The next frame sees the place without it.
  std::vector<ObjectModel> empty;
  tracker.Track(empty, {camera});
  EXPECT_TRUE(empty.empty());
  ASSERT_EQ(tracker.lost().count("thing0"), 1u);
  EXPECT_EQ(tracker.lost().at("thing0"),
            "thing0 slipped from the gripper and is not seen on the table where it was picked "
            "nor within 15 cm of it: lost (it may have fallen off the table)");
}

TEST(ObjectTrackerTest, ALostObjectTakesItsIdBackWhenSeenAgain) {
  ObjectTracker tracker;
  const auto camera = Stereo(LookingAlongX());
  std::vector<ObjectModel> first = {Can("thing0", 1.0, 0.0), Box("thing1", 1.0, 0.2)};
  tracker.Track(first, {camera});
  std::vector<ObjectModel> missed = {Box("thing0", 1.0, 0.2)};  // perception relabels the box
  tracker.Track(missed, {camera});
  EXPECT_EQ(missed[0].id, "thing1");
  ASSERT_EQ(tracker.lost().count("thing0"), 1u);
  // Seen again under perception's next label: its own id back, not a new one.
  std::vector<ObjectModel> again = {Box("thing1", 1.0, 0.2), Can("thing2", 1.005, 0.0)};
  const TrackResult r = tracker.Track(again, {camera});
  EXPECT_TRUE(r.renamed);
  EXPECT_EQ(again[0].id, "thing1");
  EXPECT_EQ(again[1].id, "thing0");
  EXPECT_TRUE(tracker.lost().empty());
  EXPECT_EQ(Find(tracker.tracks(), "thing0")->state, TrackState::kSeen);
}

TEST(ObjectTrackerTest, SplitPiecesOfAnObjectFoundAgainAreDropped) {
  ObjectTracker tracker;
  const auto camera = Stereo(LookingAlongX());
  std::vector<ObjectModel> first = {Box("thing0", 1.0, 0.0)};
  tracker.Track(first, {camera});
  // The box found again, and a piece split off it (its centre inside the box), and a new object.
  std::vector<ObjectModel> split = {Box("thing0", 1.001, 0.0), Box("thing1", 0.99, 0.012, 0.02),
                                    Box("thing2", 1.0, 0.2)};
  const TrackResult r = tracker.Track(split, {camera});
  EXPECT_TRUE(r.dropped);
  EXPECT_TRUE(r.renamed);
  ASSERT_EQ(split.size(), 2u);
  EXPECT_EQ(split[0].id, "thing0");
  EXPECT_EQ(split[1].id, "thing2");
  EXPECT_EQ(r.notes, (std::vector<std::string>{
                         "an object seen with its centre inside thing0 is taken as part of it"}));
}

TEST(DropSplitPiecesTest, ANewObjectCentredInsideOneFoundAgainIsDropped) {
  const auto box_at = [](const std::string& id, double x, double y, double half) {
    worldmodel::ObjectModel o;
    o.id = id;
    o.box = worldmodel::OrientedBox(Eigen::Isometry3d(Eigen::Translation3d(x, y, 0.79)),
                                    Eigen::Vector3d(half, half, 0.035));
    return o;
  };
  const std::vector<worldmodel::ObjectModel> known = {box_at("thing1", 0.69, -0.73, 0.03)};
  // Found again as thing1; a piece 1.8 cm off (inside it); an object beside it (outside).
  std::vector<worldmodel::ObjectModel> objects = {box_at("thing0", 0.691, -0.733, 0.03),
                                                  box_at("thing1", 0.679, -0.720, 0.02),
                                                  box_at("thing2", 0.691, -0.66, 0.03)};
  std::vector<int> match = {0, -1, -1};
  const auto notes = DropSplitPieces(objects, match, known);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_EQ(notes[0], "an object seen with its centre inside thing1 is taken as part of it");
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_EQ(objects[0].id, "thing0");
  EXPECT_EQ(objects[1].id, "thing2");
  EXPECT_EQ(match, (std::vector<int>{0, -1}));
  // Two new objects, one inside the other: neither was found again, both stay.
  std::vector<worldmodel::ObjectModel> fresh = {box_at("a", 0.69, -0.73, 0.03),
                                                box_at("b", 0.70, -0.73, 0.02)};
  std::vector<int> none = {-1, -1};
  EXPECT_TRUE(DropSplitPieces(fresh, none, known).empty());
  EXPECT_EQ(fresh.size(), 2u);
}

TEST(ObjectTrackerTest, ResetForgetsEverything) {
  ObjectTracker tracker;
  std::vector<ObjectModel> first = {Box("thing0", 1.0, 0.0)};
  tracker.Track(first, {Stereo(LookingAlongX())});
  tracker.Reset();
  EXPECT_TRUE(tracker.tracks().empty());
  std::vector<ObjectModel> again = {Box("thing0", 1.0, 0.3)};
  tracker.Track(again, {Stereo(LookingAlongX())});
  EXPECT_EQ(again[0].id, "thing0");  // the id is free again
}

}  // namespace
}  // namespace pickplace::pipeline
