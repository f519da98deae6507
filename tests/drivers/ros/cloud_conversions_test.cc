#include "drivers/ros/cloud_conversions.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl_conversions/pcl_conversions.h>
#include <sensor_msgs/point_cloud2_iterator.h>

#include "worldmodel/pose.h"

namespace pickplace::drivers::ros1 {
namespace {

worldmodel::PointCloud Organized(int w, int h, bool colours) {
  worldmodel::PointCloud c;
  c.width = w;
  c.height = h;
  c.frame_id = "narrow_stereo_optical_frame";
  c.stamp_s = 12.25;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      if ((u + v) % 3 == 0) {
        c.points.emplace_back(nan, nan, nan);
      } else {
        c.points.emplace_back(0.01f * u, -0.02f * v, 1.0f + 0.001f * (u * v));
      }
      if (colours) {
        c.colours.push_back({static_cast<std::uint8_t>(10 * u), static_cast<std::uint8_t>(7 * v),
                             static_cast<std::uint8_t>(u + v)});
      }
    }
  }
  return c;
}

TEST(CloudConversions, OrganizedXyzRgbMatchesPclsReading) {
  const worldmodel::PointCloud c = Organized(7, 5, true);
  const sensor_msgs::PointCloud2 msg = ToPointCloud2(c);
  EXPECT_EQ(msg.width, 7u);
  EXPECT_EQ(msg.height, 5u);
  EXPECT_EQ(msg.point_step, 16u);
  EXPECT_EQ(msg.row_step, 7u * 16u);
  EXPECT_FALSE(msg.is_dense);
  EXPECT_EQ(msg.header.frame_id, "narrow_stereo_optical_frame");
  EXPECT_DOUBLE_EQ(msg.header.stamp.toSec(), 12.25);
  // PCL reads the message independently of our reader.
  pcl::PointCloud<pcl::PointXYZRGB> pcl_cloud;
  pcl::fromROSMsg(msg, pcl_cloud);
  ASSERT_EQ(pcl_cloud.width, 7u);
  ASSERT_EQ(pcl_cloud.height, 5u);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const auto& p = pcl_cloud.points[i];
    if (!c.points[i].allFinite()) {
      EXPECT_TRUE(std::isnan(p.x) && std::isnan(p.y) && std::isnan(p.z)) << i;
    } else {
      EXPECT_EQ(p.x, c.points[i].x());
      EXPECT_EQ(p.y, c.points[i].y());
      EXPECT_EQ(p.z, c.points[i].z());
    }
    EXPECT_EQ(p.r, c.colours[i].r);
    EXPECT_EQ(p.g, c.colours[i].g);
    EXPECT_EQ(p.b, c.colours[i].b);
  }
  // And ours reads back what we wrote, NaNs kept in place.
  const worldmodel::PointCloud back = FromPointCloud2(msg);
  EXPECT_EQ(back.width, 7u);
  EXPECT_EQ(back.height, 5u);
  ASSERT_EQ(back.size(), c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_EQ(back.points[i].allFinite(), c.points[i].allFinite());
    if (c.points[i].allFinite()) {
      EXPECT_EQ(back.points[i], c.points[i]);
    }
    EXPECT_EQ(back.colours[i], c.colours[i]);
  }
}

TEST(CloudConversions, ReadsCloudsPclWrote) {
  pcl::PointCloud<pcl::PointXYZ> pcl_cloud;
  pcl_cloud.width = 4;
  pcl_cloud.height = 1;
  for (int i = 0; i < 4; ++i) pcl_cloud.points.emplace_back(i, 2.0f * i, -1.0f * i);
  sensor_msgs::PointCloud2 msg;
  pcl::toROSMsg(pcl_cloud, msg);
  msg.header.frame_id = "laser_tilt_link";
  const worldmodel::PointCloud c = FromPointCloud2(msg);
  ASSERT_EQ(c.size(), 4u);
  EXPECT_FALSE(c.has_colours());
  EXPECT_EQ(c.frame_id, "laser_tilt_link");
  for (int i = 0; i < 4; ++i) EXPECT_EQ(c.points[i], Eigen::Vector3f(i, 2.0f * i, -1.0f * i));
}

TEST(CloudConversions, RejectsMessagesItCannotRead) {
  sensor_msgs::PointCloud2 msg = ToPointCloud2(Organized(3, 2, false));
  sensor_msgs::PointCloud2 no_z = msg;
  no_z.fields.pop_back();
  EXPECT_THROW(FromPointCloud2(no_z), RosDataError);
  sensor_msgs::PointCloud2 short_data = msg;
  short_data.data.resize(short_data.data.size() / 2);
  EXPECT_THROW(FromPointCloud2(short_data), RosDataError);
  sensor_msgs::PointCloud2 big = msg;
  big.is_bigendian = true;
  EXPECT_THROW(FromPointCloud2(big), RosDataError);
  sensor_msgs::PointCloud2 doubles = msg;
  doubles.fields[0].datatype = sensor_msgs::PointField::FLOAT64;
  EXPECT_THROW(FromPointCloud2(doubles), RosDataError);
}

TEST(CloudConversions, TransformsRoundTrip) {
  const Eigen::Isometry3d X = worldmodel::MakePose(0.1, -0.2, 1.3, 0.3, -0.4, 2.0);
  const Eigen::Isometry3d Y = FromTransformMsg(ToTransformMsg(X));
  EXPECT_TRUE(X.isApprox(Y, 1e-12));
  EXPECT_THROW(ToRosTime(-1.0), RosDataError);
  EXPECT_THROW(ToRosTime(std::nan("")), RosDataError);
}

TEST(CloudConversions, CollisionMapLayersMatchTheMap) {
  worldmodel::CollisionMap map;
  const worldmodel::OrientedBox box(worldmodel::MakePose(1.0, 0, 0.7), {0.2, 0.3, 0.02});
  map.SetKnownObjects({{"table", worldmodel::KnownKind::kTable, box, false}});
  // Three stereo points in distinct voxels away from the table; one on it (dropped).
  map.SetStereoPoints({{0.5, 0.5, 1.0}, {0.5, 0.6, 1.0}, {0.5, 0.7, 1.0}, {1.0, 0.0, 0.72}});
  map.SetLaserPoints({{2.0, 0.0, 0.1}, {2.0, 0.5, 0.1}}, {0, 0, 1.2});
  const auto msg = CollisionMapToPointCloud2(map, ros::Time(5.0), 0.05);
  EXPECT_EQ(msg.header.frame_id, "base_link");
  std::size_t n[4] = {0, 0, 0, 0};
  sensor_msgs::PointCloud2ConstIterator<std::uint32_t> layer(msg, "layer");
  sensor_msgs::PointCloud2ConstIterator<float> x(msg, "x");
  for (std::size_t i = 0; i < msg.width; ++i, ++layer, ++x) {
    ASSERT_GE(*layer, 1u);
    ASSERT_LE(*layer, 3u);
    ++n[*layer];
    if (*layer == 1) {
      EXPECT_TRUE(box.Contains(Eigen::Vector3d(x[0], x[1], x[2]), 1e-4));
    }
  }
  EXPECT_GT(n[1], 0u);
  EXPECT_EQ(n[2], 3u);
  EXPECT_EQ(n[3], 2u);
}

}  // namespace
}  // namespace pickplace::drivers::ros1
