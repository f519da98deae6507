// Accuracy and speed of the camera-frame tabletop segmentation on the labelled mOSD clouds, side
// by side with the classic ROS tabletop pipeline built from PCL (the anchor), scored by the same
// code (segmentation/evaluation.h). A plain program that prints a table.
//
//   segmentation_bench [--repeats N] [--datasets DIR]
//
// Times are wall-clock per cloud, excluding file I/O (and, for the anchor, the conversion to a
// PCL cloud), on one thread: our segmenter is single-threaded, and the anchor uses PCL's
// single-threaded classes (NormalEstimation, not NormalEstimationOMP).

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include <pcl/ModelCoefficients.h>
#include <pcl/common/io.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/project_inliers.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/extract_polygonal_prism_data.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <pcl/surface/convex_hull.h>

#include "drivers/pcd/pcd_io.h"
#include "segmentation/evaluation.h"
#include "segmentation/tabletop_segmenter.h"

namespace {

using pickplace::segmentation::DetectionScore;
using pickplace::segmentation::MatchSegments;
using pickplace::segmentation::MosdLevel;
using Clock = std::chrono::steady_clock;
using PclCloud = pcl::PointCloud<pcl::PointXYZ>;

constexpr int kCategories = 4;
const char* const kCategoryNames[kCategories] = {"boxes", "stacked", "occluded", "cylindrical"};

int CategoryOf(int learn_index) {
  if (learn_index <= 16) return 0;
  if (learn_index <= 24) return 1;
  if (learn_index <= 32) return 2;
  return 3;
}

// The anchor: the ROS tabletop pipeline (tabletop_object_detector's TabletopSegmentor) with its
// parameters: plane from a 1 cm voxel grid with k = 10 normals by SACSegmentationFromNormals
// (normal plane, RANSAC, 0.05 m, normal weight 0.1, 10000 iterations), convex hull of the projected
// inliers, polygonal prism 0.01-0.5 m above it on the full cloud, 3 mm voxel grid, Euclidean
// clusters at 0.03 m with at least 300 points. Labels at full resolution: a prism point takes the
// cluster of its 3 mm voxel; the other points within 0.05 m of the plane are the table.
std::vector<std::uint32_t> AnchorSegment(const PclCloud::ConstPtr& full,
                                         std::vector<bool>* plane_band = nullptr) {
  std::vector<std::uint32_t> labels(full->size(), 0);
  if (plane_band) plane_band->assign(full->size(), false);
  pcl::IndicesPtr finite(new pcl::Indices);
  for (std::size_t i = 0; i < full->size(); ++i) {
    const auto& p = (*full)[i];
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) {
      finite->push_back(static_cast<int>(i));
    }
  }
  if (finite->size() < 10) return labels;

  PclCloud::Ptr coarse(new PclCloud);
  pcl::VoxelGrid<pcl::PointXYZ> plane_grid;
  plane_grid.setInputCloud(full);
  plane_grid.setIndices(finite);
  plane_grid.setLeafSize(0.01f, 0.01f, 0.01f);
  plane_grid.filter(*coarse);

  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> estimation;
  estimation.setSearchMethod(tree);
  estimation.setKSearch(10);
  estimation.setInputCloud(coarse);
  estimation.compute(*normals);

  pcl::SACSegmentationFromNormals<pcl::PointXYZ, pcl::Normal> sac;
  sac.setModelType(pcl::SACMODEL_NORMAL_PLANE);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setDistanceThreshold(0.05);
  sac.setNormalDistanceWeight(0.1);
  sac.setMaxIterations(10000);
  sac.setOptimizeCoefficients(true);
  sac.setInputCloud(coarse);
  sac.setInputNormals(normals);
  pcl::PointIndices::Ptr inliers(new pcl::PointIndices);
  pcl::ModelCoefficients::Ptr plane(new pcl::ModelCoefficients);
  sac.segment(*inliers, *plane);
  if (inliers->indices.size() < 3 || plane->values.size() != 4) return labels;

  PclCloud::Ptr projected(new PclCloud);
  pcl::ProjectInliers<pcl::PointXYZ> project;
  project.setModelType(pcl::SACMODEL_PLANE);
  project.setInputCloud(coarse);
  project.setIndices(inliers);
  project.setModelCoefficients(plane);
  project.filter(*projected);
  PclCloud::Ptr hull(new PclCloud);
  pcl::ConvexHull<pcl::PointXYZ> chull;
  chull.setInputCloud(projected);
  chull.setDimension(2);
  chull.reconstruct(*hull);
  if (hull->size() < 3) return labels;

  pcl::PointIndices::Ptr above(new pcl::PointIndices);
  pcl::ExtractPolygonalPrismData<pcl::PointXYZ> prism;
  prism.setInputCloud(full);
  prism.setIndices(finite);
  prism.setInputPlanarHull(hull);
  prism.setHeightLimits(0.01, 0.5);
  prism.segment(*above);

  const float a = plane->values[0], b = plane->values[1], c = plane->values[2],
              d = plane->values[3];
  const float norm = std::sqrt(a * a + b * b + c * c);
  for (int i : *finite) {
    const auto& p = (*full)[i];
    if (std::abs(a * p.x + b * p.y + c * p.z + d) / norm <= 0.05f) {
      labels[i] = 1;
      if (plane_band) (*plane_band)[i] = true;
    }
  }
  if (above->indices.empty()) return labels;

  PclCloud::Ptr fine(new PclCloud);
  pcl::VoxelGrid<pcl::PointXYZ> cluster_grid;
  cluster_grid.setInputCloud(full);
  cluster_grid.setIndices(above);
  cluster_grid.setLeafSize(0.003f, 0.003f, 0.003f);
  cluster_grid.setSaveLeafLayout(true);
  cluster_grid.filter(*fine);

  std::vector<pcl::PointIndices> clusters;
  pcl::search::KdTree<pcl::PointXYZ>::Ptr cluster_tree(new pcl::search::KdTree<pcl::PointXYZ>);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> extraction;
  extraction.setClusterTolerance(0.03);
  extraction.setMinClusterSize(300);
  extraction.setMaxClusterSize(std::numeric_limits<int>::max());
  extraction.setSearchMethod(cluster_tree);
  extraction.setInputCloud(fine);
  extraction.extract(clusters);

  std::vector<int> cluster_of(fine->size(), -1);
  for (std::size_t k = 0; k < clusters.size(); ++k) {
    for (int i : clusters[k].indices) cluster_of[i] = static_cast<int>(k);
  }
  for (int i : above->indices) {
    const int voxel = cluster_grid.getCentroidIndex((*full)[i]);
    if (voxel >= 0 && voxel < static_cast<int>(cluster_of.size()) && cluster_of[voxel] >= 0) {
      labels[i] = 2 + static_cast<std::uint32_t>(cluster_of[voxel]);
    }
  }
  return labels;
}

PclCloud::Ptr ToPcl(const pickplace::worldmodel::PointCloud& cloud) {
  PclCloud::Ptr out(new PclCloud);
  out->width = cloud.width;
  out->height = cloud.height;
  out->is_dense = false;
  out->points.resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    out->points[i] = pcl::PointXYZ(cloud.points[i].x(), cloud.points[i].y(), cloud.points[i].z());
  }
  return out;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

struct Scene {
  std::string name;
  int category = 0;
  pickplace::drivers::PcdContents data;
  PclCloud::Ptr pcl;
};

// Accumulated scores of one method over some scenes.
struct Tally {
  double table_iou_sum = 0.0;
  int scenes = 0;
  DetectionScore object;
  DetectionScore part;
  std::vector<double> times_ms;
};

// A method's answer: per-point object labels, and optionally a second, finer level (parts) from
// the same run, which the per-part score then uses.
struct Labelling {
  std::vector<std::uint32_t> labels;
  std::vector<std::uint32_t> part_labels;
};
using Method = std::function<Labelling(const Scene&)>;

// Runs `method` `repeats` times on every scene and scores the last run; per-scene time is the
// median of the runs.
std::vector<Tally> Evaluate(const std::vector<Scene>& scenes, const Method& method, int repeats) {
  std::vector<Tally> tally(kCategories + 1);
  for (const Scene& scene : scenes) {
    std::vector<double> runs;
    Labelling answer;
    for (int r = 0; r < repeats; ++r) {
      const auto start = Clock::now();
      answer = method(scene);
      runs.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    }
    const auto& truth = scene.data.labels;
    const std::vector<std::uint32_t>& labels = answer.labels;
    const double iou = pickplace::segmentation::MaskIou(
        pickplace::segmentation::TableMask(labels), pickplace::segmentation::MosdTableMask(truth));
    const std::vector<std::uint32_t> predicted = pickplace::segmentation::ObjectSegments(labels);
    const DetectionScore object =
        MatchSegments(pickplace::segmentation::MosdObjectSegments(truth, MosdLevel::kObject),
                      predicted)
            .score;
    const DetectionScore part =
        MatchSegments(pickplace::segmentation::MosdObjectSegments(truth, MosdLevel::kPart),
                      answer.part_labels.empty()
                          ? predicted
                          : pickplace::segmentation::ObjectSegments(answer.part_labels))
            .score;
    for (int k : {scene.category, kCategories}) {
      tally[k].table_iou_sum += iou;
      ++tally[k].scenes;
      tally[k].object += object;
      tally[k].part += part;
      tally[k].times_ms.push_back(Median(runs));
    }
  }
  return tally;
}

void PrintRows(const char* method, const std::vector<Tally>& tally, bool with_time) {
  for (int k = 0; k <= kCategories; ++k) {
    const Tally& t = tally[k];
    if (t.scenes == 0) continue;
    std::printf("%-14s %-12s %3d  %6.3f   %5.3f %5.3f %5.3f   %5.3f %5.3f %5.3f", method,
                k < kCategories ? kCategoryNames[k] : "all", t.scenes, t.table_iou_sum / t.scenes,
                t.object.Precision(), t.object.Recall(), t.object.F1(), t.part.Precision(),
                t.part.Recall(), t.part.F1());
    if (with_time) std::printf("   %8.1f", Median(t.times_ms));
    std::printf("\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 3;
  std::string datasets = PICKPLACE_SHARED_DATASETS;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--repeats" && i + 1 < argc) {
      repeats = std::max(1, std::atoi(argv[++i]));
    } else if (arg == "--datasets" && i + 1 < argc) {
      datasets = argv[++i];
    } else {
      std::fprintf(stderr, "usage: segmentation_bench [--repeats N] [--datasets DIR]\n");
      return 2;
    }
  }

  if (!std::filesystem::is_directory(datasets + "/mosd-learn")) {
    std::fprintf(stderr,
                 "segmentation_bench: the mOSD learning set is not at %s/mosd-learn (it sits in "
                 "../shared/datasets beside the checkout, or pass --datasets DIR): not run\n",
                 datasets.c_str());
    return 1;
  }
  std::vector<Scene> scenes;
  try {
    for (int i = 0; i <= 44; ++i) {
      Scene scene;
      scene.name = "learn" + std::to_string(i);
      scene.category = CategoryOf(i);
      scene.data = pickplace::drivers::ReadPcd(datasets + "/mosd-learn/" + scene.name + ".pcd");
      scene.pcl = ToPcl(scene.data.cloud);
      scenes.push_back(std::move(scene));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "segmentation_bench: %s\n", e.what());
    return 1;
  }

  const pickplace::segmentation::SegmentationParams ours_params;
  pickplace::segmentation::SegmentationParams parts_params;
  parts_params.objects.occlusion.enabled = false;
  parts_params.objects.containers.enabled = false;
  parts_params.objects.appendages.max_points = 0;
  pickplace::segmentation::SegmentationParams two_level_params;
  two_level_params.objects.report_parts = true;
  const Method ours = [&](const Scene& s) {
    return Labelling{pickplace::segmentation::Segment(s.data.cloud, ours_params).labels, {}};
  };
  const Method two_level = [&](const Scene& s) {
    auto r = pickplace::segmentation::Segment(s.data.cloud, two_level_params);
    return Labelling{std::move(r.labels), std::move(r.part_labels)};
  };
  const Method parts = [&](const Scene& s) {
    return Labelling{pickplace::segmentation::Segment(s.data.cloud, parts_params).labels, {}};
  };
  const Method anchor = [](const Scene& s) { return Labelling{AnchorSegment(s.pcl), {}}; };

  const std::vector<Tally> ours_tally = Evaluate(scenes, ours, repeats);
  const std::vector<Tally> anchor_tally = Evaluate(scenes, anchor, repeats);
  const std::vector<Tally> parts_tally = Evaluate(scenes, parts, 1);
  const std::vector<Tally> two_level_tally = Evaluate(scenes, two_level, repeats);

  std::printf(
      "mOSD learn set, %zu organized 640x480 clouds; detections at IoU >= 0.5, one-to-one; "
      "P/R/F1 summed over the scenes of a row; table IoU averaged over them;\n"
      "time: median over the clouds of a row of the median of %d runs, excluding file I/O, one "
      "thread.\n\n",
      scenes.size(), repeats);
  std::printf("%-14s %-12s %3s  %6s   %-17s   %-17s   %8s\n", "", "", "", "table", "per object",
              "per part", "time");
  std::printf("%-14s %-12s %3s  %6s   %5s %5s %5s   %5s %5s %5s   %8s\n", "method", "category", "n",
              "IoU", "P", "R", "F1", "P", "R", "F1", "ms/cloud");
  PrintRows("ours", ours_tally, true);
  PrintRows("anchor (PCL)", anchor_tally, true);
  std::printf(
      "\nours, two levels from one run (report_parts: objects scored per object, their parts "
      "before the joins scored per part):\n");
  PrintRows("ours (2-level)", two_level_tally, true);
  std::printf("\nours, parts mode (occlusion, container and appendage joins off), same scoring:\n");
  PrintRows("ours (parts)", parts_tally, false);

  // The anchor's table as the plane's inliers alone (the 5 cm band, object bottoms included),
  // the other way to read "the table" of the ROS pipeline.
  double band_iou = 0.0;
  for (const Scene& scene : scenes) {
    std::vector<bool> band;
    AnchorSegment(scene.pcl, &band);
    band_iou += pickplace::segmentation::MaskIou(
        band, pickplace::segmentation::MosdTableMask(scene.data.labels));
  }
  std::printf(
      "\nanchor table IoU above: points within 5 cm of the plane that no cluster took; taking all "
      "of them (object bottoms included): %.3f\n",
      band_iou / scenes.size());

  // What one labelling can reach on both scores: the truth's objects scored per part, and the
  // truth's parts scored per object.
  DetectionScore objects_as_parts, parts_as_objects;
  for (const Scene& scene : scenes) {
    const auto truth_objects =
        pickplace::segmentation::MosdObjectSegments(scene.data.labels, MosdLevel::kObject);
    const auto truth_parts =
        pickplace::segmentation::MosdObjectSegments(scene.data.labels, MosdLevel::kPart);
    objects_as_parts += MatchSegments(truth_parts, truth_objects).score;
    parts_as_objects += MatchSegments(truth_objects, truth_parts).score;
  }
  std::printf(
      "bounds: the true objects score per-part F1 %.3f; the true parts score per-object F1 %.3f\n",
      objects_as_parts.F1(), parts_as_objects.F1());

  const double ours_ms = Median(ours_tally[kCategories].times_ms);
  const double anchor_ms = Median(anchor_tally[kCategories].times_ms);
  std::printf("\nspeed: anchor %.1f ms / ours %.1f ms per cloud = %.1fx\n", anchor_ms, ours_ms,
              anchor_ms / ours_ms);

  // The PCL tutorial's mug scene: the table and exactly one object must be found.
  try {
    Scene mug;
    mug.name = "table_scene_mug_stereo_textured";
    mug.data = pickplace::drivers::ReadPcd(datasets + "/pcl-tutorial/" + mug.name + ".pcd");
    mug.pcl = ToPcl(mug.data.cloud);
    const int runs = std::max(5, repeats);
    std::vector<double> ours_runs, anchor_runs;
    pickplace::segmentation::SegmentationResult result;
    std::vector<std::uint32_t> anchor_labels;
    for (int r = 0; r < runs; ++r) {
      auto start = Clock::now();
      result = pickplace::segmentation::Segment(mug.data.cloud, ours_params);
      ours_runs.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
      start = Clock::now();
      anchor_labels = AnchorSegment(mug.pcl);
      anchor_runs.push_back(
          std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    }
    const std::set<std::uint32_t> anchor_ids(anchor_labels.begin(), anchor_labels.end());
    const auto anchor_objects = static_cast<unsigned>(std::count_if(
        anchor_ids.begin(), anchor_ids.end(), [](std::uint32_t l) { return l >= 2; }));
    std::printf(
        "mug scene (%zu points): ours %s, %zu object(s), %.1f ms; anchor %u object(s), %.1f ms; "
        "%.1fx (median of %d runs)\n",
        mug.data.cloud.CountFinite(),
        pickplace::segmentation::SegmentationStatusName(result.status).c_str(),
        result.objects.size(), Median(ours_runs), anchor_objects, Median(anchor_runs),
        Median(anchor_runs) / Median(ours_runs), runs);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "segmentation_bench: mug scene: %s\n", e.what());
    return 1;
  }
  return 0;
}
