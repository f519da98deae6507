// The path-contact helper: which states a path's dense walk visits, in which order, and the first
// contact along it.
#include "planning/motion/path_contact.h"

#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "worldmodel/collision_map.h"
#include "worldmodel/robot/pr2_arm.h"

namespace pickplace::planning::motion {
namespace {

using worldmodel::ArmJoints;

const ArmJoints kQ0 = {-0.3, 0.4, -1.1, -1.2, 0.7, -0.9, 0.5};

// kQ0, then the upper arm rolled 0.2 rad, then the shoulder panned by 1 rad.
ArmPath ThreeWaypoints() {
  ArmJoints q1 = kQ0, q2 = kQ0;
  q1[2] += 0.2;
  q2 = q1;
  q2[0] += 1.0;
  return {kQ0, q1, q2};
}

std::vector<PathStep> Walked(const ArmPath& path, const PathResolution& r) {
  std::vector<PathStep> out;
  EXPECT_TRUE(WalkPath(path, r, [&](const PathStep& at) {
    out.push_back(at);
    return true;
  }));
  return out;
}

TEST(PathContactTest, TheWalkVisitsEverySegmentInOrderWithinTheResolution) {
  const ArmPath path = ThreeWaypoints();
  const PathResolution r{0.01, 0.3, false};
  const std::vector<int> counts = PathStepCounts(path, r);
  ASSERT_EQ(counts.size(), 2u);
  const std::vector<PathStep> steps = Walked(path, r);
  ASSERT_EQ(steps.size(), static_cast<std::size_t>(counts[0] + counts[1]));
  ArmJoints previous = path[0];
  std::size_t i = 0;
  for (std::size_t s = 0; s < 2; ++s) {
    for (int k = 1; k <= counts[s]; ++k, ++i) {
      EXPECT_EQ(steps[i].segment, s);
      EXPECT_EQ(steps[i].step, k);
      EXPECT_EQ(steps[i].steps, counts[s]);
      // Independently: the state lies on the segment at k / n, and no point moved farther than
      // the resolution since the previous state.
      for (int j = 0; j < 7; ++j) {
        const double expected =
            path[s][j] + (path[s + 1][j] - path[s][j]) * static_cast<double>(k) / counts[s];
        EXPECT_NEAR(steps[i].q[j], expected, 1e-12);
      }
      ArmJoints dq;
      for (int j = 0; j < 7; ++j) dq[j] = steps[i].q[j] - previous[j];
      EXPECT_LE(MaxPointDisplacementM(dq, r.held_reach_m), r.resolution_m + 1e-12);
      previous = steps[i].q;
    }
    // A segment's last state is its end waypoint.
    for (int j = 0; j < 7; ++j) EXPECT_NEAR(steps[i - 1].q[j], path[s + 1][j], 1e-12);
  }
}

TEST(PathContactTest, TheStartIsVisitedOnlyWhenAsked) {
  const ArmPath path = ThreeWaypoints();
  const std::vector<PathStep> without = Walked(path, {0.01, 0.3, false});
  const std::vector<PathStep> with = Walked(path, {0.01, 0.3, true});
  ASSERT_EQ(with.size(), without.size() + 1);
  EXPECT_EQ(with[0].segment, 0u);
  EXPECT_EQ(with[0].step, 0);
  EXPECT_EQ(with[0].q, path[0]);
  for (std::size_t i = 0; i < without.size(); ++i) EXPECT_EQ(with[i + 1].q, without[i].q);
  // One waypoint: the start alone, or nothing.
  EXPECT_EQ(Walked({kQ0}, {0.01, 0.3, true}).size(), 1u);
  EXPECT_TRUE(Walked({kQ0}, {0.01, 0.3, false}).empty());
  EXPECT_TRUE(Walked({}, {0.01, 0.3, true}).empty());
}

TEST(PathContactTest, FirstContactIsTheFirstStatePastTheThreshold) {
  const ArmPath path = ThreeWaypoints();
  const double threshold = kQ0[0] + 0.3;  // 30 % into the pan of segment 1
  const auto in_contact = [&](const ArmJoints& q) { return q[0] >= threshold; };
  for (const double resolution : {0.02, 0.01, 0.005}) {
    const PathResolution r{resolution, 0.3, false};
    const auto hit = FirstContactStep(path, r, in_contact);
    ASSERT_TRUE(hit.has_value()) << resolution;
    EXPECT_EQ(hit->segment, 1u);
    // Independently: the smallest k with q0 + k / n >= threshold.
    const int n = DenseSteps(path[1], path[2], resolution, 0.3);
    EXPECT_EQ(hit->steps, n);
    int expected = 1;
    while (path[1][0] + (path[2][0] - path[1][0]) * expected / n < threshold) ++expected;
    EXPECT_EQ(hit->step, expected) << resolution;
    EXPECT_TRUE(in_contact(hit->q));
    // The resolution is respected: the state before it was free and at most one step back.
    const ArmJoints before = Interpolate(path[1], path[2], static_cast<double>(hit->step - 1) / n);
    EXPECT_FALSE(in_contact(before));
    ArmJoints dq;
    for (int j = 0; j < 7; ++j) dq[j] = hit->q[j] - before[j];
    EXPECT_LE(MaxPointDisplacementM(dq, 0.3), resolution + 1e-12);
  }
  // Finer resolution: more steps, and the walk stops at its first contact.
  int visited = 0;
  const bool done = WalkPath(path, {0.005, 0.3, false}, [&](const PathStep& at) {
    ++visited;
    return !in_contact(at.q);
  });
  EXPECT_FALSE(done);
  const auto fine = FirstContactStep(path, {0.005, 0.3, false}, in_contact);
  EXPECT_EQ(visited, PathStepCounts(path, {0.005, 0.3, false})[0] + fine->step);
  EXPECT_GT(fine->steps, FirstContactStep(path, {0.02, 0.3, false}, in_contact)->steps);
}

TEST(PathContactTest, NoContactOnAFreePath) {
  const ArmPath path = ThreeWaypoints();
  int calls = 0;
  EXPECT_FALSE(FirstContactStep(path, {0.01, 0.3, true}, [&](const ArmJoints&) {
                 ++calls;
                 return false;
               }).has_value());
  const std::vector<int> counts = PathStepCounts(path, {0.01, 0.3, true});
  EXPECT_EQ(calls, 1 + counts[0] + counts[1]);
  EXPECT_FALSE(FirstPathContact(path, {0.01, 0.3, true}, [](const ArmJoints&) {
                 return std::set<std::string>{};
               }).has_value());
}

TEST(PathContactTest, WhatIsHitComesWithTheFirstContact) {
  const ArmPath path = ThreeWaypoints();
  const auto hit = FirstPathContact(path, {0.01, 0.3, true}, [](const ArmJoints& q) {
    std::vector<std::string> names;
    if (q[2] > kQ0[2] + 0.1) names.push_back("rolled");
    if (q[0] > kQ0[0] + 0.5) names.push_back("panned");
    return names;
  });
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->at.segment, 0u);
  EXPECT_EQ(hit->hits, std::vector<std::string>{"rolled"});
  // A start in contact is step 0.
  const auto at_start =
      FirstContactStep(path, {0.01, 0.3, true}, [](const ArmJoints&) { return true; });
  ASSERT_TRUE(at_start.has_value());
  EXPECT_EQ(at_start->segment, 0u);
  EXPECT_EQ(at_start->step, 0);
}

TEST(PathContactTest, CheckerContactsAlongAPath) {
  // A small box where the tool passes halfway through the pan of segment 1.
  const ArmPath path = ThreeWaypoints();
  const double torso = 0.1;
  const Eigen::Vector3d p =
      worldmodel::RightArmToolPose(torso, Interpolate(path[1], path[2], 0.5)).translation();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = p;
  worldmodel::CollisionMap map;
  map.SetKnownObjects({{"thing", worldmodel::KnownKind::kObject,
                        worldmodel::OrientedBox(X, Eigen::Vector3d::Constant(0.01)), true}});
  const CollisionChecker checker(map);
  RobotState like;
  like.torso_m = torso;
  CollisionQuery query;
  query.check_self = false;
  const PathResolution r{0.01, 0.0, true};
  const auto hit = FirstPathContact(checker, like, path, query, r);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->at.segment, 1u);
  ASSERT_FALSE(hit->hits.empty());
  EXPECT_EQ(hit->hits.front().hit.object_id, "thing");
  // Independently: every earlier state of the walk is free, by brute force over the steps.
  int first = -1;
  const int n = DenseSteps(path[1], path[2], r.resolution_m, r.held_reach_m);
  for (int k = 1; k <= n && first < 0; ++k) {
    RobotState s = like;
    s.q = Interpolate(path[1], path[2], static_cast<double>(k) / n);
    if (!checker.Contacts(s, query).empty()) first = k;
  }
  EXPECT_EQ(hit->at.step, first);
  EXPECT_LT(first, n / 2 + 1);
  // Ignoring the box: free.
  query.arm.ignore_objects = {"thing"};
  EXPECT_FALSE(FirstPathContact(checker, like, path, query, r).has_value());
}

TEST(PathContactTest, ANonPositiveResolutionThrows) {
  const auto visit = [](const PathStep&) { return true; };
  EXPECT_THROW(WalkPath(ThreeWaypoints(), {0.0, 0.3, false}, visit), std::invalid_argument);
}

}  // namespace
}  // namespace pickplace::planning::motion
