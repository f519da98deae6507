#include "drivers/ros/markers.h"

#include <map>

#include <gtest/gtest.h>

#include "worldmodel/pose.h"

namespace pickplace::drivers::ros1 {
namespace {

TEST(WorldMarkers, OneMarkerAndOneLabelPerThing) {
  worldmodel::WorldModel w;
  w.table = worldmodel::TableModel{
      0.7,
      {Eigen::Vector3d(0.6, -0.5, 0.7), Eigen::Vector3d(0.6, 0.5, 0.7)},
      worldmodel::OrientedBox(worldmodel::MakePose(0.9, 0, 0.69), {0.3, 0.5, 0.01})};
  worldmodel::CabinetModel cab;
  cab.parts.push_back(
      {"cabinet_left",
       worldmodel::OrientedBox(worldmodel::MakePose(0.9, 0.3, 0.95), {0.16, 0.015, 0.25}), true,
       100});
  w.cabinet = cab;
  worldmodel::ObjectModel can;
  can.id = "thing0";
  can.box = worldmodel::OrientedBox(worldmodel::MakePose(0.8, -0.1, 0.74), {0.03, 0.03, 0.04});
  can.cylinder = worldmodel::Cylinder(worldmodel::MakePose(0.8, -0.1, 0.74), 0.03, 0.08);
  can.colour = {255, 0, 0};
  worldmodel::ObjectModel box;
  box.id = "thing3";
  box.box =
      worldmodel::OrientedBox(worldmodel::MakePose(0.7, 0.1, 0.74, 0, 0, 0.3), {0.04, 0.03, 0.04});
  w.objects = {can, box};

  const auto msg = WorldMarkers(w, ros::Time(2.0));
  ASSERT_FALSE(msg.markers.empty());
  EXPECT_EQ(msg.markers[0].action, visualization_msgs::Marker::DELETEALL);
  std::map<std::pair<std::string, int>, visualization_msgs::Marker> by_id;
  for (std::size_t i = 1; i < msg.markers.size(); ++i) {
    const auto& m = msg.markers[i];
    EXPECT_EQ(m.header.frame_id, "base_link");
    EXPECT_TRUE(by_id.emplace(std::make_pair(m.ns, m.id), m).second)
        << "duplicate " << m.ns << m.id;
  }
  EXPECT_EQ(msg.markers.size(), 1u + 2u * 4u);  // table, one part, two objects: shape + label
  EXPECT_EQ(by_id.at({"table", 0}).type, visualization_msgs::Marker::CUBE);
  EXPECT_DOUBLE_EQ(by_id.at({"table", 0}).scale.y, 1.0);
  EXPECT_EQ(by_id.at({"cabinet", 0}).type, visualization_msgs::Marker::CUBE);
  const auto& m_can = by_id.at({"objects", 0});
  EXPECT_EQ(m_can.type, visualization_msgs::Marker::CYLINDER);
  EXPECT_DOUBLE_EQ(m_can.scale.x, 0.06);
  EXPECT_FLOAT_EQ(m_can.color.r, 1.0f);
  const auto& m_box = by_id.at({"objects", 3});
  EXPECT_NEAR(2 * std::atan2(m_box.pose.orientation.z, m_box.pose.orientation.w), 0.3, 1e-9);
  EXPECT_EQ(by_id.at({"labels", 1000}).text, "thing0");
  EXPECT_EQ(by_id.at({"labels", 1003}).text, "thing3");
  EXPECT_EQ(by_id.at({"labels", 100}).text, "cabinet_left");
  EXPECT_EQ(by_id.at({"labels", 0}).text, "table");
}

}  // namespace
}  // namespace pickplace::drivers::ros1
