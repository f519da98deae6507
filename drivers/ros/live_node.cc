#include "drivers/ros/live_node.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <vector>

#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include "drivers/ros/cloud_conversions.h"
#include "drivers/ros/laser_assembly.h"
#include "drivers/ros/markers.h"
#include "drivers/ros/pr2_tf.h"
#include "drivers/ros/ros_init.h"

namespace pickplace::drivers::ros1 {
namespace {

using Clock = std::chrono::steady_clock;

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// The node's state; callbacks run on the spinner thread, updates on the caller's.
class LiveNode {
 public:
  LiveNode(LiveNodeOptions options, const LiveNodeHooks& hooks)
      : options_(std::move(options)),
        hooks_(hooks),
        pnh_("~"),
        tf_(::ros::Duration(30.0)),
        listener_(tf_, nh_),
        assembler_(tf_),
        perception_(std::make_unique<pipeline::Perception>(options_.perception)) {
    pnh_.param("dump_dir", options_.dump_dir, options_.dump_dir);
    pnh_.param("laser_cloud_topic", options_.laser_cloud_topic, options_.laser_cloud_topic);
    pnh_.param("tf_wait", options_.tf_wait_s, options_.tf_wait_s);

    map_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("/pickplace/collision_map", 2);
    objects_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("/pickplace/objects", 2, true);
    world_pub_ = nh_.advertise<std_msgs::String>("/pickplace/world", 2, true);
    plan_pub_ = nh_.advertise<std_msgs::String>("/pickplace/plan", 2, true);
    plan_status_pub_ = nh_.advertise<std_msgs::String>("/pickplace/plan_status", 2, true);

    stereo_sub_ = nh_.subscribe(options_.stereo_topic, 2, &LiveNode::OnStereo, this,
                                ::ros::TransportHints().tcpNoDelay());
    if (!options_.scan_topic.empty()) {
      scan_sub_ = nh_.subscribe(options_.scan_topic, 200, &LiveNode::OnScan, this,
                                ::ros::TransportHints().tcpNoDelay());
    }
    if (!options_.laser_cloud_topic.empty()) {
      laser_cloud_sub_ = nh_.subscribe(options_.laser_cloud_topic, 2, &LiveNode::OnLaserCloud, this,
                                       ::ros::TransportHints().tcpNoDelay());
    }
    joints_sub_ = nh_.subscribe(options_.joint_states_topic, 50, &LiveNode::OnJoints, this);
    goal_sub_ = nh_.subscribe("/pickplace/goal", 5, &LiveNode::OnGoal, this);
    dump_srv_ = pnh_.advertiseService("dump_collision_map", &LiveNode::OnDump, this);
    reset_srv_ = pnh_.advertiseService("reset", &LiveNode::OnReset, this);
  }

  LiveNodeStats Run() {
    ::ros::AsyncSpinner spinner(1);
    spinner.start();
    if (!options_.quiet) {
      ROS_INFO("%s: listening to %s, %s%s; publishing /pickplace/{collision_map,objects,world}",
               NodeName().c_str(), stereo_sub_.getTopic().c_str(),
               scan_sub_ ? scan_sub_.getTopic().c_str() : "(no scans)",
               laser_cloud_sub_ ? (", " + laser_cloud_sub_.getTopic()).c_str() : "");
    }
    while (::ros::ok()) {
      std::optional<Pending> job;
      {
        std::unique_lock<std::mutex> lock(slot_mutex_);
        slot_cv_.wait_for(lock, std::chrono::milliseconds(100),
                          [this] { return slot_.has_value(); });
        if (!slot_) continue;
        job = std::move(slot_);
        slot_.reset();
      }
      Process(*job);
      if (options_.max_updates > 0 && stats_.updates >= options_.max_updates) break;
    }
    spinner.stop();
    stats_.median_latency_ms = Percentile(latencies_ms_, 0.5);
    stats_.p90_latency_ms = Percentile(latencies_ms_, 0.9);
    stats_.median_update_ms = Percentile(update_ms_, 0.5);
    stats_.median_age_ms = Percentile(ages_ms_, 0.5);
    {
      std::lock_guard<std::mutex> lock(laser_mutex_);
      stats_.sweeps = sweeps_;
    }
    return stats_;
  }

 private:
  struct Pending {
    sensor_msgs::PointCloud2ConstPtr msg;
    Clock::time_point arrival;
  };

  void OnStereo(const sensor_msgs::PointCloud2ConstPtr& msg) {
    const auto now = Clock::now();
    std::lock_guard<std::mutex> lock(slot_mutex_);
    ++stats_.stereo_received;
    if (slot_) ++stats_.stereo_dropped;
    slot_ = Pending{msg, now};
    slot_cv_.notify_one();
  }

  void OnScan(const sensor_msgs::LaserScanConstPtr& msg) {
    std::lock_guard<std::mutex> lock(laser_mutex_);
    assembler_.AddScan(*msg);
    for (auto& sweep : assembler_.Process()) {
      latest_sweep_ = std::move(sweep.cloud);
      ++sweeps_;
    }
  }

  void OnLaserCloud(const sensor_msgs::PointCloud2ConstPtr& msg) {
    worldmodel::PointCloud cloud;
    try {
      cloud = FromPointCloud2(*msg);
      const auto t = tf_.lookupTransform(kBaseFrame, cloud.frame_id, msg->header.stamp,
                                         ::ros::Duration(options_.tf_wait_s));
      cloud.X_base_sensor = FromTransformMsg(t.transform);
    } catch (const std::exception& e) {
      ROS_WARN_THROTTLE(5.0, "laser cloud skipped: %s", e.what());
      return;
    }
    std::lock_guard<std::mutex> lock(laser_mutex_);
    latest_sweep_ = std::move(cloud);
    ++sweeps_;
  }

  void OnJoints(const sensor_msgs::JointStateConstPtr& msg) {
    std::lock_guard<std::mutex> lock(joints_mutex_);
    // The PR2 publishes one message for all joints; keep every joint's newest value anyway.
    for (std::size_t i = 0; i < msg->name.size() && i < msg->position.size(); ++i) {
      joints_ = WithJoint(std::move(joints_), msg->name[i], msg->position[i]);
    }
  }

  void OnGoal(const std_msgs::StringConstPtr& goal) {
    std_msgs::String status;
    if (!hooks_.plan_goal) {
      status.data = "planning not available: no planner is wired into pickplace live yet (goal '" +
                    goal->data + "' ignored)";
      plan_status_pub_.publish(status);
      ROS_WARN("%s", status.data.c_str());
      return;
    }
    std::lock_guard<std::mutex> lock(state_mutex_);
    if (!last_) {
      status.data = "no world model yet: goal '" + goal->data + "' not planned";
      plan_status_pub_.publish(status);
      return;
    }
    std_msgs::String plan;
    try {
      plan.data = hooks_.plan_goal(goal->data, *last_);
      plan_pub_.publish(plan);
      status.data = "planned '" + goal->data + "'";
    } catch (const std::exception& e) {
      status.data = "planning '" + goal->data + "' failed: " + e.what();
    }
    plan_status_pub_.publish(status);
  }

  bool OnDump(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    std::lock_guard<std::mutex> lock(state_mutex_);
    if (!last_) {
      res.success = false;
      res.message = "no collision map yet (no stereo cloud processed)";
      return true;
    }
    try {
      std::filesystem::create_directories(options_.dump_dir);
      hooks_.dump(*last_, last_stereo_, options_.dump_dir);
      res.success = true;
      res.message = (std::filesystem::path(options_.dump_dir) / "collision_map.pcd").string();
    } catch (const std::exception& e) {
      res.success = false;
      res.message = e.what();
    }
    return true;
  }

  bool OnReset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    {
      std::lock_guard<std::mutex> lock(state_mutex_);
      perception_ = std::make_unique<pipeline::Perception>(options_.perception);
      last_.reset();
      last_stereo_ = {};
    }
    {
      std::lock_guard<std::mutex> lock(laser_mutex_);
      assembler_.Reset();
      latest_sweep_.reset();
    }
    res.success = true;
    res.message = "world model, collision map and laser sweep cleared";
    return true;
  }

  void Process(const Pending& job) {
    pipeline::SensorFrame frame;
    try {
      frame.stereo = FromPointCloud2(*job.msg);
      const auto t = tf_.lookupTransform(kBaseFrame, frame.stereo.frame_id, job.msg->header.stamp,
                                         ::ros::Duration(options_.tf_wait_s));
      frame.stereo.X_base_sensor = FromTransformMsg(t.transform);
    } catch (const std::exception& e) {
      ++stats_.tf_failures;
      ROS_WARN_THROTTLE(5.0, "stereo cloud skipped: %s", e.what());
      return;
    }
    frame.stamp_s = job.msg->header.stamp.toSec();
    {
      std::lock_guard<std::mutex> lock(laser_mutex_);
      if (latest_sweep_) frame.laser = std::move(*latest_sweep_);
      latest_sweep_.reset();
    }
    {
      std::lock_guard<std::mutex> lock(joints_mutex_);
      frame.joints = joints_;
    }
    std::lock_guard<std::mutex> lock(state_mutex_);
    const auto t0 = Clock::now();
    pipeline::PerceptionResult r;
    try {
      r = perception_->Update(frame);
    } catch (const std::exception& e) {
      ROS_WARN_THROTTLE(5.0, "stereo cloud rejected: %s", e.what());
      return;
    }
    const auto t1 = Clock::now();
    map_pub_.publish(CollisionMapToPointCloud2(r.world.collision_map, job.msg->header.stamp));
    const auto t2 = Clock::now();
    objects_pub_.publish(WorldMarkers(r.world, job.msg->header.stamp));
    std_msgs::String json;
    json.data = hooks_.world_json(r);
    world_pub_.publish(json);
    latencies_ms_.push_back(std::chrono::duration<double, std::milli>(t2 - job.arrival).count());
    ages_ms_.push_back(1e3 * (::ros::Time::now() - job.msg->header.stamp).toSec());
    update_ms_.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    ++stats_.updates;
    last_ = std::move(r);
    last_stereo_ = std::move(frame.stereo);
  }

  LiveNodeOptions options_;
  const LiveNodeHooks& hooks_;
  ::ros::NodeHandle nh_;
  ::ros::NodeHandle pnh_;
  tf2_ros::Buffer tf_;
  tf2_ros::TransformListener listener_;
  ::ros::Publisher map_pub_, objects_pub_, world_pub_, plan_pub_, plan_status_pub_;
  ::ros::Subscriber stereo_sub_, scan_sub_, laser_cloud_sub_, joints_sub_, goal_sub_;
  ::ros::ServiceServer dump_srv_, reset_srv_;

  std::mutex slot_mutex_;
  std::condition_variable slot_cv_;
  std::optional<Pending> slot_;

  std::mutex laser_mutex_;
  SweepAssembler assembler_;
  std::optional<worldmodel::PointCloud> latest_sweep_;
  std::size_t sweeps_ = 0;

  std::mutex joints_mutex_;
  pipeline::JointState joints_;

  std::mutex state_mutex_;
  std::unique_ptr<pipeline::Perception> perception_;
  std::optional<pipeline::PerceptionResult> last_;
  worldmodel::PointCloud last_stereo_;

  LiveNodeStats stats_;
  std::vector<double> latencies_ms_;
  std::vector<double> update_ms_;
  std::vector<double> ages_ms_;
};

}  // namespace

LiveNodeStats RunLiveNode(const LiveNodeOptions& options, const LiveNodeHooks& hooks) {
  if (!hooks.world_json || !hooks.dump) {
    throw std::invalid_argument("live node: the world_json and dump hooks are required");
  }
  if (!WaitForMaster(3.0)) {
    throw std::runtime_error("no ROS master at " + ::ros::master::getURI() +
                             " (start roscore, or set ROS_MASTER_URI)");
  }
  LiveNodeStats stats;
  {
    LiveNode node(options, hooks);
    stats = node.Run();
  }
  ::ros::shutdown();
  return stats;
}

}  // namespace pickplace::drivers::ros1
