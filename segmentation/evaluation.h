#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pickplace::segmentation {

/// Scoring of a segmentation against ground truth, point by point. A "segment map" is one id
/// per point, 0 meaning "in no segment"; ids need not be contiguous. Used by the benchmark and by
/// tests that check segmentations on labelled clouds.

/// Intersection over union of two point sets given as masks of equal length; 1 when both are
/// empty. Throws std::invalid_argument when the lengths differ.
double MaskIou(const std::vector<bool>& a, const std::vector<bool>& b);

/// One matched pair of segments.
struct SegmentMatch {
  std::uint32_t truth_id = 0;
  std::uint32_t predicted_id = 0;
  double iou = 0.0;
};

/// Detection counts: a truth segment matched one-to-one to a predicted one at IoU >= the
/// threshold is a true positive; unmatched truth segments are false negatives, unmatched
/// predicted ones false positives. Counts add up over scenes (micro-averaging).
struct DetectionScore {
  std::size_t true_positives = 0;
  std::size_t false_positives = 0;
  std::size_t false_negatives = 0;

  /// TP / (TP + FP); 1 when nothing was predicted and nothing was missed, 0 when nothing was
  /// predicted but something was there.
  double Precision() const;
  /// TP / (TP + FN); 1 when there was nothing to find.
  double Recall() const;
  /// Harmonic mean of precision and recall (0 when both are 0).
  double F1() const;

  DetectionScore& operator+=(const DetectionScore& other);
};

/// The result of matching two segment maps.
struct MatchResult {
  DetectionScore score;
  std::vector<SegmentMatch> matches;  ///< by decreasing IoU
  std::size_t truth_segments = 0;
  std::size_t predicted_segments = 0;
};

/// Matches the segments of `truth` and `predicted` (segment maps of equal length) one-to-one:
/// pairs are taken greedily by decreasing IoU (ties by smaller truth id, then predicted id), each
/// segment at most once, and only pairs with IoU >= `min_iou` count. For min_iou > 0.5 the
/// greedy matching is the unique maximum matching, since a segment can then overlap at most one
/// other segment that much. Throws std::invalid_argument when the lengths differ or min_iou is not
/// in (0, 1].
MatchResult MatchSegments(const std::vector<std::uint32_t>& truth,
                          const std::vector<std::uint32_t>& predicted, double min_iou = 0.5);

/// How the labels of the modified Object Segmentation Database (mOSD, Richtsfeld et al. 2012,
/// relabelled by Alexandrov) are read: 0 invalid, 1-9 table parts, 20-29 first object's parts,
/// 30-39 second object's, and so on.
enum class MosdLevel {
  kObject,  ///< one segment per object: label / 10
  kPart,    ///< one segment per part label (an occluded object's pieces, a mug's handle)
};

/// The object (or part) segment map of mOSD labels: labels >= 20 become label / 10 (kObject) or
/// the label itself (kPart); everything else 0.
std::vector<std::uint32_t> MosdObjectSegments(const std::vector<std::uint32_t>& mosd_labels,
                                              MosdLevel level);

/// Mask of mOSD table points (labels 1-9).
std::vector<bool> MosdTableMask(const std::vector<std::uint32_t>& mosd_labels);

/// Our label convention (0 unassigned, 1 table, 2.. objects): the table mask.
std::vector<bool> TableMask(const std::vector<std::uint32_t>& labels);

/// Our label convention: the object segment map (labels >= 2 kept, 0 and 1 become 0).
std::vector<std::uint32_t> ObjectSegments(const std::vector<std::uint32_t>& labels);

}  // namespace pickplace::segmentation
