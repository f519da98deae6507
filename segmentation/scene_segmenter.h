#pragma once

#include <string>
#include <vector>

#include "segmentation/cabinet_builder.h"
#include "segmentation/tabletop_segmenter.h"
#include "worldmodel/point_cloud.h"
#include "worldmodel/world_model.h"

namespace pickplace::segmentation {

/// Robot-frame segmentation of the cabinet world (docs/architecture.md, "Perception"): which plane
/// is the table (never the cabinet's shelf), the table's extent (stereo and laser), the cabinet by
/// the world specification refined by the points, and the movable objects.
struct SceneSegmenterParams {
  SegmentationParams segmentation;  ///< frame and up are set to base_link and +z
  /// A table top lies this high above the floor (base_link z + 0.051), metres.
  double min_table_height_m = 0.3;
  double max_table_height_m = 1.3;
  /// Horizontal planes examined: the floor, the table, a shelf, the cabinet top.
  int max_planes = 4;
  /// Among the planes in the height band the table is the largest, or the lowest with at least
  /// this share of the largest one's points that lies more than max_object_top_m below it: a
  /// shelf stands above the table it is on, however large it looks
  /// (PerceptionTest.TheShelfIsNeverTheTableEvenWhenItIsTheLargestPlane); a patch just below the
  /// table top is not the table (SceneSegmenterTest.APatchJustBelowTheTableTopIsNotTheTable).
  double min_table_share = 0.1;
  /// Planes in the band within this height of the table's are more of it (seen apart, a cabinet
  /// wall between them): their hulls join the table's, so that objects on every piece are found
  /// (SceneSegmenterTest.AnObjectOnAPieceOfTheTableSeenApartIsFound). Metres.
  double level_plane_join_m = 0.008;
  /// Laser points within this distance of the table plane extend the table's extent.
  double table_band_m = 0.015;
  double table_thickness_m = 0.03;
  CabinetSpecParams cabinet;
  /// A movable object's top lies this high above its support (the original's 3-9 cm).
  double min_object_top_m = 0.03;
  double max_object_top_m = 0.09;
  /// Clusters within this distance of a cabinet part belong to the cabinet.
  double cabinet_margin_m = 0.015;
  /// The camera-frame segmenter's appendage join (SegmentationParams::objects.appendages) is off
  /// here: stereo strays float just above the table next to the objects, and would be joined to
  /// them.
  int appendage_max_points = 0;
  /// Object points may lie this far outside the table's hull (SegmentationParams::objects.prism.
  /// hull_margin_m): an object dropped at the table's front edge hangs over it, and cut at the
  /// edge it would be fitted too far back, its front left as stereo points in the grasp's way
  /// (SceneSegmenterTest.AnObjectHangingOverTheTableEdgeIsFittedWhereItStands).
  double object_overhang_m = 0.04;
  /// An object keeps a previous id when its centre moved at most this far and its shape kind is
  /// the same.
  double id_match_distance_m = 0.05;
};

/// Candidate horizontal planes found on the way, for reports and tests.
struct PlaneCandidate {
  double height_m;      ///< base_link z
  std::size_t samples;  ///< surface samples (2 x 2 pixel blocks by default) on the plane
  bool in_height_band;
};

struct SceneSegmentation {
  SegmentationStatus status = SegmentationStatus::kNoValidPoints;
  std::optional<worldmodel::TableModel> table;
  std::optional<worldmodel::CabinetModel> cabinet;
  std::vector<worldmodel::ObjectModel> objects;
  /// Per stereo point: 0 unassigned, 1 table, 2 + i the i-th entry of `objects`... for the
  /// movable objects only; cabinet and rejected clusters are 0.
  std::vector<std::uint32_t> stereo_labels;
  std::vector<PlaneCandidate> planes;
  std::vector<std::string> notes;  ///< what could not be found, for people
  double elapsed_ms = 0.0;
};

/// Segments a stereo cloud (with its X_base_sensor) and optionally a laser sweep into the table,
/// the cabinet and the movable objects, in base_link. Objects that match one of `previous`
/// (same shape kind, centre within id_match_distance_m) keep its id; new ones get the smallest
/// free `thing<N>`, numbered from the back of the cabinet to the front, then right to left.
/// `points_base`, when given, holds the finite stereo and laser points already in base_link (the
/// perception pipeline has them); the cabinet fit uses them instead of transforming the clouds
/// again. Throws std::invalid_argument for inconsistent clouds or parameters.
SceneSegmentation SegmentScene(const worldmodel::PointCloud& stereo,
                               const worldmodel::PointCloud* laser,
                               const SceneSegmenterParams& params = {},
                               const std::vector<worldmodel::ObjectModel>& previous = {},
                               const std::vector<Eigen::Vector3d>* points_base = nullptr);

}  // namespace pickplace::segmentation
