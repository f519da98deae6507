#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "worldmodel/shape.h"

namespace pickplace::worldmodel {

/// The three layers of the original robot's collision map (docs/architecture.md, "The three-layer
/// collision map").
enum class CollisionLayer : std::uint8_t {
  kKnownObjects = 1,  ///< the table, the cabinet parts, every detected object
  kStereoPoints = 2,  ///< narrow-stereo points that belong to no known object (voxelised)
  kLaserPoints = 3,   ///< tilting-laser occupancy (OctoMap) the stereo layer does not cover
};

/// "known objects", "stereo points", "laser points".
const char* CollisionLayerName(CollisionLayer layer);

/// What a known object is.
enum class KnownKind { kTable, kCabinet, kObject };

/// Layer 1: a solid with its identity, in base_link.
struct KnownObject {
  std::string id;  ///< "table", "cabinet_left", "thing0", ...
  KnownKind kind = KnownKind::kObject;
  Shape shape;
  bool movable = false;
};

/// Resolutions and margins of the map; printed in reports.
struct CollisionMapParams {
  double stereo_voxel_m = 0.01;      ///< layer 2 voxel edge
  double laser_resolution_m = 0.02;  ///< layer 3 OctoMap leaf size
  /// Stereo points within this distance of a known object belong to it (not to layer 2).
  double known_object_margin_m = 0.015;
  /// Laser cells whose centre lies within this distance of a known object are dropped from layer
  /// 3: the object is in layer 1, and a movable object must not be pinned down by laser cells of
  /// itself. Returns of an object's faces scatter by the laser's range noise (1 cm, one sigma), and
  /// a cell's centre lies up to half its diagonal from the return: 3 sigma plus half a 2 cm cell's
  /// diagonal. Narrower, cells of a shelf's front edge stand where the arm reaches past it.
  double laser_known_margin_m = 0.047;
  /// Laser returns farther than this from the sensor are not inserted.
  double laser_max_range_m = 8.0;
  /// Free space seen by the sweep itself: a candidate layer-3 cell that at least
  /// laser_free_min_rays returns passed clean through (each ending more than laser_free_margin_m
  /// beyond the cell) and that is passed through at least laser_free_ratio times as often as a
  /// return ends in it is free space, not an obstacle: a stray return (range noise, a mixed
  /// pixel at an object's edge). The occupancy rule of an OctoMap built with ray casting (its
  /// default hit and miss log-odds are 0.85 and -0.41, a ratio of 2.1), applied to one sweep,
  /// with every ray starting at the sweep's origin. 0 rays turns it off.
  int laser_free_min_rays = 3;
  double laser_free_ratio = 2.0;
  /// Three standard deviations of the laser's range noise (1 cm).
  double laser_free_margin_m = 0.03;
  /// Only cells within this distance of the sweep's origin are tested: the arm's working range
  /// (the floor beyond it is most of a sweep's cells, and its rays are sparse there).
  double laser_free_max_range_m = 1.5;
};

/// Named exceptions to collision queries, the explicit rules of docs/architecture.md, "The
/// three-layer collision map".
struct CollisionExceptions {
  /// Known objects ignored by id (e.g. the object being grasped: fingers may touch it).
  std::set<std::string> ignore_objects;
  /// While placing, the held object ignores stray stereo points (table-top noise).
  bool ignore_stereo_points = false;
  /// While placing, the held object may touch the support surface it is set on (by id): that
  /// object is ignored, and so are stereo and laser cells within `support_band_m` above it.
  std::optional<std::string> support_surface;
  double support_band_m = 0.02;
  /// Stray stereo points and laser cells within `support_band_m` above this known object are
  /// excused, while the object itself still collides: the fingers grasping an object that stands
  /// on it work where the table-top noise lies (the placing rule above, extended to the grasp).
  std::optional<std::string> noise_surface;
  /// Layers to skip entirely.
  bool ignore_laser_points = false;
};

/// A collision found by a query: which layer, and for layer 1 which object.
struct CollisionHit {
  CollisionLayer layer;
  std::string object_id;  ///< empty for layers 2 and 3
};

/// The three-layer collision map in base_link. Built from the known objects, the stereo points
/// and the laser points (with the laser's origin, for free-space carving); queried by the motion
/// checker. Non-copyable (owns an OctoMap); movable.
class CollisionMap {
 public:
  explicit CollisionMap(CollisionMapParams params = {});
  ~CollisionMap();
  CollisionMap(CollisionMap&&) noexcept;
  CollisionMap& operator=(CollisionMap&&) noexcept;
  CollisionMap(const CollisionMap&) = delete;
  CollisionMap& operator=(const CollisionMap&) = delete;

  /// Replaces layer 1.
  void SetKnownObjects(std::vector<KnownObject> objects);
  /// Replaces layer 2 from stereo points in base_link (NaN points skipped); points that belong to
  /// a known object are dropped. Call after SetKnownObjects.
  void SetStereoPoints(const std::vector<Eigen::Vector3d>& p_base);
  /// As above, on `count` points from `p_base` (a part of a larger buffer, without a copy).
  void SetStereoPoints(const Eigen::Vector3d* p_base, std::size_t count);
  /// Replaces layer 3: inserts laser points (base_link) within laser_max_range_m of
  /// `sensor_origin_base` into an OctoMap as occupied cells, then drops cells that a stereo voxel
  /// covers (lies in or touches) or whose centre lies within the margin of a known object, and
  /// the cells the sweep's own rays show free (laser_free_min_rays). Call after SetStereoPoints.
  /// Every ray is taken to start at `sensor_origin_base`.
  void SetLaserPoints(const std::vector<Eigen::Vector3d>& p_base,
                      const Eigen::Vector3d& sensor_origin_base);

  const CollisionMapParams& params() const { return params_; }
  const std::vector<KnownObject>& known_objects() const { return known_; }
  const KnownObject* FindKnownObject(const std::string& id) const;
  std::size_t stereo_voxel_count() const;
  std::size_t laser_cell_count() const;

  /// Centres of the occupied stereo voxels and laser cells (base_link).
  std::vector<Eigen::Vector3d> StereoVoxelCentres() const;
  std::vector<Eigen::Vector3d> LaserCellCentres() const;

  /// First collision of a point / a sphere / an oriented box with the map (layers 1, 2, 3 in that
  /// order), or nullopt when free. Voxels and cells count as solid cubes.
  std::optional<CollisionHit> CheckPoint(const Eigen::Vector3d& p_base,
                                         const CollisionExceptions& except = {}) const;
  std::optional<CollisionHit> CheckSphere(const Eigen::Vector3d& centre_base, double radius_m,
                                          const CollisionExceptions& except = {}) const;
  std::optional<CollisionHit> CheckBox(const OrientedBox& box_base,
                                       const CollisionExceptions& except = {}) const;
  /// Every known object a shape overlaps (regardless of exceptions): the "what does this sweep
  /// through" question of trajectory validity.
  std::vector<std::string> OverlappingObjects(const Shape& shape_base,
                                              double tolerance_m = 0.0) const;

  /// Writes layer 3 as an OctoMap binary tree (.bt, opens in octovis). The tree is built from the
  /// layer's cells on the first write after SetLaserPoints (so two threads must not write the
  /// same map at once). Throws std::runtime_error when the file cannot be written.
  void WriteLaserOctree(const std::string& path) const;

  /// Points for a dump: known objects sampled on their surfaces every `spacing_m`, stereo voxel
  /// centres and laser cell centres, each with its layer.
  struct DumpPoint {
    Eigen::Vector3d p_base;
    CollisionLayer layer;
  };
  std::vector<DumpPoint> DumpPoints(double spacing_m = 0.01) const;

 private:
  struct Impl;
  CollisionMapParams params_;
  std::vector<KnownObject> known_;
  std::unique_ptr<Impl> impl_;
};

/// Points on the surface of a shape, about `spacing_m` apart (a grid on each face; rings and
/// caps for a cylinder). Throws std::invalid_argument when spacing is not positive.
std::vector<Eigen::Vector3d> SampleShapeSurface(const Shape& shape, double spacing_m);

}  // namespace pickplace::worldmodel
