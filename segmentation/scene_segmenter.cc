#include "segmentation/scene_segmenter.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <set>

#include "worldmodel/overlap.h"
#include "worldmodel/robot/pr2_model.h"

namespace pickplace::segmentation {
namespace {

using worldmodel::ObjectModel;
using worldmodel::OrientedBox;
using worldmodel::TableModel;

// The table as the scene sees it: a slab under the plane, spanning the stereo hull and the laser
// points in the plane's band, with its sides along the stereo front edge.
TableModel MakeTableModel(const Table& table, const worldmodel::PointCloud* laser,
                          const SceneSegmenterParams& params) {
  TableModel m;
  m.height_m = table.height_m;
  Eigen::Vector3d a = table.front_edge[0], b = table.front_edge[1];
  if (a.y() > b.y()) std::swap(a, b);  // right end first
  Eigen::Vector3d along = b - a;
  along.z() = 0;
  if (along.norm() < 1e-6) along = Eigen::Vector3d::UnitY();
  along.normalize();
  const Eigen::Vector3d into(along.y(), -along.x(), 0.0);
  // The camera sees the front edge (the edge nearest the robot) sharply; the laser, noisier,
  // extends the other three sides where the camera's view ends, by robust quantiles of its
  // points in the table's band (its returns from the table's front face would pull the front
  // edge towards the robot by the range noise).
  std::vector<Eigen::Vector3d> pts(table.hull.begin(), table.hull.end());
  double s0 = 1e9, s1 = -1e9, t0 = 1e9, t1 = -1e9;
  for (const auto& p : pts) {
    s0 = std::min(s0, along.dot(p));
    s1 = std::max(s1, along.dot(p));
    t0 = std::min(t0, into.dot(p));
    t1 = std::max(t1, into.dot(p));
  }
  if (laser) {
    std::vector<double> ls, lt;
    for (std::size_t i = 0; i < laser->size(); ++i) {
      if (!laser->points[i].allFinite()) continue;
      const Eigen::Vector3d p = laser->PointInBase(i);
      if (std::abs(p.z() - table.height_m) < params.table_band_m && into.dot(p) > t0) {
        ls.push_back(along.dot(p));
        lt.push_back(into.dot(p));
        pts.push_back(p);
      }
    }
    if (ls.size() >= 20) {
      std::sort(ls.begin(), ls.end());
      std::sort(lt.begin(), lt.end());
      const std::size_t k = ls.size() / 100;
      s0 = std::min(s0, ls[k]);
      s1 = std::max(s1, ls[ls.size() - 1 - k]);
      t1 = std::max(t1, lt[lt.size() - 1 - k]);
    }
  }
  // Sides with points near them were seen; the rest is where the views ended.
  const auto near = [&](double value, const Eigen::Vector3d& dir) {
    int n = 0;
    for (const auto& p : pts) n += std::abs(dir.dot(p) - value) < 0.02;
    return n >= 5;
  };
  m.front_seen = near(t0, into);
  m.back_seen = near(t1, into);
  m.right_seen = near(s0, along);
  m.left_seen = near(s1, along);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = into;
  X.linear().col(1) = along;
  X.linear().col(2) = Eigen::Vector3d::UnitZ();
  const double th = params.table_thickness_m;
  X.translation() = 0.5 * (s0 + s1) * along + 0.5 * (t0 + t1) * into +
                    Eigen::Vector3d(0, 0, table.height_m - 0.5 * th);
  m.top = OrientedBox(X, Eigen::Vector3d(0.5 * (t1 - t0), 0.5 * (s1 - s0), 0.5 * th));
  const Eigen::Vector3d z(0, 0, table.height_m);
  m.front_edge = {t0 * into + s0 * along + z, t0 * into + s1 * along + z};
  return m;
}

bool IsRound(const ObjectModel& o) { return o.cylinder.has_value(); }

}  // namespace

SceneSegmentation SegmentScene(const worldmodel::PointCloud& stereo,
                               const worldmodel::PointCloud* laser,
                               const SceneSegmenterParams& params,
                               const std::vector<ObjectModel>& previous) {
  const auto start = std::chrono::steady_clock::now();
  SceneSegmentation out;
  stereo.Validate();
  if (laser) laser->Validate();
  SegmentationParams seg = params.segmentation;
  seg.frame = WorkFrame::kBase;
  seg.table.up = Eigen::Vector3d::UnitZ();
  seg.Validate();
  params.cabinet.Validate();

  // Horizontal planes, largest first; each search masks the previous plane's points.
  worldmodel::PointCloud masked = stereo;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<std::pair<Table, std::size_t>> candidates;
  for (int k = 0; k < params.max_planes; ++k) {
    const TableResult found = FindTable(masked, seg.table, seg.sampling, WorkFrame::kBase);
    if (found.status == TableStatus::kNoValidPoints && k == 0) {
      out.status = SegmentationStatus::kNoValidPoints;
      out.notes.push_back("the stereo cloud has no valid points");
      return out;
    }
    if (found.status != TableStatus::kFound) break;
    const double above_floor = found.table->height_m + worldmodel::kFootprintToBaseLinkZ;
    const bool in_band =
        above_floor >= params.min_table_height_m && above_floor <= params.max_table_height_m;
    out.planes.push_back({found.table->height_m, found.inliers.size(), in_band});
    if (in_band) candidates.push_back({*found.table, found.inliers.size()});
    for (auto i : found.inliers) masked.points[i] = Eigen::Vector3f(nan, nan, nan);
  }
  std::size_t largest = 0;
  for (const auto& c : candidates) largest = std::max(largest, c.second);
  const Table* table = nullptr;
  for (const auto& c : candidates) {
    if (c.second < params.min_table_share * largest) continue;
    if (!table || c.first.height_m < table->height_m) table = &c.first;
  }
  if (!table) {
    out.status = SegmentationStatus::kNoTable;
    out.notes.push_back("no table in view: no horizontal plane " +
                        std::to_string(params.min_table_height_m) + "-" +
                        std::to_string(params.max_table_height_m) + " m above the floor");
    out.elapsed_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return out;
  }
  out.status = SegmentationStatus::kOk;
  out.table = MakeTableModel(*table, laser, params);

  const SegmentationResult objects = SegmentOnTable(stereo, *table, seg);
  out.stereo_labels.assign(stereo.size(), kUnassignedLabel);
  for (std::size_t i = 0; i < objects.labels.size(); ++i) {
    if (objects.labels[i] == kTableLabel) out.stereo_labels[i] = kTableLabel;
  }

  if (params.build_cabinet) {
    std::vector<Eigen::Vector3d> pts;
    pts.reserve(stereo.size() + (laser ? laser->size() : 0));
    for (std::size_t i = 0; i < stereo.size(); ++i) {
      if (stereo.points[i].allFinite()) pts.push_back(stereo.PointInBase(i));
    }
    if (laser) {
      for (std::size_t i = 0; i < laser->size(); ++i) {
        if (laser->points[i].allFinite()) pts.push_back(laser->PointInBase(i));
      }
    }
    out.cabinet = BuildCabinet(*out.table, pts, params.cabinet);
    if (!out.cabinet) out.notes.push_back("no cabinet: nothing stands above the table");
  }

  // Movable objects: clusters that are not part of the cabinet, with their top 3-9 cm above
  // the table.
  struct Candidate {
    ObjectModel model;
    std::uint32_t label;
  };
  std::vector<Candidate> found;
  for (const auto& o : objects.objects) {
    const worldmodel::Shape shape = o.shape.shape();
    bool cabinet = false;
    if (out.cabinet) {
      for (const auto& part : out.cabinet->parts) {
        cabinet |= worldmodel::Overlaps(shape, worldmodel::Shape(part.box), params.cabinet_margin_m);
      }
    }
    if (cabinet) continue;
    if (o.top_height_m < params.min_object_top_m || o.top_height_m > params.max_object_top_m) {
      out.notes.push_back("a cluster of " + std::to_string(o.indices.size()) +
                          " points with its top " + std::to_string(o.top_height_m) +
                          " m above the table is not a movable object");
      continue;
    }
    ObjectModel m;
    m.box = o.shape.box;
    m.cylinder = o.shape.cylinder;
    m.colour = o.mean_colour;
    m.support = "table";
    m.top_above_support_m = o.top_height_m;
    m.points = o.indices.size();
    found.push_back({m, o.label});
  }
  // Ids: keep a previous one when the object stayed put; number new ones back to front, then
  // right to left.
  std::sort(found.begin(), found.end(), [](const Candidate& a, const Candidate& b) {
    const Eigen::Vector3d ca = a.model.box.center(), cb = b.model.box.center();
    if (std::abs(ca.x() - cb.x()) > 0.02) return ca.x() > cb.x();
    return ca.y() < cb.y();
  });
  std::set<std::string> used;
  for (auto& c : found) {
    const ObjectModel* best = nullptr;
    double best_d = params.id_match_distance_m;
    for (const auto& p : previous) {
      const double dist = (p.box.center() - c.model.box.center()).norm();
      if (!used.count(p.id) && IsRound(p) == IsRound(c.model) && dist <= best_d) {
        best = &p;
        best_d = dist;
      }
    }
    if (best) {
      c.model.id = best->id;
      used.insert(best->id);
    }
  }
  for (const auto& p : previous) used.insert(p.id);  // a vanished object's id is not reused
  int next = 0;
  for (auto& c : found) {
    if (!c.model.id.empty()) continue;
    while (used.count("thing" + std::to_string(next))) ++next;
    c.model.id = "thing" + std::to_string(next);
    used.insert(c.model.id);
  }
  for (std::size_t k = 0; k < found.size(); ++k) {
    for (std::size_t i = 0; i < objects.labels.size(); ++i) {
      if (objects.labels[i] == found[k].label) {
        out.stereo_labels[i] = kFirstObjectLabel + static_cast<std::uint32_t>(k);
      }
    }
    out.objects.push_back(found[k].model);
  }
  out.elapsed_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace pickplace::segmentation
