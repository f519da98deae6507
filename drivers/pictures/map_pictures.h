#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "worldmodel/collision_map.h"
#include "worldmodel/colour.h"
#include "worldmodel/shape.h"

namespace pickplace::drivers {

/// A virtual camera for pictures: pose in base_link (optical convention: z forward, x right,
/// y down), image size and horizontal field of view.
struct PictureView {
  Eigen::Isometry3d X_base_camera = Eigen::Isometry3d::Identity();
  int width = 960;
  int height = 720;
  double horizontal_fov_rad = 1.0;
};

/// A view from behind and above the robot's head looking at `target_base`, like the seed's
/// figures: the camera stands `distance_m` from the target, raised by `elevation_rad`.
PictureView ViewFromRobotSide(const Eigen::Vector3d& target_base, double distance_m = 1.6,
                              double elevation_rad = 0.55);

/// A view from `eye` looking at `target` (both in base_link), image up towards +z.
PictureView LookAtView(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);

/// Writes the collision map as a PNG: known objects green, stereo voxels grey, laser-only cells
/// magenta (the seed's Figure 1). Throws PictureError when the file cannot be written.
void WriteCollisionMapPicture(const worldmodel::CollisionMap& map, const PictureView& view,
                              const std::string& path);

/// Writes the known objects drawn over a stereo cloud (base_link points with their colours, or
/// grey when `colours` is empty) as a PNG (the seed's Figure 2): object surfaces green, their edges
/// dark green, labelled with their ids.
void WriteKnownObjectsPicture(const std::vector<worldmodel::KnownObject>& objects,
                              const std::vector<Eigen::Vector3d>& stereo_base,
                              const std::vector<worldmodel::Rgb>& colours, const PictureView& view,
                              const std::string& path);

/// One drawn state of a robot motion: the robot's collision spheres (centre, radius in base_link),
/// an optional held object, and the colour of the segment it belongs to.
struct MotionPictureFrame {
  std::vector<std::pair<Eigen::Vector3d, double>> spheres;
  std::optional<worldmodel::Shape> held;
  worldmodel::Rgb colour;
};

/// Writes a picture of a motion as a PNG: the known objects (green, with their edges and ids),
/// the robot's spheres at each frame in its segment's colour, the held object, and the tool
/// path as a dark line; `legend` names the segment colours. Throws PictureError when the file
/// cannot be written.
void WriteMotionPicture(const std::vector<worldmodel::KnownObject>& objects,
                        const std::vector<MotionPictureFrame>& frames,
                        const std::vector<Eigen::Vector3d>& tool_path,
                        const std::vector<std::pair<std::string, worldmodel::Rgb>>& legend,
                        const PictureView& view, const std::string& path);

}  // namespace pickplace::drivers
