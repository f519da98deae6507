#include "segmentation/scene_segmenter.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include <Eigen/Eigenvalues>

#include "segmentation/geometry_2d.h"
#include "worldmodel/overlap.h"
#include "worldmodel/robot/pr2_model.h"

namespace pickplace::segmentation {
namespace {

using worldmodel::ObjectModel;
using worldmodel::OrientedBox;
using worldmodel::TableModel;

// The longest straight run of points (RANSAC line, 1 cm inlier band, at least
// 30 inliers spanning 20 cm) among those facing the robot from `centre`, refined by a
// least-squares fit of its inliers; nullopt without one. Deterministic.
struct Line2d {
  Eigen::Vector2d direction;  ///< unit
  Eigen::Vector2d point;      ///< the inliers' mean
};

std::optional<Line2d> FrontFaceLine(const std::vector<Eigen::Vector2d>& points,
                                    const Eigen::Vector2d& centre) {
  if (points.size() < 30) return std::nullopt;
  std::uint64_t state = 0x9e3779b97f4a7c15ULL;
  const auto next = [&]() {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return state;
  };
  std::size_t best_count = 0;
  Eigen::Vector2d best_dir, best_point;
  for (int it = 0; it < 300; ++it) {
    const Eigen::Vector2d a = points[next() % points.size()], b = points[next() % points.size()];
    if ((b - a).norm() < 0.05) continue;
    const Eigen::Vector2d d = (b - a).normalized(), n(-d.y(), d.x());
    // Only lines between the robot and the table's centre can be its front.
    if ((n.dot(centre - a) > 0) == (n.dot(-a) > 0)) continue;
    std::size_t count = 0;
    for (const auto& p : points) count += std::abs(n.dot(p - a)) < 0.01;
    if (count > best_count) {
      best_count = count;
      best_dir = d;
      best_point = a;
    }
  }
  if (best_count < 30) return std::nullopt;
  const Eigen::Vector2d n(-best_dir.y(), best_dir.x());
  std::vector<Eigen::Vector2d> inliers;
  for (const auto& p : points) {
    if (std::abs(n.dot(p - best_point)) < 0.01) inliers.push_back(p);
  }
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : inliers) mean += p;
  mean /= static_cast<double>(inliers.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : inliers) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Vector2d dir = eig.eigenvectors().col(1);
  double lo = 1e9, hi = -1e9;
  for (const auto& p : inliers) {
    lo = std::min(lo, dir.dot(p));
    hi = std::max(hi, dir.dot(p));
  }
  if (hi - lo < 0.2) return std::nullopt;
  return Line2d{dir, mean};
}

// The table as the scene sees it: a slab under the plane whose sides are the smallest rectangle
// around the table's points in view: the stereo table hull and the laser returns in the plane's
// band, which cover much more of the table than the camera's view. The laser extends the back
// and the sides by 1 % quantiles of its returns (sparse and noisy); the front edge, nearest the
// robot, comes from the laser's view of the table's front face (see below). The front side is
// the one facing the robot.
TableModel MakeTableModel(const Table& table, const worldmodel::PointCloud* laser,
                          const SceneSegmenterParams& params) {
  TableModel m;
  m.height_m = table.height_m;
  std::vector<Eigen::Vector2d> stereo_xy, laser_xy;
  for (const auto& p : table.hull) stereo_xy.emplace_back(p.x(), p.y());
  // Orientation: the table's front face as the laser sees it (the top slab's vertical face
  // just below the plane, a straight line of returns in xy), found by RANSAC; without enough of
  // it, the direction of the stereo hull's edge nearest the sensor. The laser line is preferred
  // because the stereo hull's nearest edge may be where the camera's view ends, not the table.
  // One pass over the laser collects both the returns in the plane's band and those of the face.
  std::vector<Eigen::Vector2d> face_xy;
  if (laser) {
    for (std::size_t i = 0; i < laser->size(); ++i) {
      if (!laser->points[i].allFinite()) continue;
      const Eigen::Vector3d p = laser->PointInBase(i);
      const double dz = p.z() - table.height_m;
      if (dz > -0.004 && dz < params.table_band_m) laser_xy.emplace_back(p.x(), p.y());
      const double below = table.height_m - p.z();
      if (below > 0.006 && below < params.table_thickness_m - 0.005) {
        face_xy.emplace_back(p.x(), p.y());
      }
    }
  }
  Eigen::Vector2d axis = (table.front_edge[1] - table.front_edge[0]).head<2>();
  if (axis.norm() < 1e-9) axis = Eigen::Vector2d::UnitY();
  axis.normalize();
  const auto face = FrontFaceLine(face_xy, table.centroid.head<2>());
  if (face) axis = face->direction;
  // Of the four side normals, the one pointing most towards the robot (base_link origin) from
  // the table's centroid is the front; `into` is its opposite, `along` points left.
  const Eigen::Vector2d centre = table.centroid.head<2>();
  const Eigen::Vector2d to_robot = -centre.normalized();
  const Eigen::Vector2d perp(-axis.y(), axis.x());
  Eigen::Vector2d front_normal = axis;
  for (const Eigen::Vector2d& n : {axis, Eigen::Vector2d(-axis), perp, Eigen::Vector2d(-perp)}) {
    if (n.dot(to_robot) > front_normal.dot(to_robot)) front_normal = n;
  }
  const Eigen::Vector3d into(-front_normal.x(), -front_normal.y(), 0.0);
  const Eigen::Vector3d along(-into.y(), into.x(), 0.0);  // into turned +90 degrees: left
  double s0 = 1e9, s1 = -1e9, t0 = 1e9, t1 = -1e9;
  for (const auto& p : stereo_xy) {
    const Eigen::Vector3d q(p.x(), p.y(), 0);
    s0 = std::min(s0, along.dot(q));
    s1 = std::max(s1, along.dot(q));
    t0 = std::min(t0, into.dot(q));
    t1 = std::max(t1, into.dot(q));
  }
  if (laser_xy.size() >= 20) {
    std::vector<double> ls, lt;
    for (const auto& p : laser_xy) {
      const Eigen::Vector3d q(p.x(), p.y(), 0);
      ls.push_back(along.dot(q));
      lt.push_back(into.dot(q));
    }
    std::sort(ls.begin(), ls.end());
    std::sort(lt.begin(), lt.end());
    const std::size_t k = ls.size() / 100;
    s0 = std::min(s0, ls[k]);
    s1 = std::max(s1, ls[ls.size() - 1 - k]);
    t1 = std::max(t1, lt[lt.size() - 1 - k]);
  }
  // The front edge: where the laser's front-face line is, when it has one (the face averages
  // many returns and is there whether or not the camera's view reaches the edge); else the
  // camera's nearest table points.
  if (face) t0 = into.dot(Eigen::Vector3d(face->point.x(), face->point.y(), 0.0));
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

// The camera-frame segmenter's parameters for the robot frame: base_link, +z up, and the
// scene's own appendage and overhang rules.
SegmentationParams RobotFrameParams(const SceneSegmenterParams& params) {
  SegmentationParams seg = params.segmentation;
  seg.frame = WorkFrame::kBase;
  seg.table.up = Eigen::Vector3d::UnitZ();
  seg.objects.appendages.max_points = params.appendage_max_points;
  seg.objects.prism.hull_margin_m = params.object_overhang_m;
  return seg;
}

// A horizontal plane in base_link and the number of samples on it.
using PlaneFound = std::pair<Table, std::size_t>;

// Horizontal planes, largest first, on one set of surface samples; each search masks the
// previous plane's samples (the caller restores `samples.valid`). Every plane found goes into
// `planes`; those in the table's height band are returned.
std::vector<PlaneFound> FindHorizontalPlanes(const worldmodel::PointCloud& stereo,
                                             const SegmentationParams& seg,
                                             const SceneSegmenterParams& params,
                                             SurfaceSamples& samples,
                                             std::vector<PlaneCandidate>& planes) {
  const Eigen::Vector3d up_sensor =
      stereo.X_base_sensor.linear().transpose() * Eigen::Vector3d::UnitZ();
  std::vector<PlaneFound> candidates;
  for (int k = 0; k < params.max_planes; ++k) {
    const std::optional<TableSamples> found =
        FindTableInSamples(samples, seg.table, seg.sampling.noise, up_sensor);
    if (!found) break;
    const Table plane = MakeTable(*found, stereo.X_base_sensor);
    const double above_floor = plane.height_m + worldmodel::kFootprintToBaseLinkZ;
    const bool in_band =
        above_floor >= params.min_table_height_m && above_floor <= params.max_table_height_m;
    planes.push_back({plane.height_m, found->table_samples, in_band});
    if (in_band) candidates.push_back({plane, found->table_samples});
    for (std::size_t i = 0; i < samples.size(); ++i) {
      if (found->is_table[i]) samples.valid[i] = 0;
    }
  }
  return candidates;
}

// The largest plane, unless one with at least min_table_share of its points lies lower by
// more than the tallest object: the table under a shelf (a compartment holds the objects). A
// plane just below the largest one is not that
// (SceneSegmenterTest.APatchJustBelowTheTableTopIsNotTheTable). nullptr without candidates.
const Table* ChooseTable(const std::vector<PlaneFound>& candidates,
                         const SceneSegmenterParams& params) {
  const Table* table = nullptr;
  std::size_t largest = 0;
  for (const auto& c : candidates) {
    if (c.second > largest) {
      largest = c.second;
      table = &c.first;
    }
  }
  const double largest_height = table ? table->height_m : 0.0;
  for (const auto& c : candidates) {
    if (c.second < params.min_table_share * largest) continue;
    if (c.first.height_m < largest_height - params.max_object_top_m &&
        c.first.height_m < table->height_m) {
      table = &c.first;
    }
  }
  return table;
}

// The table seen in pieces (a cabinet wall hides the part between them, or the view ends
// there) is one table: the candidates level with it join its hull. Without this an object on
// the smaller piece lies outside the table's hull and is not an object at all
// (SceneSegmenterTest.AnObjectOnAPieceOfTheTableSeenApartIsFound). `table` is one of
// `candidates`.
Table JoinLevelPlanes(const std::vector<PlaneFound>& candidates, const Table& table,
                      const SceneSegmenterParams& params) {
  Table joined = table;
  std::vector<Eigen::Vector2d> xy;
  std::vector<const Eigen::Vector3d*> corners;
  for (const auto& c : candidates) {
    if (&c.first != &table &&
        std::abs(c.first.height_m - table.height_m) > params.level_plane_join_m) {
      continue;
    }
    for (const auto& p : c.first.hull) {
      xy.emplace_back(p.x(), p.y());
      corners.push_back(&p);
    }
  }
  if (corners.size() > table.hull.size()) {
    const std::vector<Eigen::Vector2d> hull = ConvexHull2d(xy);
    joined.hull.clear();
    for (const auto& h : hull) {
      for (std::size_t i = 0; i < xy.size(); ++i) {
        if (xy[i] == h) {
          joined.hull.push_back(*corners[i]);
          break;
        }
      }
    }
    joined.area_m2 = PolygonArea(hull);
  }
  return joined;
}

// The finite stereo and laser points in base_link, for the cabinet fit.
std::vector<Eigen::Vector3d> PointsInBase(const worldmodel::PointCloud& stereo,
                                          const worldmodel::PointCloud* laser) {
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
  return pts;
}

// A movable object and its label in the camera-frame segmentation.
struct Candidate {
  ObjectModel model;
  std::uint32_t label;
};

// Movable objects: clusters that are not part of the cabinet, with their top 3-9 cm above
// the table. The others are said in `notes`.
std::vector<Candidate> MovableObjects(const SegmentationResult& objects,
                                      const std::optional<worldmodel::CabinetModel>& cabinet_model,
                                      const SceneSegmenterParams& params,
                                      std::vector<std::string>& notes) {
  std::vector<Candidate> found;
  for (const auto& o : objects.objects) {
    const worldmodel::Shape shape = o.shape.shape();
    bool cabinet = false;
    if (cabinet_model) {
      for (const auto& part : cabinet_model->parts) {
        cabinet |=
            worldmodel::Overlaps(shape, worldmodel::Shape(part.box), params.cabinet_margin_m);
      }
    }
    if (cabinet) continue;
    if (o.top_height_m < params.min_object_top_m || o.top_height_m > params.max_object_top_m) {
      notes.push_back("a cluster of " + std::to_string(o.indices.size()) + " points with its top " +
                      std::to_string(o.top_height_m) +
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
  return found;
}

// Ids: keep a previous one when the object stayed put; number new ones back to front, then
// right to left. Sorts `found` in that order.
void AssignIds(const std::vector<ObjectModel>& previous, const SceneSegmenterParams& params,
               std::vector<Candidate>& found) {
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
}

double MsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace

SceneSegmentation SegmentScene(const worldmodel::PointCloud& stereo,
                               const worldmodel::PointCloud* laser,
                               const SceneSegmenterParams& params,
                               const std::vector<ObjectModel>& previous,
                               const std::vector<Eigen::Vector3d>* points_base) {
  const auto start = std::chrono::steady_clock::now();
  SceneSegmentation out;
  stereo.Validate();
  if (laser) laser->Validate();
  const SegmentationParams seg = RobotFrameParams(params);
  seg.Validate();
  params.cabinet.Validate();

  SurfaceSamples samples = SampleSurface(stereo, seg.sampling);
  const std::vector<std::uint8_t> all_valid = samples.valid;  // restored after the plane search
  if (std::none_of(samples.valid.begin(), samples.valid.end(), [](std::uint8_t v) { return v; })) {
    out.status = SegmentationStatus::kNoValidPoints;
    out.notes.push_back("no table in view: the stereo cloud has no valid points");
    return out;
  }
  const std::vector<PlaneFound> candidates =
      FindHorizontalPlanes(stereo, seg, params, samples, out.planes);
  const Table* table = ChooseTable(candidates, params);
  std::optional<Table> joined;
  if (table) {
    joined = JoinLevelPlanes(candidates, *table, params);
    table = &*joined;
  }
  if (!table) {
    out.status = SegmentationStatus::kNoTable;
    out.notes.push_back("no table in view: no horizontal plane " +
                        std::to_string(params.min_table_height_m) + "-" +
                        std::to_string(params.max_table_height_m) + " m above the floor");
    out.elapsed_ms = MsSince(start);
    return out;
  }
  out.status = SegmentationStatus::kOk;
  out.table = MakeTableModel(*table, laser, params);

  samples.valid = all_valid;
  const SegmentationResult objects = SegmentOnTable(stereo, samples, *table, seg);

  std::vector<Eigen::Vector3d> pts;
  if (!points_base) pts = PointsInBase(stereo, laser);
  out.cabinet = BuildCabinet(*out.table, points_base ? *points_base : pts, params.cabinet);
  if (!out.cabinet) out.notes.push_back("no cabinet: nothing stands above the table");

  std::vector<Candidate> found = MovableObjects(objects, out.cabinet, params, out.notes);
  AssignIds(previous, params, found);
  std::map<std::uint32_t, std::uint32_t> new_label;  // segmenter label -> stereo label
  for (std::size_t k = 0; k < found.size(); ++k) {
    new_label[found[k].label] = kFirstObjectLabel + static_cast<std::uint32_t>(k);
    out.objects.push_back(found[k].model);
  }
  // Per stereo point: the table, a movable object, or nothing (cabinet and rejected clusters).
  std::vector<std::uint32_t> relabel(kFirstObjectLabel + objects.objects.size(), kUnassignedLabel);
  relabel[kTableLabel] = kTableLabel;
  for (const auto& [from, to] : new_label) relabel[from] = to;
  out.stereo_labels.resize(stereo.size());
  for (std::size_t i = 0; i < objects.labels.size(); ++i) {
    out.stereo_labels[i] = relabel[objects.labels[i]];
  }
  if (out.objects.empty()) {
    char what[160];
    std::snprintf(what, sizeof what,
                  "no movable objects: nothing on the table with its top %.0f-%.0f cm above it "
                  "apart from the cabinet",
                  100 * params.min_object_top_m, 100 * params.max_object_top_m);
    out.notes.push_back(what);
  }
  out.elapsed_ms = MsSince(start);
  return out;
}

}  // namespace pickplace::segmentation
