#include "segmentation/object_segmenter.h"

#include <map>
#include <stdexcept>

#include <gtest/gtest.h>

#include "drivers/pcd/pcd_io.h"
#include "segmentation/evaluation.h"
#include "tests/segmentation/synthetic_scene.h"
#include "tests/support/datasets.h"

namespace pickplace::segmentation {
namespace {

using testing::AddBox;
using testing::AddCylinder;
using testing::AddLyingCylinder;
using testing::kTableTopZ;

struct SegmentRun {
  SurfaceSamples samples;
  TableSamples table;
  ObjectSamples objects;
};

SegmentRun SegmentSamples(const worldmodel::PointCloud& cloud,
                          const ObjectSegmenterParams& params = {}) {
  SegmentRun run;
  run.samples = SampleSurface(cloud, SamplingParams{});
  const std::optional<TableSamples> table =
      FindTableInSamples(run.samples, TableFinderParams{}, NoiseModel{}, std::nullopt);
  if (!table) throw std::runtime_error("no table in the test scene");
  run.table = *table;
  run.objects =
      SegmentObjectsInSamples(run.samples, run.table, TableFinderParams{}, params, NoiseModel{});
  return run;
}

// Sample-level truth: the object most of a sample's points belong to (0: none).
std::vector<std::uint32_t> SampleTruth(const SegmentRun& run, const testing::RenderedScene& r) {
  std::vector<std::map<int, int>> votes(run.samples.size());
  for (std::size_t i = 0; i < r.truth.size(); ++i) {
    const std::int32_t k = run.samples.sample_of_point[i];
    if (k >= 0) ++votes[k][r.truth[i]];
  }
  std::vector<std::uint32_t> out(run.samples.size(), 0);
  for (std::size_t k = 0; k < votes.size(); ++k) {
    int best = 0, best_id = -1;
    for (const auto& [id, n] : votes[k]) {
      if (n > best) {
        best = n;
        best_id = id;
      }
    }
    out[k] = best_id >= 1 ? static_cast<std::uint32_t>(best_id) : 0;
  }
  return out;
}

std::vector<std::uint32_t> Predicted(const SegmentRun& run) {
  std::vector<std::uint32_t> out(run.samples.size(), 0);
  for (std::size_t k = 0; k < out.size(); ++k) {
    if (run.objects.object_of_sample[k] >= 0) {
      out[k] = static_cast<std::uint32_t>(run.objects.object_of_sample[k]) + 1;
    }
  }
  return out;
}

// Every true object found, one-to-one, with sample IoU >= min_iou, and nothing else.
void ExpectObjects(const SegmentRun& run, const testing::RenderedScene& r, std::size_t count,
                   double min_iou = 0.85) {
  EXPECT_EQ(run.objects.count, count);
  const MatchResult m = MatchSegments(SampleTruth(run, r), Predicted(run), min_iou);
  EXPECT_EQ(m.truth_segments, count);
  EXPECT_EQ(m.score.true_positives, count);
  EXPECT_EQ(m.score.false_positives, 0u);
}

TEST(ObjectSegmenterTest, SeparateBoxesAndACan) {
  testing::SyntheticScene scene = testing::TableScene();
  AddBox(scene, "tall", 0.85, 0.15, {0.08, 0.15, 0.2}, 0.3, {200, 40, 40});
  AddBox(scene, "flat", 0.95, -0.1, {0.12, 0.06, 0.1}, -0.5, {40, 200, 40});
  AddCylinder(scene, "can", 0.8, -0.2, 0.035, 0.11, {40, 40, 200});
  const testing::RenderedScene r = testing::Render(scene);
  const SegmentRun run = SegmentSamples(r.cloud);
  ExpectObjects(run, r, 3);
  // Object ids go by decreasing size: the tall box first.
  const std::vector<std::uint32_t> truth = SampleTruth(run, r);
  std::size_t tall_as_first = 0, tall = 0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    if (truth[k] != 1) continue;
    ++tall;
    tall_as_first += run.objects.object_of_sample[k] == 0 ? 1 : 0;
  }
  EXPECT_GT(tall_as_first, 0.9 * tall);
}

TEST(ObjectSegmenterTest, TouchingBoxesMeetAtAConcaveEdge) {
  // Side by side, the right one set back by 3 cm: a plain Euclidean clustering merges them.
  testing::SyntheticScene scene = testing::TableScene();
  AddBox(scene, "left", 0.9, 0.06, {0.1, 0.12, 0.2}, 0.0, {200, 40, 40});
  AddBox(scene, "right", 0.93, -0.06, {0.1, 0.12, 0.15}, 0.0, {40, 200, 40});
  const testing::RenderedScene r = testing::Render(scene);
  ExpectObjects(SegmentSamples(r.cloud), r, 2);
}

TEST(ObjectSegmenterTest, StackedBoxesStaySeparate) {
  testing::SyntheticScene scene = testing::TableScene();
  AddBox(scene, "bottom", 0.9, 0.0, {0.15, 0.25, 0.06}, 0.0, {200, 40, 40});
  AddBox(scene, "top", 0.92, 0.0, {0.08, 0.16, 0.06}, 0.3, {40, 200, 40}, kTableTopZ + 0.06);
  const testing::RenderedScene r = testing::Render(scene);
  ExpectObjects(SegmentSamples(r.cloud), r, 2);
}

TEST(ObjectSegmenterTest, BoxAgainstACan) {
  testing::SyntheticScene scene = testing::TableScene();
  AddBox(scene, "box", 0.9, 0.06, {0.1, 0.1, 0.15}, 0.0, {200, 40, 40});
  AddCylinder(scene, "can", 0.9, -0.035, 0.035, 0.12, {40, 200, 40});
  const testing::RenderedScene r = testing::Render(scene);
  ExpectObjects(SegmentSamples(r.cloud), r, 2);
}

TEST(ObjectSegmenterTest, PiecesCutApartByAnOccluderAreJoined) {
  // A can lying across the view behind an upright box: two visible pieces of one object.
  testing::SyntheticScene scene = testing::TableScene();
  AddLyingCylinder(scene, "can", 1.0, 0.0, 0.035, 0.3, {220, 160, 30});
  AddBox(scene, "occluder", 0.85, 0.0, {0.05, 0.06, 0.2}, 0.0, {120, 120, 120});
  const testing::RenderedScene r = testing::Render(scene);
  const SegmentRun joined = SegmentSamples(r.cloud);
  ExpectObjects(joined, r, 2);
  EXPECT_GE(joined.objects.occlusion_joins, 1u);

  ObjectSegmenterParams apart;
  apart.occlusion.enabled = false;
  EXPECT_EQ(SegmentSamples(r.cloud, apart).objects.count, 3u);
}

TEST(ObjectSegmenterTest, BoxCutApartByAnOccluderIsJoined) {
  testing::SyntheticScene scene = testing::TableScene();
  AddBox(scene, "long", 1.0, 0.0, {0.08, 0.3, 0.1}, 0.0, {200, 60, 60});
  AddBox(scene, "occluder", 0.85, 0.0, {0.05, 0.06, 0.2}, 0.0, {120, 120, 120});
  const testing::RenderedScene r = testing::Render(scene);
  ExpectObjects(SegmentSamples(r.cloud), r, 2);
}

TEST(ObjectSegmenterTest, UnorganizedCloudUsesKdTreeNeighbourhoods) {
  testing::SyntheticScene scene = testing::TableScene();
  AddBox(scene, "tall", 0.85, 0.15, {0.08, 0.15, 0.2}, 0.3, {200, 40, 40});
  AddBox(scene, "flat", 0.95, -0.1, {0.12, 0.06, 0.1}, -0.5, {40, 200, 40});
  AddCylinder(scene, "can", 0.8, -0.2, 0.035, 0.11, {40, 40, 200});
  const testing::RenderedScene r = testing::Unorganized(testing::Render(scene));
  const SegmentRun run = SegmentSamples(r.cloud);
  EXPECT_FALSE(run.samples.organized);
  ExpectObjects(run, r, 3);
}

TEST(ObjectSegmenterTest, MinimumObjectSize) {
  testing::SyntheticScene scene = testing::TableScene();
  AddBox(scene, "big", 0.85, 0.1, {0.1, 0.15, 0.2}, 0.0, {200, 40, 40});
  AddBox(scene, "small", 0.9, -0.15, {0.03, 0.03, 0.03}, 0.0, {40, 200, 40});
  const testing::RenderedScene r = testing::Render(scene);
  EXPECT_EQ(SegmentSamples(r.cloud).objects.count, 2u);
  ObjectSegmenterParams params;
  params.filter.min_points = 3000;  // more than the small box has
  EXPECT_EQ(SegmentSamples(r.cloud, params).objects.count, 1u);
}

TEST(ObjectSegmenterTest, RealPotsInsideAndOutsideAreOneObject) {
  // learn36: a tin, a bowl and a pot; the insides of bowl and pot are concave segments.
  const drivers::PcdContents c =
      drivers::ReadPcd(::pickplace::testing::ShippedCloud("learn36.pcd"));
  const SegmentRun run = SegmentSamples(c.cloud);
  EXPECT_EQ(run.objects.count, 3u);
  EXPECT_GE(run.objects.container_joins, 1u);
  ObjectSegmenterParams apart;
  apart.containers.enabled = false;
  apart.appendages.max_points = 0;
  EXPECT_GT(SegmentSamples(c.cloud, apart).objects.count, 3u);
}

TEST(ObjectSegmenterTest, RejectsBadParametersAndForeignTables) {
  testing::SyntheticScene scene = testing::TableScene();
  AddBox(scene, "box", 0.9, 0.0, {0.1, 0.1, 0.1}, 0.0, {200, 40, 40});
  const testing::RenderedScene r = testing::Render(scene);
  SegmentRun run = SegmentSamples(r.cloud);
  ObjectSegmenterParams bad;
  bad.pieces.cell_size = 0;
  EXPECT_THROW(
      SegmentObjectsInSamples(run.samples, run.table, TableFinderParams{}, bad, NoiseModel{}),
      std::invalid_argument);
  bad = ObjectSegmenterParams{};
  bad.occlusion.min_colour_similarity = 2.0;
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
  TableSamples foreign = run.table;
  foreign.is_table.resize(10);
  EXPECT_THROW(SegmentObjectsInSamples(run.samples, foreign, TableFinderParams{},
                                       ObjectSegmenterParams{}, NoiseModel{}),
               std::invalid_argument);
}

}  // namespace
}  // namespace pickplace::segmentation
