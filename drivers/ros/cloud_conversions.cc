#include "drivers/ros/cloud_conversions.h"

#include <cmath>
#include <cstring>
#include <limits>

#include <sensor_msgs/point_cloud2_iterator.h>

namespace pickplace::drivers::ros1 {
namespace {

const sensor_msgs::PointField* FindField(const sensor_msgs::PointCloud2& msg,
                                         const std::string& name) {
  for (const auto& f : msg.fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

}  // namespace

::ros::Time ToRosTime(double stamp_s) {
  if (!std::isfinite(stamp_s) || stamp_s < 0.0 || stamp_s > 4.0e9) {
    throw RosDataError("time " + std::to_string(stamp_s) + " s is not a valid ROS time");
  }
  return ::ros::Time(stamp_s);
}

geometry_msgs::Transform ToTransformMsg(const Eigen::Isometry3d& X) {
  geometry_msgs::Transform t;
  t.translation.x = X.translation().x();
  t.translation.y = X.translation().y();
  t.translation.z = X.translation().z();
  const Eigen::Quaterniond q(X.linear());
  t.rotation.x = q.x();
  t.rotation.y = q.y();
  t.rotation.z = q.z();
  t.rotation.w = q.w();
  return t;
}

Eigen::Isometry3d FromTransformMsg(const geometry_msgs::Transform& t) {
  Eigen::Quaterniond q(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z);
  if (!(q.norm() > 1e-9)) throw RosDataError("transform with a zero quaternion");
  q.normalize();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q.toRotationMatrix();
  X.translation() = Eigen::Vector3d(t.translation.x, t.translation.y, t.translation.z);
  return X;
}

sensor_msgs::PointCloud2 ToPointCloud2(const worldmodel::PointCloud& cloud) {
  cloud.Validate();
  sensor_msgs::PointCloud2 msg;
  msg.header.frame_id = cloud.frame_id;
  msg.header.stamp = ToRosTime(cloud.stamp_s);
  sensor_msgs::PointCloud2Modifier mod(msg);
  // Packed as stereo_image_proc packs the PR2's points2 (no padding: 16 bytes a point), which
  // halves what goes over the wire against PCL's 32-byte PointXYZRGB layout.
  if (cloud.has_colours()) {
    mod.setPointCloud2Fields(
        4, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1, sensor_msgs::PointField::FLOAT32, "z",
        1, sensor_msgs::PointField::FLOAT32, "rgb", 1, sensor_msgs::PointField::FLOAT32);
  } else {
    mod.setPointCloud2Fields(3, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1,
                             sensor_msgs::PointField::FLOAT32, "z", 1,
                             sensor_msgs::PointField::FLOAT32);
  }
  // resize(n) makes an unorganized cloud; set the organized shape after it.
  mod.resize(cloud.size());
  msg.width = cloud.width;
  msg.height = cloud.height;
  msg.row_step = msg.width * msg.point_step;
  msg.is_bigendian = false;
  bool dense = true;
  sensor_msgs::PointCloud2Iterator<float> x(msg, "x");
  for (std::size_t i = 0; i < cloud.size(); ++i, ++x) {
    const Eigen::Vector3f& p = cloud.points[i];
    x[0] = p.x();
    x[1] = p.y();
    x[2] = p.z();
    dense = dense && p.allFinite();
  }
  if (cloud.has_colours()) {
    sensor_msgs::PointCloud2Iterator<std::uint8_t> rgb(msg, "rgb");
    for (std::size_t i = 0; i < cloud.size(); ++i, ++rgb) {
      // PCL's packing: little-endian b, g, r, then an unused byte.
      rgb[0] = cloud.colours[i].b;
      rgb[1] = cloud.colours[i].g;
      rgb[2] = cloud.colours[i].r;
      rgb[3] = 0;
    }
  }
  msg.is_dense = dense;
  return msg;
}

worldmodel::PointCloud FromPointCloud2(const sensor_msgs::PointCloud2& msg) {
  const std::string what = "PointCloud2 in frame '" + msg.header.frame_id + "'";
  if (msg.is_bigendian) throw RosDataError(what + ": big-endian data is not supported");
  for (const char* axis : {"x", "y", "z"}) {
    const auto* f = FindField(msg, axis);
    if (!f) throw RosDataError(what + ": no '" + axis + "' field");
    if (f->datatype != sensor_msgs::PointField::FLOAT32) {
      throw RosDataError(what + ": field '" + axis + "' is not float32");
    }
    if (std::uint64_t{f->offset} + 4 > msg.point_step) {  // 64 bits: an offset near 2^32 wraps
      throw RosDataError(what + ": field '" + axis + "' lies outside point_step");
    }
  }
  const std::uint64_t n = static_cast<std::uint64_t>(msg.width) * msg.height;
  if (msg.row_step < static_cast<std::uint64_t>(msg.width) * msg.point_step ||
      msg.data.size() < static_cast<std::uint64_t>(msg.row_step) * msg.height) {
    throw RosDataError(what + ": data holds " + std::to_string(msg.data.size()) +
                       " bytes, less than width x height x point_step (" +
                       std::to_string(msg.width) + " x " + std::to_string(msg.height) + " x " +
                       std::to_string(msg.point_step) + ")");
  }
  const sensor_msgs::PointField* colour = FindField(msg, "rgb");
  if (!colour) colour = FindField(msg, "rgba");
  if (colour && (colour->datatype != sensor_msgs::PointField::FLOAT32 &&
                 colour->datatype != sensor_msgs::PointField::UINT32)) {
    colour = nullptr;  // an rgb field of another type is not PCL's packing: ignore it
  }
  if (colour && std::uint64_t{colour->offset} + 4 > msg.point_step) {
    throw RosDataError(what + ": field '" + colour->name + "' lies outside point_step");
  }
  const std::uint32_t ox = FindField(msg, "x")->offset;
  const std::uint32_t oy = FindField(msg, "y")->offset;
  const std::uint32_t oz = FindField(msg, "z")->offset;

  worldmodel::PointCloud cloud;
  cloud.frame_id = msg.header.frame_id;
  cloud.stamp_s = msg.header.stamp.toSec();
  cloud.width = msg.width;
  cloud.height = msg.height == 0 ? 1 : msg.height;
  if (msg.height == 0) cloud.width = 0;
  cloud.points.resize(n);
  if (colour) cloud.colours.resize(n);
  // Rows may be padded (row_step > width * point_step); walk them explicitly.
  std::size_t i = 0;
  for (std::uint32_t row = 0; row < msg.height; ++row) {
    const std::uint8_t* base = msg.data.data() + static_cast<std::size_t>(row) * msg.row_step;
    for (std::uint32_t col = 0; col < msg.width; ++col, ++i) {
      const std::uint8_t* pt = base + static_cast<std::size_t>(col) * msg.point_step;
      float xyz[3];
      std::memcpy(&xyz[0], pt + ox, 4);
      std::memcpy(&xyz[1], pt + oy, 4);
      std::memcpy(&xyz[2], pt + oz, 4);
      cloud.points[i] = Eigen::Vector3f(xyz[0], xyz[1], xyz[2]);
      if (colour) {
        const std::uint8_t* c = pt + colour->offset;
        cloud.colours[i] = worldmodel::Rgb{c[2], c[1], c[0]};
      }
    }
  }
  return cloud;
}

sensor_msgs::PointCloud2 CollisionMapToPointCloud2(const worldmodel::CollisionMap& map,
                                                   const ::ros::Time& stamp,
                                                   double surface_spacing_m) {
  const auto points = map.DumpPoints(surface_spacing_m);
  sensor_msgs::PointCloud2 msg;
  msg.header.frame_id = "base_link";
  msg.header.stamp = stamp;
  sensor_msgs::PointCloud2Modifier mod(msg);
  mod.setPointCloud2Fields(
      4, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1, sensor_msgs::PointField::FLOAT32, "z", 1,
      sensor_msgs::PointField::FLOAT32, "layer", 1, sensor_msgs::PointField::UINT32);
  mod.resize(points.size());
  sensor_msgs::PointCloud2Iterator<float> x(msg, "x");
  sensor_msgs::PointCloud2Iterator<std::uint32_t> layer(msg, "layer");
  for (const auto& d : points) {
    x[0] = static_cast<float>(d.p_base.x());
    x[1] = static_cast<float>(d.p_base.y());
    x[2] = static_cast<float>(d.p_base.z());
    *layer = static_cast<std::uint32_t>(d.layer);
    ++x;
    ++layer;
  }
  msg.is_dense = true;
  return msg;
}

}  // namespace pickplace::drivers::ros1
