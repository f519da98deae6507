#include "segmentation/tabletop_segmenter.h"

#include <cmath>
#include <map>
#include <random>
#include <set>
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
using testing::kTableTopZ;
using worldmodel::PointCloud;

testing::SyntheticScene ThreeObjects() {
  testing::SyntheticScene scene = testing::TableScene();
  AddBox(scene, "tall", 0.85, 0.15, {0.08, 0.15, 0.2}, 0.3, {200, 40, 40});
  AddBox(scene, "flat", 0.95, -0.1, {0.12, 0.06, 0.1}, -0.5, {40, 200, 40});
  AddCylinder(scene, "can", 0.8, -0.2, 0.035, 0.11, {40, 40, 200});
  return scene;
}

// Labels and objects agree, objects are numbered 2, 3, ... by their index.
void ExpectConsistent(const SegmentationResult& result, std::size_t points) {
  ASSERT_EQ(result.labels.size(), points);
  for (std::size_t o = 0; o < result.objects.size(); ++o) {
    const SegmentedObject& object = result.objects[o];
    EXPECT_EQ(object.label, kFirstObjectLabel + o);
    for (std::uint32_t i : object.indices) ASSERT_EQ(result.labels[i], object.label);
  }
  std::size_t labelled = 0;
  for (std::uint32_t l : result.labels) {
    ASSERT_LT(l, kFirstObjectLabel + result.objects.size());
    labelled += l >= kFirstObjectLabel ? 1 : 0;
  }
  std::size_t indexed = 0;
  for (const auto& o : result.objects) indexed += o.indices.size();
  EXPECT_EQ(labelled, indexed);
}

TEST(TabletopSegmenterTest, SyntheticSceneInTheCameraFrame) {
  const testing::RenderedScene r = testing::Render(ThreeObjects());
  const SegmentationResult result = Segment(r.cloud);
  ASSERT_EQ(result.status, SegmentationStatus::kOk);
  ExpectConsistent(result, r.cloud.size());
  EXPECT_EQ(result.objects.size(), 3u);
  EXPECT_GT(MaskIou(TableMask(result.labels), testing::TruthTable(r)), 0.97);
  const MatchResult m = MatchSegments(testing::TruthObjects(r), ObjectSegments(result.labels), 0.9);
  EXPECT_EQ(m.score.true_positives, 3u);
  EXPECT_EQ(m.score.false_positives, 0u);
  const SegmentationTimings& t = result.timings;
  EXPECT_GE(t.total_ms, t.sampling_ms + t.table_ms + t.objects_ms + t.labels_ms + t.shapes_ms);
  EXPECT_GT(t.sampling_ms, 0.0);
}

TEST(TabletopSegmenterTest, BaseFrameGivesGravityAlignedShapes) {
  const testing::SyntheticScene scene = ThreeObjects();
  const testing::RenderedScene r = testing::Render(scene);
  SegmentationParams params;
  params.frame = WorkFrame::kBase;
  params.table.up = Eigen::Vector3d::UnitZ();
  const SegmentationResult result = Segment(r.cloud, params);
  ASSERT_EQ(result.status, SegmentationStatus::kOk);
  EXPECT_NEAR(result.table->height_m, kTableTopZ, 0.003);
  ASSERT_EQ(result.objects.size(), 3u);
  // Match each true solid to the object whose box centre is nearest.
  for (std::size_t k = 1; k < scene.solids.size(); ++k) {
    const Eigen::Vector3d truth = worldmodel::PoseOf(scene.solids[k].shape).translation();
    const SegmentedObject* best = nullptr;
    for (const auto& o : result.objects) {
      if (!best || (o.shape.box.center() - truth).head<2>().norm() <
                       (best->shape.box.center() - truth).head<2>().norm()) {
        best = &o;
      }
    }
    const worldmodel::OrientedBox& box = best->shape.box;
    EXPECT_NEAR(box.pose().linear().col(2).z(), 1.0, 1e-9);
    EXPECT_NEAR(box.center().z(), truth.z(), 0.01) << scene.solids[k].id;
    const worldmodel::OrientedBox truth_box = worldmodel::BoundingBox(scene.solids[k].shape);
    EXPECT_NEAR(box.size().z(), truth_box.size().z(), 0.01) << scene.solids[k].id;
    if (scene.solids[k].id == "can") {
      ASSERT_TRUE(best->shape.cylinder.has_value());
      EXPECT_NEAR(best->shape.cylinder->radius(), 0.035, 0.004);
      EXPECT_NEAR((best->shape.cylinder->center() - truth).head<2>().norm(), 0.0, 0.005);
    } else {
      EXPECT_FALSE(best->shape.cylinder.has_value()) << scene.solids[k].id;
      // Seen from one side, the footprint is still the whole box (the top face shows it).
      EXPECT_NEAR((box.center() - truth).head<2>().norm(), 0.0, 0.01) << scene.solids[k].id;
      EXPECT_NEAR(box.size().head<2>().norm(), truth_box.size().head<2>().norm(), 0.015)
          << scene.solids[k].id;
    }
  }
}

TEST(TabletopSegmenterTest, UnorganizedCloud) {
  const testing::RenderedScene r = testing::Unorganized(testing::Render(ThreeObjects()));
  const SegmentationResult result = Segment(r.cloud);
  ASSERT_EQ(result.status, SegmentationStatus::kOk);
  ExpectConsistent(result, r.cloud.size());
  EXPECT_EQ(result.objects.size(), 3u);
  EXPECT_GT(MaskIou(TableMask(result.labels), testing::TruthTable(r)), 0.95);
  EXPECT_EQ(MatchSegments(testing::TruthObjects(r), ObjectSegments(result.labels), 0.9)
                .score.true_positives,
            3u);
}

TEST(TabletopSegmenterTest, SegmentOnAKnownTableAgreesWithSegment) {
  const testing::RenderedScene r = testing::Render(ThreeObjects());
  const SegmentationResult full = Segment(r.cloud);
  ASSERT_EQ(full.status, SegmentationStatus::kOk);
  const SegmentationResult on_table = SegmentOnTable(r.cloud, *full.table);
  ASSERT_EQ(on_table.status, SegmentationStatus::kOk);
  EXPECT_EQ(on_table.objects.size(), full.objects.size());
  const MatchResult m =
      MatchSegments(ObjectSegments(full.labels), ObjectSegments(on_table.labels), 0.95);
  EXPECT_EQ(m.score.true_positives, full.objects.size());
  Table broken = *full.table;
  broken.hull.resize(2);
  EXPECT_THROW(SegmentOnTable(r.cloud, broken), std::invalid_argument);
}

TEST(TabletopSegmenterTest, IsDeterministic) {
  const testing::RenderedScene r = testing::Render(ThreeObjects());
  EXPECT_EQ(Segment(r.cloud).labels, Segment(r.cloud).labels);
}

TEST(TabletopSegmenterTest, BadInputGivesAStatus) {
  const SegmentationResult empty = Segment(PointCloud{});
  EXPECT_EQ(empty.status, SegmentationStatus::kNoValidPoints);
  EXPECT_TRUE(empty.labels.empty());
  EXPECT_TRUE(empty.objects.empty());

  PointCloud nan;
  nan.width = 640;
  nan.height = 480;
  nan.points.assign(640 * 480, Eigen::Vector3f::Constant(NAN));
  const SegmentationResult all_nan = Segment(nan);
  EXPECT_EQ(all_nan.status, SegmentationStatus::kNoValidPoints);
  EXPECT_EQ(all_nan.labels, std::vector<std::uint32_t>(nan.size(), kUnassignedLabel));

  PointCloud ball;  // no plane in view
  std::mt19937 rng(9);
  std::normal_distribution<float> g(0.0f, 1.0f);
  for (int i = 0; i < 30000; ++i) {
    ball.points.push_back(Eigen::Vector3f(0, 0, 1.5f) +
                          0.3f * Eigen::Vector3f(g(rng), g(rng), g(rng)).normalized());
  }
  ball.width = static_cast<std::uint32_t>(ball.points.size());
  const SegmentationResult no_table = Segment(ball);
  EXPECT_EQ(no_table.status, SegmentationStatus::kNoTable);
  EXPECT_FALSE(no_table.table.has_value());
  EXPECT_EQ(no_table.labels, std::vector<std::uint32_t>(ball.size(), kUnassignedLabel));
  EXPECT_EQ(SegmentationStatusName(no_table.status), "no table");
}

TEST(TabletopSegmenterTest, MisuseThrows) {
  PointCloud inconsistent;
  inconsistent.width = 4;
  inconsistent.height = 4;
  inconsistent.points.assign(15, Eigen::Vector3f::Zero());
  EXPECT_THROW(Segment(inconsistent), std::invalid_argument);
  PointCloud colours;
  colours.width = 2;
  colours.points.assign(2, Eigen::Vector3f::Ones());
  colours.colours.resize(1);
  EXPECT_THROW(Segment(colours), std::invalid_argument);
  SegmentationParams params;
  params.objects.prism.max_height_m = -1.0;
  EXPECT_THROW(Segment(PointCloud{}, params), std::invalid_argument);
  params = SegmentationParams{};
  params.shapes.top_quantile = 2.0;
  EXPECT_THROW(Segment(PointCloud{}, params), std::invalid_argument);
}

TEST(TabletopSegmenterTest, RealMugSceneHasTheTableAndOneObject) {
  const drivers::PcdContents c =
      drivers::ReadPcd(::pickplace::testing::ShippedCloud("table_scene_mug_stereo_textured.pcd"));
  const SegmentationResult result = Segment(c.cloud);
  ASSERT_EQ(result.status, SegmentationStatus::kOk);
  ExpectConsistent(result, c.cloud.size());
  EXPECT_EQ(result.objects.size(), 1u);
  EXPECT_GT(std::count(result.labels.begin(), result.labels.end(), kTableLabel), 100000);
  ASSERT_FALSE(result.objects.empty());
  // A mug: about 8-13 cm across and 10 cm high.
  const Eigen::Vector3d size = result.objects[0].shape.box.size();
  EXPECT_GT(size.z(), 0.07);
  EXPECT_LT(size.z(), 0.14);
  EXPECT_LT(size.head<2>().maxCoeff(), 0.16);
}

struct MosdCase {
  int index;
  std::size_t objects;
};

class MosdTest : public ::testing::TestWithParam<MosdCase> {};

TEST_P(MosdTest, TableAndObjectsMatchTheLabels) {
  PICKPLACE_REQUIRE_MOSD_SET();
  const MosdCase param = GetParam();
  const drivers::PcdContents c = drivers::ReadPcd(::pickplace::testing::MosdSetCloud(param.index));
  const SegmentationResult result = Segment(c.cloud);
  ASSERT_EQ(result.status, SegmentationStatus::kOk);
  ExpectConsistent(result, c.cloud.size());
  EXPECT_GT(MaskIou(TableMask(result.labels), MosdTableMask(c.labels)), 0.95);
  EXPECT_EQ(result.objects.size(), param.objects);
  const MatchResult m = MatchSegments(MosdObjectSegments(c.labels, MosdLevel::kObject),
                                      ObjectSegments(result.labels));
  EXPECT_EQ(m.truth_segments, param.objects);
  EXPECT_EQ(m.score.true_positives, param.objects);
}

// The parts level of one run: the objects are unchanged, every part lies inside one object, and
// the parts match the dataset's part labels at least as well as the objects do (better where an
// occluder cuts an object in two or a mug has a handle).
TEST(TabletopSegmenterTest, PartsNestInObjectsAndMatchTheTruthsParts) {
  PICKPLACE_REQUIRE_MOSD_SET();
  std::size_t object_level_hits = 0, part_level_hits = 0;
  for (int index : {30, 33}) {
    const drivers::PcdContents c = drivers::ReadPcd(::pickplace::testing::MosdSetCloud(index));
    const SegmentationResult plain = Segment(c.cloud);
    EXPECT_TRUE(plain.part_labels.empty());
    SegmentationParams params;
    params.objects.report_parts = true;
    const SegmentationResult two = Segment(c.cloud, params);
    ASSERT_EQ(two.status, SegmentationStatus::kOk);
    EXPECT_EQ(two.labels, plain.labels) << "asking for parts must not change the objects";
    ASSERT_EQ(two.part_labels.size(), c.cloud.size());
    EXPECT_GE(two.diagnostics.part_count, two.objects.size());
    std::map<std::uint32_t, std::set<std::uint32_t>> objects_of_part;
    for (std::size_t i = 0; i < c.cloud.size(); ++i) {
      if (two.part_labels[i] >= kFirstObjectLabel) {
        objects_of_part[two.part_labels[i]].insert(two.labels[i]);
      }
    }
    for (const auto& [part, objects] : objects_of_part) {
      EXPECT_EQ(objects.size(), 1u) << "learn" << index << " part " << part;
      EXPECT_GE(*objects.begin(), kFirstObjectLabel);
    }
    const auto truth_parts = MosdObjectSegments(c.labels, MosdLevel::kPart);
    object_level_hits +=
        MatchSegments(truth_parts, ObjectSegments(two.labels)).score.true_positives;
    part_level_hits +=
        MatchSegments(truth_parts, ObjectSegments(two.part_labels)).score.true_positives;
  }
  EXPECT_GT(part_level_hits, object_level_hits);
}

// One scene per category: boxes, stacked boxes, occluded objects, cylindrical objects.
INSTANTIATE_TEST_SUITE_P(LearnScenes, MosdTest,
                         ::testing::Values(MosdCase{13, 3}, MosdCase{21, 3}, MosdCase{30, 2},
                                           MosdCase{33, 5}),
                         [](const ::testing::TestParamInfo<MosdCase>& case_info) {
                           return "learn" + std::to_string(case_info.param.index);
                         });

}  // namespace
}  // namespace pickplace::segmentation
