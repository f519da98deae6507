#include "segmentation/evaluation.h"

#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace pickplace::segmentation {

double MaskIou(const std::vector<bool>& a, const std::vector<bool>& b) {
  if (a.size() != b.size()) {
    throw std::invalid_argument("MaskIou: masks of " + std::to_string(a.size()) + " and " +
                                std::to_string(b.size()) + " points");
  }
  std::size_t intersection = 0;
  std::size_t union_count = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    intersection += (a[i] && b[i]) ? 1 : 0;
    union_count += (a[i] || b[i]) ? 1 : 0;
  }
  return union_count == 0 ? 1.0
                          : static_cast<double>(intersection) / static_cast<double>(union_count);
}

double DetectionScore::Precision() const {
  const std::size_t predicted = true_positives + false_positives;
  if (predicted == 0) return false_negatives == 0 ? 1.0 : 0.0;
  return static_cast<double>(true_positives) / static_cast<double>(predicted);
}

double DetectionScore::Recall() const {
  const std::size_t truth = true_positives + false_negatives;
  if (truth == 0) return 1.0;
  return static_cast<double>(true_positives) / static_cast<double>(truth);
}

double DetectionScore::F1() const {
  const double p = Precision();
  const double r = Recall();
  return p + r > 0.0 ? 2.0 * p * r / (p + r) : 0.0;
}

DetectionScore& DetectionScore::operator+=(const DetectionScore& other) {
  true_positives += other.true_positives;
  false_positives += other.false_positives;
  false_negatives += other.false_negatives;
  return *this;
}

MatchResult MatchSegments(const std::vector<std::uint32_t>& truth,
                          const std::vector<std::uint32_t>& predicted, double min_iou) {
  if (truth.size() != predicted.size()) {
    throw std::invalid_argument("MatchSegments: " + std::to_string(truth.size()) +
                                " truth labels and " + std::to_string(predicted.size()) +
                                " predicted labels");
  }
  if (!(min_iou > 0.0 && min_iou <= 1.0)) {
    throw std::invalid_argument("MatchSegments: min_iou must be in (0, 1], got " +
                                std::to_string(min_iou));
  }
  std::map<std::uint32_t, std::size_t> truth_size;
  std::map<std::uint32_t, std::size_t> predicted_size;
  std::unordered_map<std::uint64_t, std::size_t> intersection;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const std::uint32_t t = truth[i];
    const std::uint32_t p = predicted[i];
    if (t != 0) ++truth_size[t];
    if (p != 0) ++predicted_size[p];
    if (t != 0 && p != 0) ++intersection[(static_cast<std::uint64_t>(t) << 32) | p];
  }

  std::vector<SegmentMatch> candidates;
  for (const auto& [key, count] : intersection) {
    SegmentMatch m;
    m.truth_id = static_cast<std::uint32_t>(key >> 32);
    m.predicted_id = static_cast<std::uint32_t>(key & 0xffffffffu);
    const double united =
        static_cast<double>(truth_size[m.truth_id] + predicted_size[m.predicted_id] - count);
    m.iou = static_cast<double>(count) / united;
    if (m.iou >= min_iou) candidates.push_back(m);
  }
  std::sort(candidates.begin(), candidates.end(), [](const SegmentMatch& a, const SegmentMatch& b) {
    if (a.iou != b.iou) return a.iou > b.iou;
    if (a.truth_id != b.truth_id) return a.truth_id < b.truth_id;
    return a.predicted_id < b.predicted_id;
  });

  MatchResult result;
  result.truth_segments = truth_size.size();
  result.predicted_segments = predicted_size.size();
  std::set<std::uint32_t> used_truth;
  std::set<std::uint32_t> used_predicted;
  for (const SegmentMatch& m : candidates) {
    if (used_truth.count(m.truth_id) || used_predicted.count(m.predicted_id)) continue;
    used_truth.insert(m.truth_id);
    used_predicted.insert(m.predicted_id);
    result.matches.push_back(m);
  }
  result.score.true_positives = result.matches.size();
  result.score.false_negatives = result.truth_segments - result.matches.size();
  result.score.false_positives = result.predicted_segments - result.matches.size();
  return result;
}

std::vector<std::uint32_t> MosdObjectSegments(const std::vector<std::uint32_t>& mosd_labels,
                                              MosdLevel level) {
  std::vector<std::uint32_t> out(mosd_labels.size(), 0);
  for (std::size_t i = 0; i < mosd_labels.size(); ++i) {
    const std::uint32_t l = mosd_labels[i];
    if (l >= 20) out[i] = level == MosdLevel::kObject ? l / 10 : l;
  }
  return out;
}

std::vector<bool> MosdTableMask(const std::vector<std::uint32_t>& mosd_labels) {
  std::vector<bool> out(mosd_labels.size(), false);
  for (std::size_t i = 0; i < mosd_labels.size(); ++i) {
    out[i] = mosd_labels[i] >= 1 && mosd_labels[i] <= 9;
  }
  return out;
}

std::vector<bool> TableMask(const std::vector<std::uint32_t>& labels) {
  std::vector<bool> out(labels.size(), false);
  for (std::size_t i = 0; i < labels.size(); ++i) out[i] = labels[i] == 1;
  return out;
}

std::vector<std::uint32_t> ObjectSegments(const std::vector<std::uint32_t>& labels) {
  std::vector<std::uint32_t> out(labels.size(), 0);
  for (std::size_t i = 0; i < labels.size(); ++i) out[i] = labels[i] >= 2 ? labels[i] : 0;
  return out;
}

}  // namespace pickplace::segmentation
