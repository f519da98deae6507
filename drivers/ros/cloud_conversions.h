#pragma once

// ROS message conversions of the project's clouds. Includes ROS headers: only drivers/ros and its
// tests include this file.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <geometry_msgs/Transform.h>
#include <ros/time.h>
#include <sensor_msgs/PointCloud2.h>
#include <Eigen/Geometry>

#include "worldmodel/collision_map.h"
#include "worldmodel/point_cloud.h"

namespace pickplace::drivers::ros1 {

/// A ROS message the project cannot use (wrong fields, inconsistent sizes, big-endian data); the
/// message names the topic or field and what was expected.
class RosDataError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Seconds as ROS time. Throws RosDataError for a negative or non-finite time.
ros::Time ToRosTime(double stamp_s);

/// An Eigen pose as a geometry_msgs/Transform, and back (the quaternion normalised).
geometry_msgs::Transform ToTransformMsg(const Eigen::Isometry3d& X);
Eigen::Isometry3d FromTransformMsg(const geometry_msgs::Transform& t);

/// The cloud as sensor_msgs/PointCloud2 in its own frame (header.frame_id = cloud.frame_id,
/// stamp = cloud.stamp_s): fields x, y, z (float32) and, with colours, rgb (float32-packed
/// 0x00RRGGBB, as PCL's PointXYZRGB), packed without padding as the PR2's stereo_image_proc
/// publishes them (point_step 16, or 12 without colour).
/// Organized clouds keep width x height and NaN points (is_dense false). X_base_sensor is not
/// part of the message: tf carries it. Throws std::invalid_argument on an invalid cloud.
sensor_msgs::PointCloud2 ToPointCloud2(const worldmodel::PointCloud& cloud);

/// A PointCloud2 as the project's cloud in the message's frame: float32 x, y, z required; rgb or
/// rgba (float32 or uint32 packed) read when present; width x height kept; X_base_sensor left
/// identity (the caller looks it up in tf). Throws RosDataError naming the field or size that is
/// wrong (missing x/y/z, non-float coordinates, big-endian, data shorter than row_step * height).
worldmodel::PointCloud FromPointCloud2(const sensor_msgs::PointCloud2& msg);

/// The collision map's dump points (base_link) as an unorganized PointCloud2 with float32 x, y,
/// z and a uint32 `layer` field (1 known objects, 2 stereo points, 3 laser points), stamped.
sensor_msgs::PointCloud2 CollisionMapToPointCloud2(const worldmodel::CollisionMap& map,
                                                   const ros::Time& stamp,
                                                   double surface_spacing_m = 0.01);

}  // namespace pickplace::drivers::ros1
