#pragma once

#include <cstdint>
#include <vector>

#include "segmentation/surface_samples.h"
#include "segmentation/table_finder.h"

namespace pickplace::segmentation {

/// Stage 1, the prism: which samples may belong to an object. Object samples lie above the
/// table's inlier band, at most max_height_m above the table and inside the table's hull grown
/// by hull_margin_m (the polygonal prism of the ROS tabletop pipeline); the steep samples in the
/// band (below) only inside the hull itself, since beyond it they are the table's own edge face
/// (SceneSegmenterTest.ABoxAtTheFrontEdgeIsNotJoinedToTheEdge).
struct PrismParams {
  double max_height_m = 0.5;
  double hull_margin_m = 0.0;
  /// Samples inside the inlier band whose normal is tilted more than this from up (radians) are
  /// object samples too (the lowest centimetre of an object's sides).
  double band_min_tilt_rad = 1.1;
};

/// Stage 2, pieces ("supervoxels"): cells of cell_size x cell_size samples (organized clouds) or
/// cubes of cell_size_m (unorganized), split where neighbouring normals differ by more than
/// max_normal_angle_rad. Pieces are small enough to lie on one smooth surface.
struct PieceParams {
  int cell_size = 4;
  double cell_size_m = 0.03;
  double max_normal_angle_rad = 0.35;
};

/// Stage 3, convex segments: locally convex connected patches (LCCP, Stein et al. CVPR 2014).
/// Neighbouring pieces join when they meet at a convex edge, or at a concave one flatter than
/// concavity_tolerance_rad; LCCP's sanity criterion rejects convex-looking steps.
struct ConvexityParams {
  double concavity_tolerance_rad = 10.0 * M_PI / 180.0;
  /// Concave connections also join when they curve gently: the angle between the normals is at
  /// most the distance between the pieces over this radius (the inside of a bowl, unlike the
  /// crease between stacked boxes: ObjectSegmenterTest.StackedBoxesStaySeparate).
  double min_concave_radius_m = 0.03;
  /// Segments of fewer input points join their neighbour with the longest common boundary, and
  /// take no part in the occlusion and container joins.
  int min_segment_points = 150;
};

/// Stage 4a, occlusion joins (organized clouds): join segments that an occluder cuts apart:
/// similar colours, one smooth surface through both (a quadric fits their union nearly as well as
/// each alone), and something in front of that surface all along the gap between them
/// (ObjectSegmenterTest.PiecesCutApartByAnOccluderAreJoined).
struct OcclusionJoinParams {
  bool enabled = true;
  double min_colour_similarity = 0.1;  ///< histogram intersection, 0..1
  double max_union_rms_ratio = 1.5;    ///< union fit RMS / separate fits' RMS
  double union_rms_slack_m = 0.001;    ///< added to the allowed RMS
  double max_union_normal_angle_rad = 0.6;
  double occluder_margin_m = 0.02;  ///< how far in front an occluder must be
  double max_gap_fraction = 0.4;    ///< of the image diagonal
};

/// Stage 4b, container joins: join the inside of a container (a concave segment, radius of
/// curvature below max_radius_m) to its outside, which a rim too thin to see separates from it:
/// the outlines of both on the table are arcs of one circle (centres and radii within max_offset
/// of the radius; ObjectSegmenterTest.RealPotsInsideAndOutsideAreOneObject).
struct ContainerJoinParams {
  bool enabled = true;
  double max_radius_m = 0.25;
  double max_offset = 0.35;
};

/// Stage 4c, appendage joins: an object of at most max_points input points and at most
/// max_fraction of another object's size, within max_gap_m of it, is part of it (a handle, a
/// knob, the bottom inside a pot seen apart from the walls). max_points 0 disables.
struct AppendageJoinParams {
  int max_points = 2000;
  double max_fraction = 0.25;
  double max_gap_m = 0.015;
};

/// Stage 5, the objects kept: objects of fewer than min_points input points, or whose top (2 % of
/// their samples) is not more than min_height_m above the table, are dropped (their points stay
/// unassigned; ObjectSegmenterTest.MinimumObjectSize).
struct ObjectFilterParams {
  int min_points = 300;
  double min_height_m = 0.015;
};

/// Parameters of object segmentation on a table, one struct per stage of
/// SegmentObjectsInSamples, in the order the stages run.
struct ObjectSegmenterParams {
  PrismParams prism;
  PieceParams pieces;
  ConvexityParams convexity;
  OcclusionJoinParams occlusion;
  ContainerJoinParams containers;
  AppendageJoinParams appendages;
  ObjectFilterParams filter;

  /// Also report the parts: the convex segments before the occlusion, container and appendage
  /// joins (a mug's handle, the two halves of an occluded box), as ObjectSamples::part_of_sample.
  bool report_parts = false;

  /// Throws std::invalid_argument when a value is out of range.
  void Validate() const;
};

/// Objects found among samples: one id per sample.
struct ObjectSamples {
  /// Per sample: the object (0..count-1, by decreasing size) or -1.
  std::vector<std::int32_t> object_of_sample;
  std::size_t count = 0;
  /// With ObjectSegmenterParams::report_parts: per sample, the part (0..part_count-1, by
  /// decreasing size) or -1, by the same rules as the objects but before the joins. Every part
  /// lies within one object.
  std::vector<std::int32_t> part_of_sample;
  std::size_t part_count = 0;
  /// Diagnostics: pieces, segments after LCCP, joins across occluders and of containers.
  std::size_t pieces = 0;
  std::size_t convex_segments = 0;
  std::size_t occlusion_joins = 0;
  std::size_t container_joins = 0;
  std::size_t appendage_joins = 0;
};

/// Segments the objects on a table among samples (sensor frame). Throws std::invalid_argument on
/// invalid params or a table that does not belong to these samples.
ObjectSamples SegmentObjectsInSamples(const SurfaceSamples& samples, const TableSamples& table,
                                      const TableFinderParams& table_params,
                                      const ObjectSegmenterParams& params, const NoiseModel& noise);

}  // namespace pickplace::segmentation
