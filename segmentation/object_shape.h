#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "segmentation/table_finder.h"
#include "worldmodel/cylinder.h"
#include "worldmodel/oriented_box.h"
#include "worldmodel/shape.h"

namespace pickplace::segmentation {

/// Parameters of shape fitting.
struct ShapeParams {
  /// The top is this quantile of the points' heights above the table (robust to stray points).
  double top_quantile = 0.98;
  /// Side points (normal within side_max_tilt_rad of horizontal) carry the footprint's outline.
  double side_max_tilt_rad = 1.0;
  int min_side_points = 20;
  /// Round when a circle fits the side points with an RMS of at most max_circle_rms_m plus
  /// max_circle_rms_fraction of its radius, and at most circle_to_box_rms times the RMS of the
  /// side points to the smallest rectangle around them (where a box's faces lie).
  double max_circle_rms_m = 0.002;
  double max_circle_rms_fraction = 0.05;
  double circle_to_box_rms = 0.6;
  double max_radius_m = 0.3;
  /// ...and when the circle is centred in the footprint rectangle, its diameter at most this
  /// times the rectangle's longer side.
  double max_diameter_to_footprint = 1.25;

  /// Throws std::invalid_argument when a value is out of range.
  void Validate() const;
};

/// The shapes of one object, in the work frame.
struct ObjectShape {
  /// Gravity-aligned box: z along up, from the table to the object's top; x and y along the
  /// smallest-area rectangle around the footprint (the points projected on the table).
  worldmodel::OrientedBox box{Eigen::Isometry3d::Identity(), Eigen::Vector3d::Zero()};
  /// A vertical cylinder standing on the table, when the object is round.
  std::optional<worldmodel::Cylinder> cylinder;
  double circle_rms_m = -1.0;     ///< side points to the fitted circle (-1: no fit)
  double rectangle_rms_m = -1.0;  ///< side points to their smallest rectangle (-1: no fit)

  /// The cylinder when the object is round, else the box.
  worldmodel::Shape shape() const {
    if (cylinder) return *cylinder;
    return box;
  }
};

/// Fits a box (and a cylinder when round) to an object's points and their unit normals (NaN
/// where unknown; or no normals at all), standing on `table`; everything in the work frame.
/// Throws std::invalid_argument for no points, normals that are neither empty nor one per point,
/// or invalid params.
ObjectShape FitObjectShape(const std::vector<Eigen::Vector3d>& points,
                           const std::vector<Eigen::Vector3d>& normals, const Table& table,
                           const ShapeParams& params = {});

}  // namespace pickplace::segmentation
