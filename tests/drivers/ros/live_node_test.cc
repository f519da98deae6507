// The live loop end to end: roscore on a free loopback port (ros_test_main.cc), `pickplace
// sim-node` and `pickplace live` as a user starts them (with ROS remapping and private
// parameters), this test as a third ROS node checking what they publish, then SIGINT and no
// process left behind.

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>
#include <trajectory_msgs/JointTrajectory.h>
#include <visualization_msgs/MarkerArray.h>

#include "drivers/pcd/pcd_io.h"
#include "tests/drivers/ros/ros_test_util.h"

namespace pickplace::drivers::ros1 {
namespace {

namespace fs = std::filesystem;
using namespace testing;  // NOLINT: the test helpers

TEST(LiveNode, FollowsTheSimulatorAndShutsDownCleanly) {
  const fs::path dir = RosTestDir() / "live_node";
  fs::create_directories(dir);

  // Both nodes take the stereo cloud from a remapped topic; live has its own name and dump folder.
  const std::string remap = "/narrow_stereo_textured/points2:=/test/points";
  pid_t sim = Spawn({PICKPLACE_BIN, "sim-node", remap, "__name:=test_sim", "--stereo-rate", "5"},
                    dir / "sim.log");
  pid_t live =
      Spawn({PICKPLACE_BIN, "live", remap, "__name:=test_live",
             "_dump_dir:=" + (dir / "dump").string(), "--stats", (dir / "stats.json").string()},
            dir / "live.log");
  const ChildGuard sim_guard(&sim), live_guard(&live);

  ros::NodeHandle nh;
  std::mutex m;
  std::vector<sensor_msgs::PointCloud2> maps;
  std::vector<visualization_msgs::MarkerArray> markers;
  std::vector<std::string> worlds, statuses;
  sensor_msgs::JointState joints;
  auto s1 = nh.subscribe<sensor_msgs::PointCloud2>(
      "/pickplace/collision_map", 2, [&](const sensor_msgs::PointCloud2ConstPtr& msg) {
        std::lock_guard<std::mutex> l(m);
        maps.push_back(*msg);
      });
  auto s2 = nh.subscribe<visualization_msgs::MarkerArray>(
      "/pickplace/objects", 2, [&](const visualization_msgs::MarkerArrayConstPtr& msg) {
        std::lock_guard<std::mutex> l(m);
        markers.push_back(*msg);
      });
  auto s3 = nh.subscribe<std_msgs::String>("/pickplace/world", 2,
                                           [&](const std_msgs::StringConstPtr& msg) {
                                             std::lock_guard<std::mutex> l(m);
                                             worlds.push_back(msg->data);
                                           });
  auto s4 = nh.subscribe<std_msgs::String>("/pickplace/plan_status", 2,
                                           [&](const std_msgs::StringConstPtr& msg) {
                                             std::lock_guard<std::mutex> l(m);
                                             statuses.push_back(msg->data);
                                           });
  auto s5 = nh.subscribe<sensor_msgs::JointState>("/joint_states", 10,
                                                  [&](const sensor_msgs::JointStateConstPtr& msg) {
                                                    std::lock_guard<std::mutex> l(m);
                                                    joints = *msg;
                                                  });
  const auto count = [&](const auto& v) {
    std::lock_guard<std::mutex> l(m);
    return v.size();
  };
  // The first maps come before the first laser sweep is complete (a sweep takes a second).
  const auto laser_points = [&] {
    std::lock_guard<std::mutex> l(m);
    if (maps.empty()) return std::size_t{0};
    std::size_t n = 0;
    sensor_msgs::PointCloud2ConstIterator<std::uint32_t> layer(maps.back(), "layer");
    for (std::size_t i = 0; i < maps.back().width; ++i, ++layer) n += *layer == 3;
    return n;
  };
  ASSERT_TRUE(WaitFor([&] { return laser_points() > 0 && count(worlds) >= 1; }, 90.0))
      << "live.log:\n"
      << ReadFile(dir / "live.log") << "\nsim.log:\n"
      << ReadFile(dir / "sim.log");

  // The remapped topic is the one in use.
  ros::master::V_TopicInfo topics;
  ASSERT_TRUE(ros::master::getTopics(topics));
  std::set<std::string> names;
  for (const auto& t : topics) names.insert(t.name);
  EXPECT_TRUE(names.count("/test/points"));
  EXPECT_FALSE(names.count("/narrow_stereo_textured/points2"));

  {
    std::lock_guard<std::mutex> l(m);
    // Collision map: x, y, z and a layer field; all three layers present once a sweep is in.
    const auto& map = maps.back();
    EXPECT_EQ(map.header.frame_id, "base_link");
    std::set<std::string> fields;
    for (const auto& f : map.fields) fields.insert(f.name);
    EXPECT_EQ(fields, (std::set<std::string>{"x", "y", "z", "layer"}));
    std::size_t per_layer[4] = {0, 0, 0, 0};
    sensor_msgs::PointCloud2ConstIterator<std::uint32_t> layer(map, "layer");
    for (std::size_t i = 0; i < map.width * map.height; ++i, ++layer) {
      ASSERT_GE(*layer, 1u);
      ASSERT_LE(*layer, 3u);
      ++per_layer[*layer];
    }
    EXPECT_GT(per_layer[1], 0u);
    EXPECT_GT(per_layer[2], 0u);
    EXPECT_GT(per_layer[3], 0u) << "no laser layer: sweeps not assembled";

    // Markers: the table, cabinet parts, the scene's two objects, each with a label.
    ASSERT_FALSE(markers.empty());
    std::set<std::string> labels;
    std::set<std::pair<std::string, int>> ids;
    for (const auto& mk : markers.back().markers) {
      ids.insert({mk.ns, mk.id});
      if (mk.ns == "labels") labels.insert(mk.text);
    }
    EXPECT_TRUE(ids.count({"table", 0}));
    EXPECT_TRUE(ids.count({"cabinet", 0}));
    EXPECT_TRUE(ids.count({"objects", 0}));
    EXPECT_TRUE(ids.count({"objects", 1}));
    for (const char* text : {"table", "cabinet_left", "cabinet_right", "thing0", "thing1"}) {
      EXPECT_TRUE(labels.count(text)) << text;
    }

    // World JSON: the node's resolved name as source, the table of the swap scene (top 0.70 m).
    const std::string& w = worlds.back();
    EXPECT_NE(w.find("\"source\": \"ros:/test_live\""), std::string::npos) << w.substr(0, 200);
    std::smatch h;
    ASSERT_TRUE(std::regex_search(w, h, std::regex("\"height\": ([0-9.]+)")));
    EXPECT_NEAR(std::stod(h[1]), 0.70, 0.01);
    EXPECT_NE(w.find("\"id\": \"thing0\""), std::string::npos);
  }

  // Services of the node's private namespace.
  std_srvs::Trigger dump;
  ASSERT_TRUE(ros::service::call("/test_live/dump_collision_map", dump));
  EXPECT_TRUE(dump.response.success) << dump.response.message;
  const auto pcd = drivers::ReadPcd((dir / "dump" / "collision_map.pcd").string());
  EXPECT_FALSE(pcd.labels.empty());
  EXPECT_TRUE(fs::exists(dir / "dump" / "world.json"));
  std_srvs::Trigger reset;
  ASSERT_TRUE(ros::service::call("/test_live/reset", reset));
  EXPECT_TRUE(reset.response.success);

  // A goal naming a region the scene does not have is a bad goal (live_planning_test plans
  // good ones); the node keeps running.
  auto goal_pub = nh.advertise<std_msgs::String>("/pickplace/goal", 1, true);
  std_msgs::String goal;
  goal.data = "In(thing0, goal)";
  goal_pub.publish(goal);
  ASSERT_TRUE(WaitFor([&] { return count(statuses) >= 1; }, 60.0));
  {
    std::lock_guard<std::mutex> l(m);
    EXPECT_EQ(statuses.back().rfind("bad goal: ", 0), 0u) << statuses.back();
  }

  // Controller commands: the arm follows (clamped to its limits), the head moves.
  auto arm_pub =
      nh.advertise<trajectory_msgs::JointTrajectory>("/r_arm_controller/command", 1, true);
  auto head_pub =
      nh.advertise<trajectory_msgs::JointTrajectory>("/head_traj_controller/command", 1, true);
  trajectory_msgs::JointTrajectory arm;
  arm.joint_names = {"r_shoulder_pan_joint", "r_elbow_flex_joint"};
  arm.points.resize(1);
  arm.points[0].positions = {-0.5, 1.0};  // elbow flex limit is 0
  arm.points[0].time_from_start = ros::Duration(0.3);
  trajectory_msgs::JointTrajectory head;
  head.joint_names = {"head_pan_joint", "head_tilt_joint"};
  head.points.resize(1);
  head.points[0].positions = {0.2, 0.8};
  head.points[0].time_from_start = ros::Duration(0.3);
  ASSERT_TRUE(WaitFor(
      [&] { return arm_pub.getNumSubscribers() > 0 && head_pub.getNumSubscribers() > 0; }, 10));
  arm_pub.publish(arm);
  head_pub.publish(head);
  const auto joint = [&](const std::string& n) {
    std::lock_guard<std::mutex> l(m);
    for (std::size_t i = 0; i < joints.name.size(); ++i) {
      if (joints.name[i] == n) return joints.position[i];
    }
    return -99.0;
  };
  EXPECT_TRUE(WaitFor([&] { return std::abs(joint("head_tilt_joint") - 0.8) < 1e-9; }, 20.0));
  EXPECT_NEAR(joint("head_pan_joint"), 0.2, 1e-9);
  EXPECT_NEAR(joint("r_shoulder_pan_joint"), -0.5, 1e-9);
  EXPECT_NEAR(joint("r_elbow_flex_joint"), 0.0, 1e-9);
  // The new viewpoint gives a new collision map after the reset.
  const std::size_t before = count(maps);
  EXPECT_TRUE(WaitFor([&] { return count(maps) > before; }, 60.0));

  EXPECT_EQ(InterruptAndWait(live, 20.0), 0) << ReadFile(dir / "live.log");
  EXPECT_EQ(InterruptAndWait(sim, 20.0), 0) << ReadFile(dir / "sim.log");
  EXPECT_TRUE(WaitFor([&] { return GroupGone(live) && GroupGone(sim); }, 10.0))
      << "processes left behind";
  const std::string stats = ReadFile(dir / "stats.json");
  std::smatch u;
  ASSERT_TRUE(std::regex_search(stats, u, std::regex("\"updates\": ([0-9]+)"))) << stats;
  EXPECT_GE(std::stoi(u[1]), 3);
  EXPECT_NE(ReadFile(dir / "live.log").find("live:"), std::string::npos);
  EXPECT_EQ(SanitizerReport(ReadFile(dir / "live.log")), "") << ReadFile(dir / "live.log");
  EXPECT_EQ(SanitizerReport(ReadFile(dir / "sim.log")), "") << ReadFile(dir / "sim.log");
  if (!HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace pickplace::drivers::ros1
