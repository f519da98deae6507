#include "drivers/ros/live_node.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <trajectory_msgs/JointTrajectory.h>
#include <visualization_msgs/MarkerArray.h>

#include "drivers/ros/cloud_conversions.h"
#include "drivers/ros/laser_assembly.h"
#include "drivers/ros/markers.h"
#include "drivers/ros/pr2_tf.h"
#include "drivers/ros/ros_init.h"
#include "worldmodel/robot/pr2_arm.h"
#include "worldmodel/robot/pr2_model.h"

namespace pickplace::drivers::ros1 {
namespace {

using Clock = std::chrono::steady_clock;

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

constexpr char kArmCommandTopic[] = "/r_arm_controller/command";
constexpr char kHeadCommandTopic[] = "/head_traj_controller/command";
constexpr char kGripperCommandTopic[] = "/r_gripper_controller/command";
constexpr char kGripperJoint[] = "r_gripper_joint";
// Arm paths are timed at this fraction of the joints' velocity limits (as the simulator runs).
constexpr double kVelocityFraction = 0.5;
constexpr double kHeadSpeedRadS = 1.0;
constexpr double kGripperTimeS = 0.5;
// A command's end is reached when every joint is this close to its target (rad, m).
constexpr double kReachedTolerance = 2e-3;
// Sensor data newer than a command's end: later than this after joint_states showed the end.
constexpr double kSettleS = 0.05;
// How long a goal waits for a /joint_states message with every right-arm joint before it fails
// (the topic's connection may come up after the sensors' ones).
constexpr double kArmJointsWaitS = 5.0;

double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// One JointTrajectory point per waypoint after the first (where the joints are), timed at the
// velocity fraction; `duration_s` is the whole trajectory's.
trajectory_msgs::JointTrajectory ArmTrajectory(const std::vector<worldmodel::ArmJoints>& path,
                                               const worldmodel::ArmJoints& from,
                                               double* duration_s) {
  const auto& joints = worldmodel::Pr2RightArmJoints();
  trajectory_msgs::JointTrajectory t;
  for (const auto& j : joints) t.joint_names.push_back(j.name);
  double time = 0.0;
  worldmodel::ArmJoints prev = from;
  for (const auto& q : path) {
    double dt = 0.0;
    for (int j = 0; j < 7; ++j) {
      dt = std::max(dt, std::abs(q[j] - prev[j]) / (kVelocityFraction * joints[j].max_velocity));
    }
    if (dt < 1e-9 && &q == &path.front()) continue;  // the start, where the arm is
    time += std::max(dt, 0.02);
    trajectory_msgs::JointTrajectoryPoint p;
    p.positions.assign(q.begin(), q.end());
    p.time_from_start = ::ros::Duration(time);
    t.points.push_back(p);
    prev = q;
  }
  *duration_s = time;
  return t;
}

trajectory_msgs::JointTrajectory SingleJointsTrajectory(const std::vector<std::string>& names,
                                                        const std::vector<double>& positions,
                                                        double duration_s) {
  trajectory_msgs::JointTrajectory t;
  t.joint_names = names;
  t.points.resize(1);
  t.points[0].positions = positions;
  t.points[0].time_from_start = ::ros::Duration(duration_s);
  return t;
}

SweepAssemblerParams ScanAssemblerParams(const LiveNodeOptions& options) {
  SweepAssemblerParams params;
  params.tf_timeout_s = options.scan_tf_timeout_s;
  return params;
}

// The node's state; callbacks run on the spinner thread, updates on the caller's, planning on
// the planning thread (through the LiveRobot interface).
class LiveNode : public LiveRobot {
 public:
  LiveNode(LiveNodeOptions options, const LiveNodeHooks& hooks)
      : options_(std::move(options)),
        hooks_(hooks),
        pnh_("~"),
        tf_(::ros::Duration(30.0)),
        listener_(tf_, nh_),
        assembler_(tf_, ScanAssemblerParams(options_)),
        perception_(std::make_unique<pipeline::Perception>(options_.perception)),
        tracker_(options_.tracker) {
    pnh_.param("dump_dir", options_.dump_dir, options_.dump_dir);
    pnh_.param("laser_cloud_topic", options_.laser_cloud_topic, options_.laser_cloud_topic);
    pnh_.param("tf_wait", options_.tf_wait_s, options_.tf_wait_s);

    map_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("/pickplace/collision_map", 2);
    objects_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("/pickplace/objects", 2, true);
    world_pub_ = nh_.advertise<std_msgs::String>("/pickplace/world", 2, true);
    plan_pub_ = nh_.advertise<std_msgs::String>("/pickplace/plan_tree", 2, true);
    plan_status_pub_ = nh_.advertise<std_msgs::String>("/pickplace/plan_status", 10, true);
    planned_pub_ =
        nh_.advertise<trajectory_msgs::JointTrajectory>("/pickplace/planned_trajectory", 20, true);
    if (options_.execute) {
      arm_cmd_pub_ = nh_.advertise<trajectory_msgs::JointTrajectory>(kArmCommandTopic, 5);
      head_cmd_pub_ = nh_.advertise<trajectory_msgs::JointTrajectory>(kHeadCommandTopic, 5);
      gripper_cmd_pub_ = nh_.advertise<trajectory_msgs::JointTrajectory>(kGripperCommandTopic, 5);
    }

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

  ~LiveNode() override { StopPlanning(); }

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
    StopPlanning();
    spinner.stop();
    stats_.median_latency_ms = Percentile(latencies_ms_, 0.5);
    stats_.p90_latency_ms = Percentile(latencies_ms_, 0.9);
    stats_.median_update_ms = Percentile(update_ms_, 0.5);
    stats_.median_age_ms = Percentile(ages_ms_, 0.5);
    stats_.median_queue_ms = Percentile(queue_ms_, 0.5);
    stats_.median_convert_ms = Percentile(convert_ms_, 0.5);
    stats_.median_tf_ms = Percentile(tf_ms_, 0.5);
    stats_.median_publish_ms = Percentile(publish_ms_, 0.5);
    stats_.median_after_ms = Percentile(after_ms_, 0.5);
    {
      std::lock_guard<std::mutex> lock(laser_mutex_);
      stats_.sweeps = sweeps_;
      stats_.scans_used = assembler_.scans_used();
      stats_.scans_dropped = assembler_.scans_dropped();
    }
    return stats_;
  }

 private:
  // LiveRobot: sensing from the node's subscriptions, commands to the controllers.
  bool executes() const override { return options_.execute; }

  pipeline::SensorFrame Scan() override { return Fresh(true); }
  pipeline::SensorFrame Sense() override { return Fresh(false); }

  pipeline::JointState Joints() const override {
    std::lock_guard<std::mutex> lock(joints_mutex_);
    return joints_;
  }

  pipeline::SensorFrame LookAt(const Eigen::Vector3d& p_base) override {
    if (!options_.execute) throw std::logic_error("LookAt: the node runs without --execute");
    double duration = 0.0;
    const auto t = HeadCommand(p_base, &duration);
    Send(head_cmd_pub_, t, duration);
    return Fresh(false);
  }

  void PreviewLookAt(const Eigen::Vector3d& p_base) override {
    double duration = 0.0;
    auto t = HeadCommand(p_base, &duration);
    t.header.stamp = ::ros::Time::now();
    planned_pub_.publish(t);
  }

  drivers::ArmResult RunArm(const std::vector<drivers::ArmStep>& steps) override {
    if (!options_.execute) throw std::logic_error("RunArm: the node runs without --execute");
    drivers::ArmResult result;
    const worldmodel::ArmJoints now = drivers::RightArmFromJoints(Joints());
    for (const auto& step : steps) {
      if (step.kind != drivers::ArmStep::Kind::kPath || step.path.empty()) continue;
      double gap = 0.0;
      for (int j = 0; j < 7; ++j) gap = std::max(gap, std::abs(step.path.front()[j] - now[j]));
      if (gap > 0.01) {
        result.status = drivers::ArmStatus::kRejected;
        result.message =
            step.name + " starts " + std::to_string(gap) + " rad from where the arm is";
        result.holding = holding_;
        result.gripper_opening_m = drivers::JointOr(Joints(), kGripperJoint, 0.0);
        result.frame = Fresh(false);
        return result;
      }
      break;
    }
    std::vector<std::string> notes;
    for (const auto& step : steps) {
      if (step.kind == drivers::ArmStep::Kind::kPath) {
        double duration = 0.0;
        const auto t = ArmTrajectory(step.path, drivers::RightArmFromJoints(Joints()), &duration);
        if (t.points.empty()) continue;
        Send(arm_cmd_pub_, t, duration);
        result.duration_s += duration;
        continue;
      }
      const bool open = step.kind == drivers::ArmStep::Kind::kOpenGripper;
      Send(gripper_cmd_pub_, GripperCommand(open), kGripperTimeS, /*check_reached=*/open);
      result.duration_s += kGripperTimeS;
      const double opening = drivers::JointOr(Joints(), kGripperJoint, 0.0);
      if (open) {
        if (holding_) notes.push_back("released");
        holding_ = false;
      } else if (opening > 1e-3) {
        holding_ = true;
        notes.push_back("grasped (" + std::to_string(opening) + " m across)");
      } else {
        holding_ = false;
        notes.push_back("the gripper closed on nothing");
        if (result.status == drivers::ArmStatus::kDone) {
          result.status = drivers::ArmStatus::kGraspFailed;
        }
      }
    }
    for (const auto& n : notes) result.message += (result.message.empty() ? "" : "; ") + n;
    result.holding = holding_;
    result.gripper_opening_m = drivers::JointOr(Joints(), kGripperJoint, 0.0);
    result.frame = Fresh(true);
    return result;
  }

  void PreviewArm(const std::vector<drivers::ArmStep>& steps) override {
    worldmodel::ArmJoints from = drivers::RightArmFromJoints(Joints());
    for (const auto& step : steps) {
      trajectory_msgs::JointTrajectory t;
      if (step.kind == drivers::ArmStep::Kind::kPath) {
        double duration = 0.0;
        t = ArmTrajectory(step.path, from, &duration);
        if (!step.path.empty()) from = step.path.back();
      } else {
        t = GripperCommand(step.kind == drivers::ArmStep::Kind::kOpenGripper);
      }
      t.header.stamp = ::ros::Time::now();
      t.header.frame_id = step.name;  // which step of the primitive (no frame in a trajectory)
      planned_pub_.publish(t);
    }
  }

 private:
  struct Pending {
    sensor_msgs::PointCloud2ConstPtr msg;
    Clock::time_point arrival;
  };

  trajectory_msgs::JointTrajectory HeadCommand(const Eigen::Vector3d& p_base, double* duration) {
    if (!p_base.allFinite()) throw std::invalid_argument("LookAt: non-finite point");
    const pipeline::JointState j = Joints();
    const auto [pan0, tilt0] =
        worldmodel::HeadAnglesToLookAt(drivers::JointOr(j, "torso_lift_joint", 0.0), p_base);
    const double pan = std::clamp(pan0, -worldmodel::kHeadPanLimit, worldmodel::kHeadPanLimit);
    const double tilt = std::clamp(tilt0, worldmodel::kHeadTiltMin, worldmodel::kHeadTiltMax);
    const double d = std::max(std::abs(pan - drivers::JointOr(j, "head_pan_joint", pan)),
                              std::abs(tilt - drivers::JointOr(j, "head_tilt_joint", tilt)));
    *duration = std::max(0.2, d / kHeadSpeedRadS);
    return SingleJointsTrajectory({"head_pan_joint", "head_tilt_joint"}, {pan, tilt}, *duration);
  }

  static trajectory_msgs::JointTrajectory GripperCommand(bool open) {
    return SingleJointsTrajectory({kGripperJoint}, {open ? worldmodel::kGripperMaxOpening : 0.0},
                                  kGripperTimeS);
  }

  // Sends a command stamped now and waits until /joint_states shows its end: a joint state
  // stamped after the command's duration, with every joint at its last point (unless
  // !check_reached: a closing gripper stops where it meets something). Then sensor data must be
  // newer than that.
  void Send(::ros::Publisher& pub, trajectory_msgs::JointTrajectory t, double duration_s,
            bool check_reached = true) {
    const auto t0 = Clock::now();
    while (pub.getNumSubscribers() == 0) {
      if (!::ros::ok() || stopping()) throw std::runtime_error("ROS shut down");
      if (SecondsSince(t0) > options_.command_timeout_s) {
        throw std::runtime_error("no controller subscribes to " + pub.getTopic());
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    const ::ros::Time start = ::ros::Time::now();
    t.header.stamp = start;
    pub.publish(t);
    const double end_s = start.toSec() + duration_s;
    const std::vector<double>& target = t.points.back().positions;
    const double timeout_s = duration_s + options_.command_timeout_s;
    std::unique_lock<std::mutex> lock(joints_mutex_);
    while (true) {
      bool reached = joints_stamp_s_ >= end_s;
      for (std::size_t i = 0; reached && check_reached && i < t.joint_names.size(); ++i) {
        const auto q = joints_.Find(t.joint_names[i]);
        reached = q && std::abs(*q - target[i]) <= kReachedTolerance;
      }
      if (reached) break;
      if (!::ros::ok() || stopping()) throw std::runtime_error("ROS shut down");
      if (SecondsSince(t0) > timeout_s) {
        throw std::runtime_error(pub.getTopic() +
                                 ": the joints did not reach the command's end "
                                 "within " +
                                 std::to_string(timeout_s) + " s");
      }
      joints_cv_.wait_for(lock, std::chrono::milliseconds(50));
    }
    lock.unlock();
    std::lock_guard<std::mutex> sense(sense_mutex_);
    since_s_ = ::ros::Time::now().toSec() + kSettleS;
  }

  // Makes the robot's waits throw and waits for the planning thread to end (an HPN search in
  // progress runs to its end first).
  void StopPlanning() {
    {
      std::lock_guard<std::mutex> lock(sense_mutex_);
      stopping_ = true;
    }
    sense_cv_.notify_all();
    joints_cv_.notify_all();
    // The thread is taken under plan_mutex_: the spinner thread may still be in OnGoal, which
    // refuses goals from now on.
    std::thread running;
    {
      std::lock_guard<std::mutex> lock(plan_mutex_);
      plan_closed_ = true;
      if (planning_ && !options_.quiet) {
        ROS_INFO("waiting for the planning of '%s' to stop", plan_goal_.c_str());
      }
      running = std::move(plan_thread_);
    }
    if (running.joinable()) running.join();
  }

  bool stopping() {
    std::lock_guard<std::mutex> lock(sense_mutex_);
    return stopping_;
  }

  // The newest stereo cloud (and sweep) that arrived after the last command's end.
  pipeline::SensorFrame Fresh(bool laser) {
    pipeline::SensorFrame frame;
    const auto t0 = Clock::now();
    std::unique_lock<std::mutex> lock(sense_mutex_);
    const auto ready = [&] {
      return robot_stereo_ && robot_stereo_stamp_s_ > since_s_ &&
             (!laser || (robot_sweep_ && robot_sweep_start_s_ > since_s_));
    };
    while (!ready()) {
      if (!::ros::ok() || stopping_) throw std::runtime_error("ROS shut down");
      if (SecondsSince(t0) > options_.sensor_timeout_s) {
        throw std::runtime_error(std::string("no fresh ") + (laser ? "laser sweep and " : "") +
                                 "stereo cloud within " +
                                 std::to_string(options_.sensor_timeout_s) + " s");
      }
      sense_cv_.wait_for(lock, std::chrono::milliseconds(100));
    }
    frame.stereo = *robot_stereo_;
    frame.stamp_s = robot_stereo_stamp_s_;
    if (laser) frame.laser = *robot_sweep_;
    lock.unlock();
    frame.joints = Joints();
    return frame;
  }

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
      auto shared = std::make_shared<const worldmodel::PointCloud>(std::move(sweep.cloud));
      latest_sweep_ = *shared;
      ++sweeps_;
      std::lock_guard<std::mutex> sense(sense_mutex_);
      robot_sweep_ = std::move(shared);
      robot_sweep_start_s_ = sweep.start_s;
      sense_cv_.notify_all();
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
    {
      std::lock_guard<std::mutex> sense(sense_mutex_);
      robot_sweep_ = std::make_shared<const worldmodel::PointCloud>(cloud);
      robot_sweep_start_s_ = msg->header.stamp.toSec();  // no start time: the sweep's own stamp
      sense_cv_.notify_all();
    }
    std::lock_guard<std::mutex> lock(laser_mutex_);
    latest_sweep_ = std::move(cloud);
    ++sweeps_;
  }

  void OnJoints(const sensor_msgs::JointStateConstPtr& msg) {
    {
      std::lock_guard<std::mutex> lock(joints_mutex_);
      // The PR2 publishes one message for all joints; keep every joint's newest value anyway.
      for (std::size_t i = 0; i < msg->name.size() && i < msg->position.size(); ++i) {
        joints_ = WithJoint(std::move(joints_), msg->name[i], msg->position[i]);
      }
      joints_stamp_s_ = std::max(joints_stamp_s_, msg->header.stamp.toSec());
    }
    joints_cv_.notify_all();
  }

  void PublishStatus(const std::string& text) {
    std_msgs::String status;
    status.data = text;
    plan_status_pub_.publish(status);
    if (!options_.quiet) ROS_INFO("plan status: %s", text.c_str());
  }

  // The sensor's pose in base_link at `stamp` from tf. A stereo cloud usually arrives before the
  // transform for its stamp (the head's joint states come at the scan rate); tf2_ros's own wait
  // polls every 10 ms, so poll every millisecond here, up to ~tf_wait.
  Eigen::Isometry3d LookupSensorPose(const std::string& frame, const ::ros::Time& stamp) {
    const auto t0 = Clock::now();
    while (!tf_.canTransform(kBaseFrame, frame, stamp) && SecondsSince(t0) < options_.tf_wait_s &&
           ::ros::ok()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return FromTransformMsg(tf_.lookupTransform(kBaseFrame, frame, stamp).transform);
  }

  // A goal is planned on the planning thread, one at a time; the callback only starts it.
  void OnGoal(const std_msgs::StringConstPtr& goal) {
    if (!hooks_.plan_goal) {
      PublishStatus("planning not available: no planner is wired into this node (goal '" +
                    goal->data + "' ignored)");
      return;
    }
    std::lock_guard<std::mutex> lock(plan_mutex_);
    if (plan_closed_) {
      PublishStatus("shutting down: goal '" + goal->data + "' refused");
      return;
    }
    if (planning_) {
      PublishStatus("busy: still working on '" + plan_goal_ + "'; goal '" + goal->data +
                    "' refused");
      return;
    }
    if (plan_thread_.joinable()) plan_thread_.join();  // the previous goal's, finished
    planning_ = true;
    plan_goal_ = goal->data;
    plan_thread_ = std::thread([this, text = goal->data] { Plan(text); });
  }

  void Plan(const std::string& text) {
    LivePlanRequest request{text, *this,
                            [this](const std::string& dot) {
                              std_msgs::String msg;
                              msg.data = dot;
                              plan_pub_.publish(msg);
                            },
                            [this](const std::string& status) { PublishStatus(status); }, tracker_};
    std::string status;
    try {
      WaitForArmJoints(kArmJointsWaitS);
      status = hooks_.plan_goal(request);
    } catch (const std::exception& e) {
      status = "planning failed: '" + text + "': " + e.what();
    }
    {
      std::lock_guard<std::mutex> lock(plan_mutex_);
      planning_ = false;
    }
    if (!status.empty()) PublishStatus(status);
  }

  // Returns once a joint state names all of the right arm's joints; throws after `timeout_s`.
  void WaitForArmJoints(double timeout_s) {
    const auto t0 = Clock::now();
    std::unique_lock<std::mutex> lock(joints_mutex_);
    for (;;) {
      try {
        drivers::RightArmFromJoints(joints_);
        return;
      } catch (const std::invalid_argument& e) {
        if (!::ros::ok() || stopping()) throw std::runtime_error("ROS shut down");
        if (SecondsSince(t0) > timeout_s) {
          throw std::runtime_error("no arm state on " + options_.joint_states_topic + " within " +
                                   std::to_string(timeout_s) + " s (" + e.what() + ")");
        }
      }
      joints_cv_.wait_for(lock, std::chrono::milliseconds(50));
    }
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
      hooks_.dump(*last_, *last_stereo_, options_.dump_dir);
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
      tracker_.Reset();
      last_.reset();
      last_stereo_.reset();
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
    const auto t_start = Clock::now();
    Clock::time_point t_converted, t_tf;
    try {
      frame.stereo = FromPointCloud2(*job.msg);
      t_converted = Clock::now();
      frame.stereo.X_base_sensor = LookupSensorPose(frame.stereo.frame_id, job.msg->header.stamp);
      t_tf = Clock::now();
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
    // The ids planning uses (it tracks with the same tracker), and the objects out of view.
    const pipeline::TrackResult tracked =
        tracker_.Track(r.world.objects, pipeline::TrackerView(frame.stereo));
    r.world.notes.insert(r.world.notes.end(), tracked.notes.begin(), tracked.notes.end());
    if (tracked.renamed || tracked.remembered) {
      r.world.collision_map.SetKnownObjects(worldmodel::KnownObjectsOf(r.world));
    }
    map_pub_.publish(CollisionMapToPointCloud2(r.world.collision_map, job.msg->header.stamp));
    const auto t2 = Clock::now();
    objects_pub_.publish(WorldMarkers(r.world, job.msg->header.stamp));
    std_msgs::String json;
    json.data = hooks_.world_json(r);
    world_pub_.publish(json);
    const auto t3 = Clock::now();
    const auto ms = [](Clock::time_point a, Clock::time_point b) {
      return std::chrono::duration<double, std::milli>(b - a).count();
    };
    latencies_ms_.push_back(ms(job.arrival, t2));
    ages_ms_.push_back(1e3 * (::ros::Time::now() - job.msg->header.stamp).toSec());
    update_ms_.push_back(ms(t0, t1));
    queue_ms_.push_back(ms(job.arrival, t_start));
    convert_ms_.push_back(ms(t_start, t_converted));
    tf_ms_.push_back(ms(t_converted, t_tf));
    publish_ms_.push_back(ms(t1, t2));
    after_ms_.push_back(ms(t2, t3));
    ++stats_.updates;
    last_ = std::move(r);
    last_stereo_ = std::make_shared<const worldmodel::PointCloud>(std::move(frame.stereo));
    std::lock_guard<std::mutex> sense(sense_mutex_);
    robot_stereo_ = last_stereo_;
    robot_stereo_stamp_s_ = job.msg->header.stamp.toSec();
    sense_cv_.notify_all();
  }

  LiveNodeOptions options_;
  const LiveNodeHooks& hooks_;
  ::ros::NodeHandle nh_;
  ::ros::NodeHandle pnh_;
  tf2_ros::Buffer tf_;
  tf2_ros::TransformListener listener_;
  ::ros::Publisher map_pub_, objects_pub_, world_pub_, plan_pub_, plan_status_pub_, planned_pub_;
  ::ros::Publisher arm_cmd_pub_, head_cmd_pub_, gripper_cmd_pub_;
  ::ros::Subscriber stereo_sub_, scan_sub_, laser_cloud_sub_, joints_sub_, goal_sub_;
  ::ros::ServiceServer dump_srv_, reset_srv_;

  std::mutex slot_mutex_;
  std::condition_variable slot_cv_;
  std::optional<Pending> slot_;

  std::mutex laser_mutex_;
  SweepAssembler assembler_;
  std::optional<worldmodel::PointCloud> latest_sweep_;
  std::size_t sweeps_ = 0;

  mutable std::mutex joints_mutex_;
  std::condition_variable joints_cv_;
  pipeline::JointState joints_;
  double joints_stamp_s_ = 0.0;
  bool holding_ = false;  // the gripper closed on something (planning thread only)

  // What the LiveRobot senses: the newest converted stereo cloud and sweep. Shared (not copied)
  // between the processing loop, which makes them, and the planning thread, which reads them.
  std::mutex sense_mutex_;
  std::condition_variable sense_cv_;
  std::shared_ptr<const worldmodel::PointCloud> robot_stereo_, robot_sweep_;
  double robot_stereo_stamp_s_ = 0.0, robot_sweep_start_s_ = 0.0;
  double since_s_ = 0.0;  // sensor data must be newer than this (the last command's end)
  bool stopping_ = false;

  std::mutex plan_mutex_;
  bool planning_ = false;
  bool plan_closed_ = false;  // StopPlanning ran: no new planning thread
  std::string plan_goal_;
  std::thread plan_thread_;

  std::mutex state_mutex_;
  std::unique_ptr<pipeline::Perception> perception_;
  // Thread-safe on its own: Process tracks with it, and so does planning (LivePlanRequest).
  pipeline::ObjectTracker tracker_;
  std::optional<pipeline::PerceptionResult> last_;
  std::shared_ptr<const worldmodel::PointCloud> last_stereo_;

  LiveNodeStats stats_;
  std::vector<double> latencies_ms_;
  std::vector<double> update_ms_;
  std::vector<double> ages_ms_;
  std::vector<double> queue_ms_, convert_ms_, tf_ms_, publish_ms_, after_ms_;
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
