#pragma once

#include <optional>
#include <string>
#include <variant>

#include "worldmodel/cylinder.h"
#include "worldmodel/oriented_box.h"

namespace pickplace::worldmodel {

/// The solids the world model is made of.
using Shape = std::variant<OrientedBox, Cylinder>;

/// "box" or "cylinder".
std::string ShapeKindName(const Shape& shape);

/// Pose of the shape's centre in its frame.
const Eigen::Isometry3d& PoseOf(const Shape& shape);

/// The shape moved so that its centre pose is `X_F_shape`, keeping its dimensions.
Shape WithPose(const Shape& shape, const Eigen::Isometry3d& X_F_shape);

/// The same shape expressed in frame G, given X_G_F.
Shape TransformShape(const Shape& shape, const Eigen::Isometry3d& X_G_F);

/// Signed distance from a point to the shape's surface (negative inside), metres.
double SignedDistance(const Shape& shape, const Eigen::Vector3d& p_F);

/// Point in shape, inflated by tolerance_m >= 0.
bool Contains(const Shape& shape, const Eigen::Vector3d& p_F, double tolerance_m = 0.0);

/// Support point of the shape along a direction.
Eigen::Vector3d Support(const Shape& shape, const Eigen::Vector3d& direction_F);

/// The smallest box, oriented like the shape, that holds it (for a cylinder: a square prism).
OrientedBox BoundingBox(const Shape& shape);

/// Volume in cubic metres.
double Volume(const Shape& shape);

/// A copy shrunk by `margin_m` on every face (radius and half extents minus margin, never below
/// zero); used to test for interpenetration while allowing resting contact. Throws
/// std::invalid_argument when the margin is negative or not finite.
Shape Shrunk(const Shape& shape, double margin_m);

}  // namespace pickplace::worldmodel
