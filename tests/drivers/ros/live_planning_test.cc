// Planning on request in the live loop: roscore on a free loopback port, `pickplace sim-node`
// and `pickplace live` (with and without --execute) as a user starts them, this test as a third
// ROS node sending goals on /pickplace/goal and checking what comes back; then SIGINT and no
// process left behind. Also: every topic the shipped RViz configuration displays is one the
// live node publishes (or one of its inputs), with the message type the display needs.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <ros/topic.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/String.h>
#include <trajectory_msgs/JointTrajectory.h>
#include <yaml-cpp/yaml.h>
#include <Eigen/Geometry>

#include "tests/drivers/ros/ros_test_util.h"
#include "worldmodel/scene_yaml.h"
#include "worldmodel/world_from_scene.h"

namespace pickplace::drivers::ros1 {
namespace {

namespace fs = std::filesystem;
using namespace testing;  // NOLINT: the test helpers

// What the test node hears from the live node.
struct Listener {
  std::mutex m;
  std::vector<std::string> statuses, trees, worlds;
  std::vector<trajectory_msgs::JointTrajectory> planned;
  sensor_msgs::JointState joints;
  std::vector<ros::Subscriber> subs;

  explicit Listener(ros::NodeHandle& nh) {
    auto strings = [this](std::vector<std::string>* out) {
      return [this, out](const std_msgs::StringConstPtr& msg) {
        std::lock_guard<std::mutex> l(m);
        out->push_back(msg->data);
      };
    };
    subs.push_back(
        nh.subscribe<std_msgs::String>("/pickplace/plan_status", 50, strings(&statuses)));
    subs.push_back(nh.subscribe<std_msgs::String>("/pickplace/plan_tree", 5, strings(&trees)));
    subs.push_back(nh.subscribe<std_msgs::String>("/pickplace/world", 2, strings(&worlds)));
    subs.push_back(nh.subscribe<trajectory_msgs::JointTrajectory>(
        "/pickplace/planned_trajectory", 50,
        [this](const trajectory_msgs::JointTrajectoryConstPtr& msg) {
          std::lock_guard<std::mutex> l(m);
          planned.push_back(*msg);
        }));
    subs.push_back(nh.subscribe<sensor_msgs::JointState>(
        "/joint_states", 10, [this](const sensor_msgs::JointStateConstPtr& msg) {
          std::lock_guard<std::mutex> l(m);
          joints = *msg;
        }));
  }

  template <class T>
  std::size_t Count(const std::vector<T>& v) {
    std::lock_guard<std::mutex> l(m);
    return v.size();
  }
  double Joint(const std::string& name) {
    std::lock_guard<std::mutex> l(m);
    for (std::size_t i = 0; i < joints.name.size(); ++i) {
      if (joints.name[i] == name) return joints.position[i];
    }
    return -99.0;
  }
  // The first status from index `from` on that starts with one of `prefixes`, or "".
  std::string StatusFrom(std::size_t from, const std::vector<std::string>& prefixes) {
    std::lock_guard<std::mutex> l(m);
    for (std::size_t i = from; i < statuses.size(); ++i) {
      for (const auto& p : prefixes) {
        if (statuses[i].rfind(p, 0) == 0) return statuses[i];
      }
    }
    return "";
  }
  std::string AllStatuses() {
    std::lock_guard<std::mutex> l(m);
    std::string s;
    for (const auto& x : statuses) s += "  " + x + "\n";
    return s;
  }
};

const std::vector<std::string> kFinal = {
    "planned:", "no plan:", "bad goal:", "done:", "failed:", "planning failed:"};

// The live node and the simulator, started as a user would; stopped with SIGINT (Stop, or on
// destruction when the test stopped before Stop; killed when they do not exit).
struct LiveLoop {
  fs::path dir;
  pid_t sim = -1, live = -1;
  ChildGuard sim_guard{&sim}, live_guard{&live};
  bool stopped = false;

  LiveLoop(const std::string& name, bool execute) {
    dir = RosTestDir() / name;
    fs::create_directories(dir);
    sim = Spawn({PICKPLACE_BIN, "sim-node", "__name:=" + name + "_sim", "--stereo-rate", "5"},
                dir / "sim.log");
    std::vector<std::string> live_args = {PICKPLACE_BIN, "live", "__name:=" + name + "_live",
                                          "--scene", PICKPLACE_SCENE};
    if (execute) live_args.push_back("--execute");
    if (kSlowdown > 1) {
      live_args.push_back("--time-scale");
      live_args.push_back(std::to_string(kSlowdown));
    }
    live = Spawn(live_args, dir / "live.log");
  }
  // A test that stopped before Stop (a failed ASSERT): the nodes get SIGINT, so that they write
  // out their logs (block-buffered in the files), which are printed.
  ~LiveLoop() {
    if (stopped) return;
    InterruptAndWait(live, 30.0);
    InterruptAndWait(sim, 20.0);
    std::printf("the nodes' logs after the test stopped early:\n%s\n", Logs().c_str());
  }
  std::string Logs() const {
    return "live.log:\n" + ReadFile(dir / "live.log") + "\nsim.log:\n" + ReadFile(dir / "sim.log");
  }
  // SIGINT to both; expects both to exit with 0, without a sanitizer report, and to leave no
  // process behind.
  void Stop() {
    stopped = true;
    EXPECT_EQ(InterruptAndWait(live, 60.0), 0) << ReadFile(dir / "live.log");
    EXPECT_EQ(InterruptAndWait(sim, 20.0), 0) << ReadFile(dir / "sim.log");
    EXPECT_TRUE(WaitFor([&] { return GroupGone(live) && GroupGone(sim); }, 10.0))
        << "processes left behind";
    EXPECT_EQ(SanitizerReport(ReadFile(dir / "live.log")), "") << ReadFile(dir / "live.log");
    EXPECT_EQ(SanitizerReport(ReadFile(dir / "sim.log")), "") << ReadFile(dir / "sim.log");
  }
};

void Publish(ros::Publisher& pub, const std::string& text) {
  std_msgs::String msg;
  msg.data = text;
  pub.publish(msg);
}

// Displayed topics of an RViz config: (topic, display class), from every display, nested
// groups included.
void CollectDisplays(const YAML::Node& displays,
                     std::vector<std::pair<std::string, std::string>>* out) {
  for (const auto& d : displays) {
    const std::string cls = d["Class"] ? d["Class"].as<std::string>() : "";
    if (d["Displays"]) CollectDisplays(d["Displays"], out);
    for (const char* key : {"Topic", "Marker Topic"}) {
      if (d[key] && d[key].IsScalar()) out->emplace_back(d[key].as<std::string>(), cls);
    }
  }
}

// topic -> nodes, from the master's system state: [0] publishers, [1] subscribers.
std::map<std::string, std::set<std::string>> SystemState(int which) {
  XmlRpc::XmlRpcValue req, res, payload;
  req[0] = ros::this_node::getName();
  std::map<std::string, std::set<std::string>> out;
  if (!ros::master::execute("getSystemState", req, res, payload, true)) return out;
  XmlRpc::XmlRpcValue& list = payload[which];
  for (int i = 0; i < list.size(); ++i) {
    const std::string topic = list[i][0];
    for (int k = 0; k < list[i][1].size(); ++k) out[topic].insert(std::string(list[i][1][k]));
  }
  return out;
}

TEST(LivePlanning, PreviewPublishesThePlanTreeAndTheRVizTopicsExist) {
  ros::NodeHandle nh;
  Listener heard(nh);
  LiveLoop loop("preview", /*execute=*/false);
  auto goal_pub = nh.advertise<std_msgs::String>("/pickplace/goal", 5);
  ASSERT_TRUE(WaitFor([&] { return heard.Count(heard.worlds) >= 1; }, 120.0)) << loop.Logs();
  ASSERT_TRUE(WaitFor([&] { return goal_pub.getNumSubscribers() > 0; }, 10.0));

  // The RViz configuration: every displayed topic is published by the live node (or is one of
  // its sensor inputs, published by the robot) with the display's message type.
  {
    const YAML::Node rviz = YAML::LoadFile(PICKPLACE_RVIZ);
    std::vector<std::pair<std::string, std::string>> shown;
    CollectDisplays(rviz["Visualization Manager"]["Displays"], &shown);
    ASSERT_GE(shown.size(), 3u);
    const std::map<std::string, std::string> type_of = {
        {"rviz/PointCloud2", "sensor_msgs/PointCloud2"},
        {"rviz/LaserScan", "sensor_msgs/LaserScan"},
        {"rviz/MarkerArray", "visualization_msgs/MarkerArray"},
        {"rviz/Marker", "visualization_msgs/Marker"}};
    ros::master::V_TopicInfo topics;
    ASSERT_TRUE(ros::master::getTopics(topics));
    std::map<std::string, std::string> types;
    for (const auto& t : topics) types[t.name] = t.datatype;
    const auto publishers = SystemState(0);
    const auto subscribers = SystemState(1);
    const std::string node = "/preview_live";
    std::size_t own = 0;
    for (const auto& [topic, cls] : shown) {
      SCOPED_TRACE(topic + " (" + cls + ")");
      ASSERT_TRUE(type_of.count(cls)) << "a display class the test does not know";
      ASSERT_TRUE(types.count(topic)) << "nobody publishes it";
      EXPECT_EQ(types[topic], type_of.at(cls));
      const bool published = publishers.count(topic) && publishers.at(topic).count(node);
      const bool input = subscribers.count(topic) && subscribers.at(topic).count(node);
      EXPECT_TRUE(published || input) << "neither published nor subscribed by " << node;
      own += published;
    }
    // A cloud display's transformers find their fields in what is published.
    for (const auto& d : rviz["Visualization Manager"]["Displays"]) {
      if (!d["Class"] || d["Class"].as<std::string>() != "rviz/PointCloud2") continue;
      const std::string topic = d["Topic"].as<std::string>();
      SCOPED_TRACE(topic);
      const auto cloud =
          ros::topic::waitForMessage<sensor_msgs::PointCloud2>(topic, nh, ros::Duration(60.0));
      ASSERT_TRUE(cloud) << "nothing published";
      std::set<std::string> fields;
      for (const auto& f : cloud->fields) fields.insert(f.name);
      if (d["Position Transformer"].as<std::string>("") == "XYZ") {
        EXPECT_TRUE(fields.count("x") && fields.count("y") && fields.count("z"));
      }
      const std::string colour = d["Color Transformer"].as<std::string>("");
      if (colour == "RGB8") {
        EXPECT_TRUE(fields.count("rgb"));
      }
      if (colour == "Intensity") {
        EXPECT_TRUE(fields.count(d["Channel Name"].as<std::string>("intensity")));
      }
    }
    EXPECT_GE(own, 2u) << "the collision map and the objects";
  }

  // A goal that does not parse, and one naming a region the world does not have.
  std::size_t from = heard.Count(heard.statuses);
  Publish(goal_pub, "KIn(thing1 park_a)");
  ASSERT_TRUE(WaitFor([&] { return !heard.StatusFrom(from, kFinal).empty(); }, 60.0))
      << heard.AllStatuses() << loop.Logs();
  std::string status = heard.StatusFrom(from, kFinal);
  EXPECT_EQ(status.rfind("bad goal: ", 0), 0u) << status;
  EXPECT_NE(status.find("expected ','"), std::string::npos) << status;
  from = heard.Count(heard.statuses);
  Publish(goal_pub, "KIn(thing1, nowhere)");
  ASSERT_TRUE(WaitFor([&] { return !heard.StatusFrom(from, kFinal).empty(); }, 60.0))
      << heard.AllStatuses();
  status = heard.StatusFrom(from, kFinal);
  EXPECT_EQ(status.rfind("bad goal: ", 0), 0u) << status;
  EXPECT_NE(status.find("nowhere"), std::string::npos) << status;

  // A good goal is planned up to the first primitive that would move the robot, which is
  // published, not sent; a second goal meanwhile is refused.
  const double pan_before = heard.Joint("r_shoulder_pan_joint");
  const double head_before = heard.Joint("head_tilt_joint");
  ASSERT_NE(pan_before, -99.0);
  from = heard.Count(heard.statuses);
  const std::size_t trees = heard.Count(heard.trees);
  // Back to back: the second arrives while the first is being planned (its callback starts the
  // planning thread before the next callback runs).
  Publish(goal_pub, "KIn(thing1, park_a)");
  Publish(goal_pub, "KIn(thing0, park_b)");
  ASSERT_TRUE(WaitFor([&] { return !heard.StatusFrom(from, kFinal).empty(); }, 400.0 * kSlowdown))
      << heard.AllStatuses() << loop.Logs();
  status = heard.StatusFrom(from, kFinal);
  EXPECT_EQ(status.rfind("planned: 'KIn(thing1, park_a)': next primitive ", 0), 0u)
      << heard.AllStatuses() << loop.Logs();
  const std::string busy = heard.StatusFrom(from, {"busy:"});
  EXPECT_NE(busy.find("'KIn(thing0, park_b)' refused"), std::string::npos) << heard.AllStatuses();

  ASSERT_TRUE(WaitFor([&] { return heard.Count(heard.trees) > trees; }, 10.0));
  {
    std::lock_guard<std::mutex> l(heard.m);
    const std::string& dot = heard.trees.back();
    EXPECT_EQ(dot.rfind("digraph", 0), 0u) << dot.substr(0, 200);
    for (const char* op : {"Pick", "Place", "thing1", "park_a"}) {
      EXPECT_NE(dot.find(op), std::string::npos) << op << " not in the plan tree:\n" << dot;
    }
    // The previewed commands: r_* arm joints or the head, each with points.
    ASSERT_FALSE(heard.planned.empty());
    for (const auto& t : heard.planned) {
      ASSERT_FALSE(t.joint_names.empty());
      EXPECT_FALSE(t.points.empty());
      const std::string& j = t.joint_names.front();
      EXPECT_TRUE(j.rfind("r_", 0) == 0 || j.rfind("head_", 0) == 0) << j;
      for (const auto& p : t.points) EXPECT_EQ(p.positions.size(), t.joint_names.size());
    }
  }
  // Nothing moved.
  ros::Duration(0.5).sleep();
  EXPECT_DOUBLE_EQ(heard.Joint("r_shoulder_pan_joint"), pan_before);
  EXPECT_DOUBLE_EQ(heard.Joint("head_tilt_joint"), head_before);

  loop.Stop();
  EXPECT_NE(ReadFile(loop.dir / "sim.log").find("0 arm, 0 head and 0 gripper commands"),
            std::string::npos)
      << ReadFile(loop.dir / "sim.log");
}

// Centres (base_link) of the objects in a world JSON document.
std::vector<Eigen::Vector3d> ObjectCentres(const std::string& json) {
  std::vector<Eigen::Vector3d> out;
  const std::size_t objects = json.find("\"objects\"");
  if (objects == std::string::npos) return out;
  const std::string rest = json.substr(objects);
  const std::regex centre(
      "\"centre\": \\[\\s*([-0-9.e+]+),\\s*([-0-9.e+]+),\\s*([-0-9.e+]+)\\s*\\]");
  for (auto it = std::sregex_iterator(rest.begin(), rest.end(), centre);
       it != std::sregex_iterator(); ++it) {
    out.emplace_back(std::stod((*it)[1]), std::stod((*it)[2]), std::stod((*it)[3]));
  }
  return out;
}

// How many of the objects the live node's own perception publishes stand in the region (their
// centre over its footprint).
int ObjectsIn(const std::string& world_json, const worldmodel::Region& region) {
  int n = 0;
  for (const Eigen::Vector3d& c : ObjectCentres(world_json)) {
    const Eigen::Vector3d p = region.box.pose().inverse() * c;
    const Eigen::Vector3d& h = region.box.half_extents();
    n += std::abs(p.x()) <= h.x() && std::abs(p.y()) <= h.y();
  }
  return n;
}

TEST(LivePlanning, ExecutesAPickAndPlaceOnTheSimulator) {
  if (kSlowdown > 1) {
    // Measured under TSan on 2 cores: sim-node published /tilt_scan at 1.3-1.8 Hz (its loop
    // shares the cores with the re-simulation, the live node's perception and the planner),
    // so after the pick no fresh sweep came within 400 s; with the scans' tf wait scaled
    // (--time-scale, no scan dropped) still none within 1000 s after the grasp (17.6 min, 6
    // sweeps assembled from 1568 scans). SigintWhileExecutingStopsCleanly runs the executing
    // node (a pick sent to the controllers, SIGINT while it waits).
    GTEST_SKIP() << "a whole pick and place takes too long under ThreadSanitizer";
  }
  const auto regions = worldmodel::RegionsInBase(worldmodel::LoadScene(PICKPLACE_SCENE));
  const worldmodel::Region* park_a = nullptr;
  for (const auto& r : regions) {
    if (r.name == "park_a") park_a = &r;
  }
  ASSERT_NE(park_a, nullptr);
  ros::NodeHandle nh;
  Listener heard(nh);
  LiveLoop loop("execute", /*execute=*/true);
  auto goal_pub = nh.advertise<std_msgs::String>("/pickplace/goal", 5);
  ASSERT_TRUE(WaitFor([&] { return heard.Count(heard.worlds) >= 1; }, 120.0)) << loop.Logs();
  ASSERT_TRUE(WaitFor([&] { return goal_pub.getNumSubscribers() > 0; }, 10.0));
  const double pan_before = heard.Joint("r_shoulder_pan_joint");
  ASSERT_NE(pan_before, -99.0);
  {
    std::lock_guard<std::mutex> l(heard.m);
    ASSERT_FALSE(ObjectCentres(heard.worlds.back()).empty()) << heard.worlds.back();
    EXPECT_EQ(ObjectsIn(heard.worlds.back(), *park_a), 0) << "park_a is empty at the start";
  }

  const std::size_t from = heard.Count(heard.statuses);
  Publish(goal_pub, "KIn(thing1, park_a)");
  ASSERT_TRUE(WaitFor([&] { return !heard.StatusFrom(from, kFinal).empty(); }, 1200.0 * kSlowdown))
      << heard.AllStatuses() << loop.Logs();
  // The node's own world model, from the clouds after the place, has an object in park_a.
  const std::size_t worlds = heard.Count(heard.worlds);
  ASSERT_TRUE(WaitFor([&] { return heard.Count(heard.worlds) > worlds; }, 30.0));
  {
    std::lock_guard<std::mutex> l(heard.m);
    EXPECT_EQ(ObjectsIn(heard.worlds.back(), *park_a), 1) << heard.worlds.back();
  }
  const std::string status = heard.StatusFrom(from, kFinal);
  EXPECT_EQ(status.rfind("done: 'KIn(thing1, park_a)' holds in the perceived world", 0), 0u)
      << heard.AllStatuses() << loop.Logs();
  EXPECT_FALSE(heard.StatusFrom(from, {"executing Pick"}).empty()) << heard.AllStatuses();
  EXPECT_FALSE(heard.StatusFrom(from, {"executing Place"}).empty()) << heard.AllStatuses();
  // The simulated arm moved.
  EXPECT_GT(std::abs(heard.Joint("r_shoulder_pan_joint") - pan_before), 1e-3);
  {
    std::lock_guard<std::mutex> l(heard.m);
    ASSERT_FALSE(heard.trees.empty());
    EXPECT_NE(heard.trees.back().find("Place"), std::string::npos);
  }
  loop.Stop();
  // The simulator grasped and released an object (its log is complete once it exited), and
  // followed arm, head and gripper commands.
  const std::string sim_log = ReadFile(loop.dir / "sim.log");
  EXPECT_NE(sim_log.find("sim-node: grasped thing"), std::string::npos) << sim_log;
  EXPECT_NE(sim_log.find("sim-node: released thing"), std::string::npos) << sim_log;
  std::smatch counts;
  ASSERT_TRUE(std::regex_search(
      sim_log, counts,
      std::regex("followed ([0-9]+) arm, ([0-9]+) head and ([0-9]+) gripper commands")))
      << sim_log;
  EXPECT_GE(std::stoi(counts[1]), 2);
  EXPECT_GE(std::stoi(counts[2]), 1);
  EXPECT_GE(std::stoi(counts[3]), 2);
}

TEST(LivePlanning, SigintWhileExecutingStopsCleanly) {
  ros::NodeHandle nh;
  Listener heard(nh);
  LiveLoop loop("interrupt", /*execute=*/true);
  auto goal_pub = nh.advertise<std_msgs::String>("/pickplace/goal", 5);
  ASSERT_TRUE(WaitFor([&] { return heard.Count(heard.worlds) >= 1; }, 120.0)) << loop.Logs();
  ASSERT_TRUE(WaitFor([&] { return goal_pub.getNumSubscribers() > 0; }, 10.0));
  Publish(goal_pub, "KIn(thing1, park_a)");
  // In the middle of the pick: the node waits on the arm (a final status first: no plan).
  ASSERT_TRUE(WaitFor(
      [&] {
        return !heard.StatusFrom(0, {"executing Pick"}).empty() ||
               !heard.StatusFrom(0, kFinal).empty();
      },
      300.0 * kSlowdown))
      << heard.AllStatuses() << loop.Logs();
  ASSERT_FALSE(heard.StatusFrom(0, {"executing Pick"}).empty())
      << heard.AllStatuses() << loop.Logs();
  EXPECT_EQ(heard.StatusFrom(0, {"done:"}), "");
  loop.Stop();
  EXPECT_NE(ReadFile(loop.dir / "live.log").find("live:"), std::string::npos)
      << ReadFile(loop.dir / "live.log");
}

// With no /joint_states (here: no simulator at all) a goal waits a while for the arm's state,
// then fails naming the topic; the node goes on and exits cleanly.
TEST(LivePlanning, AGoalWithoutAnArmStateFailsNamingTheJointStatesTopic) {
  ros::NodeHandle nh;
  Listener heard(nh);
  const fs::path dir = RosTestDir() / "no_joints";
  fs::create_directories(dir);
  pid_t live = Spawn({PICKPLACE_BIN, "live", "__name:=no_joints_live", "--scene", PICKPLACE_SCENE},
                     dir / "live.log");
  ChildGuard guard{&live};
  auto goal_pub = nh.advertise<std_msgs::String>("/pickplace/goal", 5);
  ASSERT_TRUE(WaitFor([&] { return goal_pub.getNumSubscribers() > 0; }, 30.0 * kSlowdown))
      << ReadFile(dir / "live.log");
  Publish(goal_pub, "KIn(thing1, park_a)");
  ASSERT_TRUE(WaitFor([&] { return !heard.StatusFrom(0, kFinal).empty(); }, 60.0 * kSlowdown))
      << heard.AllStatuses() << ReadFile(dir / "live.log");
  const std::string status = heard.StatusFrom(0, kFinal);
  EXPECT_EQ(status.rfind("planning failed: 'KIn(thing1, park_a)': no arm state on /joint_states "
                         "within 5",
                         0),
            0u)
      << status;
  EXPECT_EQ(InterruptAndWait(live, 30.0), 0) << ReadFile(dir / "live.log");
  EXPECT_EQ(SanitizerReport(ReadFile(dir / "live.log")), "") << ReadFile(dir / "live.log");
}

}  // namespace
}  // namespace pickplace::drivers::ros1
