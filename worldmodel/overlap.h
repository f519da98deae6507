#pragma once

#include <optional>

#include <Eigen/Core>

#include "worldmodel/shape.h"

namespace pickplace::worldmodel {

/// Overlap tests between solids, all in one common frame.
///
/// Tolerance: every test takes `tolerance_m` >= 0 and reports two shapes as overlapping when the
/// distance between them is at most `tolerance_m` (so touching shapes overlap at tolerance 0, and
/// a positive tolerance is a safety margin). The answer is exact up to floating-point rounding
/// (about 1e-9 m for shapes of robot size): shapes closer than `tolerance_m` always overlap,
/// shapes farther apart than `tolerance_m` + 1e-9 never do. Throws std::invalid_argument when
/// the tolerance is negative or not finite.
///
/// Box-box uses the separating-axis test over all 15 axes (Gottschalk, Lin & Manocha 1996), falling
/// back to GJK distance only when the tolerance band makes the axes inconclusive. Pairs with a
/// cylinder use the exact parallel-axis test where it applies and GJK (Gilbert, Johnson & Keerthi
/// 1988) on the exact support functions otherwise.
bool Overlaps(const OrientedBox& a, const OrientedBox& b, double tolerance_m = 0.0);
bool Overlaps(const OrientedBox& a, const Cylinder& b, double tolerance_m = 0.0);
bool Overlaps(const Cylinder& a, const OrientedBox& b, double tolerance_m = 0.0);
bool Overlaps(const Cylinder& a, const Cylinder& b, double tolerance_m = 0.0);
bool Overlaps(const Shape& a, const Shape& b, double tolerance_m = 0.0);

/// Euclidean distance between two solids (metres); 0 when they touch or overlap.
double Distance(const Shape& a, const Shape& b);

/// How far two overlapping solids interpenetrate: the shortest translation of `b` along
/// `direction` (unit, pointing from a to b) by `depth_m` that separates them.
struct Penetration {
  double depth_m = 0.0;
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
};

/// Exact penetration depth of two boxes (the minimum over the 15 separating axes), or nullopt
/// when they do not overlap.
std::optional<Penetration> PenetrationDepth(const OrientedBox& a, const OrientedBox& b);

/// Exact penetration depth of two cylinders with parallel axes (within 1e-9 rad), or nullopt when
/// they do not overlap. Throws std::invalid_argument when the axes are not parallel.
std::optional<Penetration> PenetrationDepth(const Cylinder& a, const Cylinder& b);

/// Shape-contained-in-box: true when every point of `inner` lies inside `outer` inflated by
/// `tolerance_m` >= 0. Exact (support function against the box's six faces), with the same
/// rounding band as Overlaps: a face of `inner` lying on a face of `outer` counts as inside.
/// Throws std::invalid_argument when the tolerance is negative or not finite.
bool ContainedIn(const Shape& inner, const OrientedBox& outer, double tolerance_m = 0.0);

}  // namespace pickplace::worldmodel
