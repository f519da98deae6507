#include "segmentation/evaluation.h"

#include <stdexcept>

#include <gtest/gtest.h>

namespace pickplace::segmentation {
namespace {

TEST(MaskIouTest, CountsIntersectionOverUnion) {
  const std::vector<bool> a = {true, true, false, false, true};
  const std::vector<bool> b = {true, false, true, false, true};
  EXPECT_DOUBLE_EQ(MaskIou(a, b), 2.0 / 4.0);
  EXPECT_DOUBLE_EQ(MaskIou(a, a), 1.0);
  EXPECT_DOUBLE_EQ(MaskIou({false, false}, {false, false}), 1.0);
  EXPECT_DOUBLE_EQ(MaskIou({true, false}, {false, true}), 0.0);
}

TEST(MaskIouTest, RejectsMasksOfDifferentLengths) {
  EXPECT_THROW(MaskIou({true}, {true, false}), std::invalid_argument);
}

TEST(DetectionScoreTest, PrecisionRecallF1) {
  DetectionScore s;
  s.true_positives = 3;
  s.false_positives = 1;
  s.false_negatives = 2;
  EXPECT_DOUBLE_EQ(s.Precision(), 0.75);
  EXPECT_DOUBLE_EQ(s.Recall(), 0.6);
  EXPECT_DOUBLE_EQ(s.F1(), 2 * 0.75 * 0.6 / 1.35);
  DetectionScore more;
  more.true_positives = 1;
  s += more;
  EXPECT_EQ(s.true_positives, 4u);
  EXPECT_EQ(s.false_positives, 1u);
}

TEST(DetectionScoreTest, EmptyCases) {
  const DetectionScore nothing;
  EXPECT_DOUBLE_EQ(nothing.Precision(), 1.0);
  EXPECT_DOUBLE_EQ(nothing.Recall(), 1.0);
  EXPECT_DOUBLE_EQ(nothing.F1(), 1.0);
  DetectionScore missed;
  missed.false_negatives = 2;
  EXPECT_DOUBLE_EQ(missed.Precision(), 0.0);
  EXPECT_DOUBLE_EQ(missed.Recall(), 0.0);
  EXPECT_DOUBLE_EQ(missed.F1(), 0.0);
}

TEST(MatchSegmentsTest, PerfectSegmentationWithOtherIds) {
  const std::vector<std::uint32_t> truth = {0, 1, 1, 2, 2, 2, 0};
  const std::vector<std::uint32_t> predicted = {0, 7, 7, 3, 3, 3, 0};
  const MatchResult m = MatchSegments(truth, predicted);
  EXPECT_EQ(m.score.true_positives, 2u);
  EXPECT_EQ(m.score.false_positives, 0u);
  EXPECT_EQ(m.score.false_negatives, 0u);
  ASSERT_EQ(m.matches.size(), 2u);
  EXPECT_DOUBLE_EQ(m.matches[0].iou, 1.0);
}

TEST(MatchSegmentsTest, MergedSegmentsMatchAtMostOnce) {
  // Two truth segments of 4 and 2 points merged into one prediction: IoU 4/6 and 2/6. Only the
  // larger matches; the smaller is missed.
  const std::vector<std::uint32_t> truth = {1, 1, 1, 1, 2, 2};
  const std::vector<std::uint32_t> predicted = {5, 5, 5, 5, 5, 5};
  const MatchResult m = MatchSegments(truth, predicted);
  EXPECT_EQ(m.score.true_positives, 1u);
  EXPECT_EQ(m.score.false_negatives, 1u);
  EXPECT_EQ(m.score.false_positives, 0u);
  ASSERT_EQ(m.matches.size(), 1u);
  EXPECT_EQ(m.matches[0].truth_id, 1u);
  EXPECT_NEAR(m.matches[0].iou, 4.0 / 6.0, 1e-12);
}

TEST(MatchSegmentsTest, SplitSegmentGivesOneMatchAndOneFalsePositive) {
  const std::vector<std::uint32_t> truth = {1, 1, 1, 1, 1, 1};
  const std::vector<std::uint32_t> predicted = {2, 2, 2, 2, 3, 3};
  const MatchResult m = MatchSegments(truth, predicted);
  EXPECT_EQ(m.score.true_positives, 1u);
  EXPECT_EQ(m.score.false_positives, 1u);
  EXPECT_EQ(m.score.false_negatives, 0u);
}

TEST(MatchSegmentsTest, ThresholdIsInclusive) {
  // IoU exactly 0.5: 2 shared points, union 4.
  const std::vector<std::uint32_t> truth = {1, 1, 1, 0};
  const std::vector<std::uint32_t> predicted = {0, 4, 4, 4};
  EXPECT_EQ(MatchSegments(truth, predicted, 0.5).score.true_positives, 1u);
  EXPECT_EQ(MatchSegments(truth, predicted, 0.51).score.true_positives, 0u);
}

TEST(MatchSegmentsTest, GreedyByIouPrefersTheBetterPair) {
  // Truth 1 overlaps prediction 8 with IoU 3/7 and prediction 9 with IoU 2/8; truth 2 overlaps 9
  // with IoU 3/5. With a low threshold the pairs (2, 9) and then (1, 8) are chosen.
  const std::vector<std::uint32_t> truth = {1, 1, 1, 1, 1, 2, 2, 2, 0, 0};
  const std::vector<std::uint32_t> predicted = {8, 8, 8, 9, 9, 9, 9, 9, 8, 8};
  const MatchResult m = MatchSegments(truth, predicted, 0.1);
  ASSERT_EQ(m.matches.size(), 2u);
  EXPECT_EQ(m.matches[0].truth_id, 2u);
  EXPECT_EQ(m.matches[0].predicted_id, 9u);
  EXPECT_EQ(m.matches[1].truth_id, 1u);
  EXPECT_EQ(m.matches[1].predicted_id, 8u);
  EXPECT_NEAR(m.matches[0].iou, 3.0 / 5.0, 1e-12);
  EXPECT_NEAR(m.matches[1].iou, 3.0 / 7.0, 1e-12);
}

TEST(MatchSegmentsTest, EmptyMapsAndBadArguments) {
  const MatchResult none = MatchSegments({0, 0}, {0, 0});
  EXPECT_EQ(none.score.true_positives + none.score.false_positives + none.score.false_negatives,
            0u);
  EXPECT_THROW(MatchSegments({1}, {1, 1}), std::invalid_argument);
  EXPECT_THROW(MatchSegments({1}, {1}, 0.0), std::invalid_argument);
  EXPECT_THROW(MatchSegments({1}, {1}, 1.5), std::invalid_argument);
}

TEST(MosdLabelsTest, ObjectsPartsAndTable) {
  const std::vector<std::uint32_t> mosd = {0, 1, 3, 20, 21, 30, 39, 45};
  EXPECT_EQ(MosdObjectSegments(mosd, MosdLevel::kObject),
            (std::vector<std::uint32_t>{0, 0, 0, 2, 2, 3, 3, 4}));
  EXPECT_EQ(MosdObjectSegments(mosd, MosdLevel::kPart),
            (std::vector<std::uint32_t>{0, 0, 0, 20, 21, 30, 39, 45}));
  EXPECT_EQ(MosdTableMask(mosd),
            (std::vector<bool>{false, true, true, false, false, false, false, false}));
}

TEST(OurLabelsTest, TableAndObjects) {
  const std::vector<std::uint32_t> labels = {0, 1, 2, 3, 1};
  EXPECT_EQ(TableMask(labels), (std::vector<bool>{false, true, false, false, true}));
  EXPECT_EQ(ObjectSegments(labels), (std::vector<std::uint32_t>{0, 0, 2, 3, 0}));
}

}  // namespace
}  // namespace pickplace::segmentation
