#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "segmentation/surface_samples.h"
#include "worldmodel/point_cloud.h"

namespace pickplace::segmentation {

/// The frame results are expressed in. Computation is the same in both (it is rigid-invariant);
/// only the `up` parameter and the returned geometry are read or written in this frame.
enum class WorkFrame {
  kSensor,  ///< the cloud's own sensor frame (camera-frame data such as mOSD)
  kBase,    ///< base_link, through the cloud's X_base_sensor (robot data; up is +z)
};

/// A plane n . p + offset = 0 with unit normal n.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;

  double SignedDistance(const Eigen::Vector3d& p) const { return normal.dot(p) + offset; }
  /// The same plane expressed in frame G, given X_G_F.
  Plane TransformedBy(const Eigen::Isometry3d& X_G_F) const;
};

/// Parameters of table finding.
struct TableFinderParams {
  /// The up direction in the work frame when it is known (robot data in base_link: +z). Without
  /// it, up is the normal of the dominant plane, turned towards the sensor.
  std::optional<Eigen::Vector3d> up;
  /// With `up`: the largest angle (radians) between the table's normal and up.
  double max_tilt_rad = 0.26;
  /// A sample is a plane inlier when its normal is within this angle of the plane's (radians)...
  double max_normal_angle_rad = 0.35;
  /// ...and its distance to the plane is at most inlier_distance_m plus inlier_sigmas noise
  /// deviations at its range (see NoiseModel).
  double inlier_distance_m = 0.004;
  double inlier_sigmas = 2.5;
  /// Points that belong to no object are labelled table within this many inlier distances of
  /// the plane: a real table is not quite flat, and a depth camera bends it a little.
  double label_distance_factor = 2.0;
  /// ...and within this distance of the hull of the table's samples (which misses the outermost
  /// points, whose normals are unreliable), metres.
  double label_hull_margin_m = 0.02;
  /// RANSAC (Fischler & Bolles 1981) on a random subsample, at most ransac_iterations hypotheses
  /// (fewer when the inlier ratio found makes a better plane unlikely), then least-squares refits
  /// on all inliers.
  int ransac_iterations = 200;
  int ransac_subsample = 2000;
  int refinement_iterations = 3;
  /// The table must cover at least this many samples and this fraction of the valid samples,
  /// and this area (square metres).
  int min_samples = 200;
  double min_sample_fraction = 0.05;
  double min_area_m2 = 0.01;
  /// Connected pieces of inliers smaller than this fraction of the largest are not the table
  /// (another surface in the same plane, far away).
  double min_piece_fraction = 0.2;
  std::uint32_t seed = 1;

  /// Throws std::invalid_argument when a value is out of range or `up` is zero or not finite.
  void Validate() const;
  /// Largest distance of a table point from the plane at this range.
  double InlierDistance(double range_m, const NoiseModel& noise) const {
    return inlier_distance_m + inlier_sigmas * noise.Sigma(range_m);
  }
};

/// The supporting surface, in the work frame.
struct Table {
  Plane plane;         ///< normal == up
  Eigen::Vector3d up;  ///< unit
  /// Position of the plane along up: up . p for every point p of the plane (in base_link: the
  /// table height above base_link).
  double height_m = 0.0;
  /// Convex hull of the table's points on the plane, counter-clockwise seen from above.
  std::vector<Eigen::Vector3d> hull;
  /// The hull edge nearest the sensor.
  std::array<Eigen::Vector3d, 2> front_edge;
  Eigen::Vector3d centroid;  ///< of the table's points, on the plane
  double area_m2 = 0.0;      ///< of the hull
  /// A frame on the table: origin at the centroid, z up, x along the front edge, y away from the
  /// sensor.
  Eigen::Isometry3d X_F_table = Eigen::Isometry3d::Identity();
};

enum class TableStatus {
  kFound,
  kNoValidPoints,  ///< empty cloud, or no finite point
  kNoPlane,        ///< no plane large enough (with `up`: none tilted less than max_tilt_rad)
};

/// "found", "no valid points", "no plane".
std::string TableStatusName(TableStatus status);

/// The table found in a set of surface samples, in the samples' (sensor) frame: what the object
/// segmenter builds on.
struct TableSamples {
  Plane plane_sensor;  ///< normal is up
  /// In-plane basis: u = axis_u . p, v = axis_v . p; (axis_u, axis_v, normal) is right-handed.
  Eigen::Vector3d axis_u;
  Eigen::Vector3d axis_v;
  std::vector<Eigen::Vector2d> hull_uv;  ///< counter-clockwise
  std::vector<std::uint8_t> is_table;    ///< per sample
  std::size_t table_samples = 0;
  Eigen::Vector3d centroid_sensor;

  Eigen::Vector2d Project(const Eigen::Vector3d& p) const {
    return Eigen::Vector2d(axis_u.dot(p), axis_v.dot(p));
  }
};

/// Finds the table among samples (sensor frame); `up_sensor`, when given, is up in that frame.
/// nullopt when there is no plane that qualifies. Throws std::invalid_argument on invalid params.
std::optional<TableSamples> FindTableInSamples(const SurfaceSamples& samples,
                                               const TableFinderParams& params,
                                               const NoiseModel& noise,
                                               const std::optional<Eigen::Vector3d>& up_sensor);

/// The table as world geometry in the work frame, given X_work_sensor.
Table MakeTable(const TableSamples& found, const Eigen::Isometry3d& X_work_sensor);

/// The result of FindTable.
struct TableResult {
  TableStatus status = TableStatus::kNoValidPoints;
  std::optional<Table> table;  ///< when status == kFound
  /// Indices of the input points on the table (within label_distance_factor inlier distances
  /// and inside the hull).
  std::vector<std::uint32_t> inliers;
  double elapsed_ms = 0.0;
};

/// Finds the table in a cloud (organized or not): the dominant plane (or, with params.up, the
/// dominant plane facing up), its extent, height and front edge, in `frame`. Deterministic for a
/// given seed. Throws std::invalid_argument for an inconsistent cloud or invalid parameters;
/// a cloud without points or without a plane gives a status, not an exception.
TableResult FindTable(const worldmodel::PointCloud& cloud, const TableFinderParams& params = {},
                      const SamplingParams& sampling = {}, WorkFrame frame = WorkFrame::kSensor);

}  // namespace pickplace::segmentation
