#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "worldmodel/world_model.h"

namespace pickplace::segmentation {

/// The original world specification of the cabinet (seed section 2.3) as configurable defaults,
/// and how the parts are refined by the points that see them.
struct CabinetSpecParams {
  /// The left wall's outer face stands this far right of the table's left edge.
  double left_wall_inset_m = 0.10;
  double height_m = 0.50;
  double depth_m = 0.33;
  double wall_thickness_m = 0.03;
  /// Top surface of each shelf above the table.
  std::vector<double> shelf_heights_m = {0.27};
  /// A back wall: the top and shelves end at its inner face
  /// (CabinetBuilderTest.ACabinetWithABackHasABackPartAndShallowerShelves).
  bool has_back = false;
  /// The right wall's inner face stands at the rightmost point above the table, within the
  /// cabinet's depth and below its first shelf: the right wall itself where the camera sees it,
  /// else the rightmost object (the original rule).
  double rightmost_quantile = 0.01;
  /// Points above this height (over the table) are taken for the wall when there are at least
  /// min_fit_points of them: movable objects are lower (their tops 3-9 cm up).
  double wall_evidence_height_m = 0.12;
  /// Refinement: points within fit_window_m of a predicted face (and inside the part's extent)
  /// measure it when there are at least min_fit_points of them; with fewer the part stays where
  /// the specification puts it (CabinetBuilderTest.UnseenPartsFollowTheWorldSpecificationAndSaySo).
  double fit_window_m = 0.04;
  /// A wall's inner face is searched this far either side of where the specification puts it
  /// (the table's left edge is often hidden, by books as in the original).
  double wall_search_m = 0.1;
  int min_fit_points = 30;

  /// Throws std::invalid_argument when a value is out of range.
  void Validate() const;
};

/// Builds the cabinet standing on `table` by the world specification, refined by `points_base`
/// (stereo and laser points in base_link; objects' points may be among them). Parts are named as
/// in scene files: cabinet_left, cabinet_right, cabinet_top, cabinet_shelf<i>, cabinet_back.
/// Returns nullopt when no point stands above the table inside the cabinet's depth (nothing to
/// place the right wall by). Throws std::invalid_argument on invalid params.
std::optional<worldmodel::CabinetModel> BuildCabinet(
    const worldmodel::TableModel& table, const std::vector<Eigen::Vector3d>& points_base,
    const CabinetSpecParams& params = {});

}  // namespace pickplace::segmentation
