#include "drivers/ros/sim_node.h"

#include <algorithm>
#include <cmath>
#include <future>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>

#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>
#include <trajectory_msgs/JointTrajectory.h>

#include "drivers/ros/cloud_conversions.h"
#include "drivers/ros/pr2_tf.h"
#include "drivers/ros/ros_init.h"
#include "drivers/ros/sim_scans.h"
#include "drivers/sim/simulated_pr2.h"
#include "worldmodel/robot/pr2_model.h"

namespace pickplace::drivers::ros1 {
namespace {

// Joint limits the simulated controllers clamp to (pr2_description).
std::optional<std::pair<double, double>> LimitsOf(const std::string& joint) {
  if (joint == "head_pan_joint")
    return std::make_pair(-worldmodel::kHeadPanLimit, worldmodel::kHeadPanLimit);
  if (joint == "head_tilt_joint")
    return std::make_pair(worldmodel::kHeadTiltMin, worldmodel::kHeadTiltMax);
  for (const auto* arm : {&worldmodel::Pr2RightArmJoints(), &worldmodel::Pr2LeftArmJoints()}) {
    for (const auto& j : *arm) {
      if (joint == j.name && !j.continuous) return std::make_pair(j.lower, j.upper);
    }
  }
  return std::nullopt;
}

// A trajectory being followed: joint positions at the command's start, then its points.
struct ActiveTrajectory {
  std::vector<std::string> joints;
  std::vector<double> start_positions;
  std::vector<double> times_s;  // time_from_start of each point
  std::vector<std::vector<double>> positions;
  double start_s = 0.0;
};

class SimNode {
 public:
  SimNode(const worldmodel::Scene& scene, const SimNodeOptions& options)
      : scene_(scene), options_(options), pnh_("~") {
    robot_ = std::make_unique<sim::SimulatedPr2>(scene_, sim::SensorSimParams{}, options_.seed);
    joints_ = robot_->Joints();
    const sim::LaserParams& laser = robot_->params().laser;
    if (!options_.quiet)
      ROS_INFO("sim-node: simulating the laser sweep of scene '%s' ...", scene_.name.c_str());
    sweep_ = robot_->CaptureLaserSweep().cloud;
    lines_ = SweepToScanLines(sweep_, scene_.robot.torso_m, laser, 1.0);
    scan_period_s_ = laser.sweep_duration_s / std::max(1, laser.scans);

    stereo_pub_ = nh_.advertise<sensor_msgs::PointCloud2>(options_.topics.stereo, 2);
    if (options_.publish_scans) {
      scan_pub_ = nh_.advertise<sensor_msgs::LaserScan>(options_.topics.scan, 200);
    }
    if (!options_.laser_cloud_topic.empty()) {
      laser_cloud_pub_ = nh_.advertise<sensor_msgs::PointCloud2>(options_.laser_cloud_topic, 2);
    }
    joints_pub_ = nh_.advertise<sensor_msgs::JointState>(options_.topics.joint_states, 50);
    arm_sub_ = nh_.subscribe("/r_arm_controller/command", 5, &SimNode::OnArm, this);
    head_sub_ = nh_.subscribe("/head_traj_controller/command", 5, &SimNode::OnHead, this);
    static_tf_.sendTransform(Pr2StaticTransforms(::ros::Time::now()));
    StartCapture();
  }

  SimNodeStats Run() {
    ::ros::Rate rate(1.0 / scan_period_s_);
    const double t_begin = ::ros::Time::now().toSec();
    double next_stereo_s = t_begin;
    const std::size_t n = lines_.size();
    std::size_t tick = 0;
    ::ros::Time mid_a, mid_b;
    while (::ros::ok()) {
      ::ros::spinOnce();
      const ::ros::Time now = ::ros::Time::now();
      if (options_.duration_s > 0 && now.toSec() - t_begin >= options_.duration_s) break;
      const bool head_moving = FollowTrajectories(now.toSec());
      // Up and down: scans 0..n-1, then n-1..0.
      const std::size_t i = tick % (2 * n);
      const std::size_t s = i < n ? i : 2 * n - 1 - i;
      joints_ = WithJoint(std::move(joints_), kLaserTiltJoint, lines_[s].tilt);
      joints_pub_.publish(ToJointStateMsg(joints_, now));
      tf_.sendTransform(Pr2DynamicTransforms(joints_, now));
      if (scan_pub_) {
        sensor_msgs::LaserScan scan = lines_[s].scan;
        scan.header.stamp = now;
        scan_pub_.publish(scan);
        ++stats_.scans_published;
      }
      if (s == (n - 1) / 2) mid_a = now;
      if (s == n / 2) mid_b = now;
      if ((i == n - 1 || i == 2 * n - 1) && laser_cloud_pub_) {
        worldmodel::PointCloud c = sweep_;
        c.frame_id = kLaserFrame;
        c.stamp_s = 0.5 * (mid_a.toSec() + mid_b.toSec());
        laser_cloud_pub_.publish(ToPointCloud2(c));
        ++stats_.sweeps_published;
      } else if (i == n - 1 || i == 2 * n - 1) {
        ++stats_.sweeps_published;
      }
      CheckCapture(head_moving);
      if (now.toSec() >= next_stereo_s) {
        next_stereo_s += 1.0 / options_.stereo_rate_hz;
        if (next_stereo_s < now.toSec())
          next_stereo_s = now.toSec() + 1.0 / options_.stereo_rate_hz;
        if (stereo_ && !head_moving && !capture_.valid()) {
          worldmodel::PointCloud c = *stereo_;
          c.frame_id = kStereoFrame;
          c.stamp_s = now.toSec();
          stereo_pub_.publish(ToPointCloud2(c));
          ++stats_.stereo_published;
        }
      }
      ++tick;
      rate.sleep();
    }
    return stats_;
  }

 private:
  void OnArm(const trajectory_msgs::JointTrajectoryConstPtr& msg) {
    ++stats_.arm_commands;
    Accept(*msg, &arm_);
  }
  void OnHead(const trajectory_msgs::JointTrajectoryConstPtr& msg) {
    ++stats_.head_commands;
    Accept(*msg, &head_);
  }

  void Accept(const trajectory_msgs::JointTrajectory& msg, std::optional<ActiveTrajectory>* slot) {
    if (msg.points.empty()) {
      slot->reset();  // an empty trajectory stops the controller, as on the PR2
      return;
    }
    ActiveTrajectory t;
    t.joints = msg.joint_names;
    for (const auto& name : t.joints) t.start_positions.push_back(joints_.Find(name).value_or(0.0));
    for (const auto& p : msg.points) {
      if (p.positions.size() != t.joints.size()) {
        ROS_WARN("trajectory point with %zu positions for %zu joints ignored", p.positions.size(),
                 t.joints.size());
        return;
      }
      t.times_s.push_back(p.time_from_start.toSec());
      t.positions.push_back(p.positions);
    }
    t.start_s = msg.header.stamp.isZero() ? ::ros::Time::now().toSec() : msg.header.stamp.toSec();
    *slot = std::move(t);
  }

  // Moves the joints along the active trajectories; true while the head is moving.
  bool FollowTrajectories(double now_s) {
    bool head_moving = false;
    for (auto* slot : {&arm_, &head_}) {
      if (!*slot) continue;
      const ActiveTrajectory& t = **slot;
      const double tau = now_s - t.start_s;
      std::size_t k = 0;
      while (k < t.times_s.size() && t.times_s[k] < tau) ++k;
      const bool done = k == t.times_s.size();
      for (std::size_t j = 0; j < t.joints.size(); ++j) {
        double value;
        if (done) {
          value = t.positions.back()[j];
        } else {
          const double t0 = k == 0 ? 0.0 : t.times_s[k - 1];
          const double p0 = k == 0 ? t.start_positions[j] : t.positions[k - 1][j];
          const double span = t.times_s[k] - t0;
          const double s = span > 0 ? std::clamp((tau - t0) / span, 0.0, 1.0) : 1.0;
          value = p0 + s * (t.positions[k][j] - p0);
        }
        if (const auto lim = LimitsOf(t.joints[j]))
          value = std::clamp(value, lim->first, lim->second);
        joints_ = WithJoint(std::move(joints_), t.joints[j], value);
      }
      if (slot == &head_) head_moving = !done;
      if (done) slot->reset();
    }
    return head_moving;
  }

  // Starts simulating a stereo frame from the current head pose in the background.
  void StartCapture() {
    scene_.robot.head_pan = joints_.Find("head_pan_joint").value_or(scene_.robot.head_pan);
    scene_.robot.head_tilt = joints_.Find("head_tilt_joint").value_or(scene_.robot.head_tilt);
    captured_pan_ = scene_.robot.head_pan;
    captured_tilt_ = scene_.robot.head_tilt;
    const std::uint64_t seed = options_.seed + 7919 * ++stats_.stereo_captures;
    worldmodel::Scene scene = scene_;
    capture_ = std::async(std::launch::async, [scene, seed] {
      sim::SimulatedPr2 robot(scene, sim::SensorSimParams{}, seed);
      return robot.CaptureStereo().cloud;
    });
  }

  // Collects a finished capture; starts a new one when the head has settled somewhere else.
  void CheckCapture(bool head_moving) {
    if (capture_.valid()) {
      if (capture_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return;
      stereo_ = capture_.get();
    }
    if (head_moving) return;
    const double pan = joints_.Find("head_pan_joint").value_or(captured_pan_);
    const double tilt = joints_.Find("head_tilt_joint").value_or(captured_tilt_);
    if (std::abs(pan - captured_pan_) > 1e-6 || std::abs(tilt - captured_tilt_) > 1e-6) {
      stereo_.reset();
      StartCapture();
    }
  }

  worldmodel::Scene scene_;
  SimNodeOptions options_;
  ::ros::NodeHandle nh_, pnh_;
  std::unique_ptr<sim::SimulatedPr2> robot_;
  pipeline::JointState joints_;
  worldmodel::PointCloud sweep_;
  std::vector<ScanLine> lines_;
  double scan_period_s_ = 0.01;
  std::optional<worldmodel::PointCloud> stereo_;
  std::future<worldmodel::PointCloud> capture_;
  double captured_pan_ = 0.0, captured_tilt_ = 0.0;
  std::optional<ActiveTrajectory> arm_, head_;
  ::ros::Publisher stereo_pub_, scan_pub_, laser_cloud_pub_, joints_pub_;
  ::ros::Subscriber arm_sub_, head_sub_;
  tf2_ros::TransformBroadcaster tf_;
  tf2_ros::StaticTransformBroadcaster static_tf_;
  SimNodeStats stats_;
};

}  // namespace

SimNodeStats RunSimNode(const worldmodel::Scene& scene, const SimNodeOptions& options) {
  if (!(options.stereo_rate_hz > 0)) throw std::invalid_argument("stereo rate must be positive");
  if (!WaitForMaster(3.0)) {
    throw std::runtime_error("no ROS master at " + ::ros::master::getURI() +
                             " (start roscore, or set ROS_MASTER_URI)");
  }
  SimNodeStats stats;
  {
    SimNode node(scene, options);
    stats = node.Run();
  }
  ::ros::shutdown();
  return stats;
}

}  // namespace pickplace::drivers::ros1
