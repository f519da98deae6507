#include "drivers/ros/sim_node.h"

#include <algorithm>
#include <cmath>
#include <future>
#include <limits>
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
#include "worldmodel/overlap.h"
#include "worldmodel/robot/pr2_arm.h"
#include "worldmodel/robot/pr2_model.h"
#include "worldmodel/shape.h"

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

constexpr char kGripperJoint[] = "r_gripper_joint";

// What a capture simulates: the stereo frame and, when the scene changed, the laser sweep.
struct Capture {
  worldmodel::PointCloud stereo;
  std::optional<worldmodel::PointCloud> sweep;
};

// A gripper command: the opening to reach (metres) and when.
struct GripperCommand {
  double target_m = 0.0;
  double end_s = 0.0;
};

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
    gripper_sub_ = nh_.subscribe("/r_gripper_controller/command", 5, &SimNode::OnGripper, this);
    static_tf_.sendTransform(Pr2StaticTransforms(::ros::Time::now()));
    StartCapture();
  }

  SimNodeStats Run() {
    ::ros::Rate rate(1.0 / scan_period_s_);
    const double t_begin = ::ros::Time::now().toSec();
    double next_stereo_s = t_begin;
    std::size_t tick = 0;
    ::ros::Time mid_a, mid_b;
    while (::ros::ok()) {
      ::ros::spinOnce();
      const ::ros::Time now = ::ros::Time::now();
      if (options_.duration_s > 0 && now.toSec() - t_begin >= options_.duration_s) break;
      const bool head_moving = FollowTrajectories(now.toSec());
      FollowGripper(now.toSec());
      CheckCapture(head_moving);
      if (restart_sweep_) {  // a new sweep of the changed scene starts from the top
        restart_sweep_ = false;
        tick = 0;
      }
      // Up and down: scans 0..n-1, then n-1..0.
      const std::size_t n = lines_.size();
      const std::size_t i = tick % (2 * n);
      const std::size_t s = i < n ? i : 2 * n - 1 - i;
      joints_ = WithJoint(std::move(joints_), kLaserTiltJoint, lines_[s].tilt);
      joints_pub_.publish(ToJointStateMsg(joints_, now));
      tf_.sendTransform(Pr2DynamicTransforms(joints_, now));
      if (scan_pub_ && !capturing_sweep_) {  // no scans of a scene that is no longer there
        sensor_msgs::LaserScan scan = lines_[s].scan;
        scan.header.stamp = now;
        scan_pub_.publish(scan);
        ++stats_.scans_published;
      }
      if (s == (n - 1) / 2) mid_a = now;
      if (s == n / 2) mid_b = now;
      if ((i == n - 1 || i == 2 * n - 1) && laser_cloud_pub_ && !capturing_sweep_) {
        worldmodel::PointCloud c = sweep_;
        c.frame_id = kLaserFrame;
        c.stamp_s = 0.5 * (mid_a.toSec() + mid_b.toSec());
        laser_cloud_pub_.publish(ToPointCloud2(c));
        ++stats_.sweeps_published;
      } else if (i == n - 1 || i == 2 * n - 1) {
        ++stats_.sweeps_published;
      }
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

  void OnGripper(const trajectory_msgs::JointTrajectoryConstPtr& msg) {
    ++stats_.gripper_commands;
    const auto it = std::find(msg->joint_names.begin(), msg->joint_names.end(), kGripperJoint);
    if (it == msg->joint_names.end() || msg->points.empty() ||
        msg->points.back().positions.size() != msg->joint_names.size()) {
      ROS_WARN("gripper command without a %s position ignored", kGripperJoint);
      return;
    }
    const double start =
        msg->header.stamp.isZero() ? ::ros::Time::now().toSec() : msg->header.stamp.toSec();
    gripper_ = GripperCommand{
        msg->points.back().positions[static_cast<std::size_t>(it - msg->joint_names.begin())],
        start + msg->points.back().time_from_start.toSec()};
  }

  Eigen::Isometry3d WorldToolPose() const {
    worldmodel::ArmJoints q{};
    const auto& arm = worldmodel::Pr2RightArmJoints();
    for (int j = 0; j < 7; ++j)
      q[j] = joints_.Find(arm[j].name).value_or(scene_.robot.right_arm[j]);
    return worldmodel::BaseLinkPose(scene_.robot) *
           worldmodel::RightArmToolPose(scene_.robot.torso_m, q);
  }

  // The held object follows the tool.
  void MoveHeld() {
    if (!held_) return;
    for (auto& o : scene_.objects) {
      if (o.id == *held_) o.shape = worldmodel::WithPose(o.shape, WorldToolPose() * X_tool_held_);
    }
  }

  // Closing: the movable object between the pads nearest the tool is held (centred between
  // them, the opening its width), as drivers::sim::SimulatedRobot grasps; none: fully closed.
  void Grasp(double target_m) {
    double& opening = scene_.robot.right_gripper_m;
    if (held_) return;
    const Eigen::Isometry3d X_tool_world = WorldToolPose().inverse();
    Eigen::Isometry3d X_tool_pads = Eigen::Isometry3d::Identity();
    X_tool_pads.translation() = Eigen::Vector3d(0.005, 0, 0);
    const worldmodel::OrientedBox pads(X_tool_pads, Eigen::Vector3d(0.025, 0.5 * opening, 0.012));
    const worldmodel::SceneObject* best = nullptr;
    double best_d = 1e9;
    for (const auto& o : scene_.objects) {
      if (!o.movable) continue;
      const worldmodel::Shape in_tool = worldmodel::TransformShape(o.shape, X_tool_world);
      if (!worldmodel::Overlaps(worldmodel::Shape(pads), in_tool)) continue;
      const double d = worldmodel::PoseOf(in_tool).translation().norm();
      if (d < best_d) {
        best_d = d;
        best = &o;
      }
    }
    if (best != nullptr) {
      const worldmodel::Shape in_tool = worldmodel::TransformShape(best->shape, X_tool_world);
      const double y_max = worldmodel::Support(in_tool, Eigen::Vector3d::UnitY()).y();
      const double y_min = worldmodel::Support(in_tool, -Eigen::Vector3d::UnitY()).y();
      if (y_max - y_min <= opening + 1e-6 && y_max - y_min > target_m) {
        X_tool_held_ = worldmodel::PoseOf(in_tool);
        X_tool_held_.translation().y() -= 0.5 * (y_max + y_min);
        held_ = best->id;
        opening = y_max - y_min;
        MoveHeld();
        if (!options_.quiet) ROS_INFO("sim-node: grasped %s", held_->c_str());
        return;
      }
    }
    opening = std::max(0.0, target_m);
  }

  // Opening: the held object settles upright (its yaw kept) on the highest support under it.
  void Release(double target_m) {
    scene_.robot.right_gripper_m = std::clamp(target_m, 0.0, worldmodel::kGripperMaxOpening);
    if (!held_) return;
    const std::string id = *held_;
    held_.reset();
    for (auto& o : scene_.objects) {
      if (o.id != id) continue;
      const Eigen::Isometry3d X = worldmodel::PoseOf(o.shape);
      Eigen::Isometry3d upright = Eigen::Isometry3d::Identity();
      upright.linear() = Eigen::AngleAxisd(std::atan2(X.linear()(1, 0), X.linear()(0, 0)),
                                           Eigen::Vector3d::UnitZ())
                             .toRotationMatrix();
      upright.translation() = X.translation();
      worldmodel::Shape shape = worldmodel::WithPose(o.shape, upright);
      const double bottom = worldmodel::Support(shape, -Eigen::Vector3d::UnitZ()).z();
      double support_top = 0.0;
      for (const auto& solid : worldmodel::SceneSolids(scene_)) {
        if (solid.id == id) continue;
        const double top = worldmodel::Support(solid.shape, Eigen::Vector3d::UnitZ()).z();
        if (top > bottom + 0.005 || top <= support_top) continue;
        const Eigen::Vector3d probe(upright.translation().x(), upright.translation().y(),
                                    top - 1e-4);
        if (worldmodel::Contains(solid.shape, probe)) support_top = top;
      }
      upright.translation().z() += support_top - bottom;
      o.shape = worldmodel::WithPose(o.shape, upright);
    }
    if (!options_.quiet) ROS_INFO("sim-node: released %s", id.c_str());
  }

  void FollowGripper(double now_s) {
    if (!gripper_ || now_s < gripper_->end_s) return;
    const double target = gripper_->target_m;
    gripper_.reset();
    const double before = scene_.robot.right_gripper_m;
    if (target < before - 1e-6) {
      Grasp(target);
    } else {
      Release(target);
    }
    joints_ = WithJoint(std::move(joints_), kGripperJoint, scene_.robot.right_gripper_m);
    scene_changed_ = true;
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
      if (done && slot == &arm_ && held_) {
        MoveHeld();
        scene_changed_ = true;
      }
      if (done) slot->reset();
    }
    return head_moving;
  }

  // Starts simulating a stereo frame from the current head pose in the background, and the
  // laser sweep too when the scene changed (an object grasped, moved or released). The held
  // object's points are cut from both, as the PR2's robot self filter does.
  void StartCapture(bool sweep = false) {
    scene_.robot.head_pan = joints_.Find("head_pan_joint").value_or(scene_.robot.head_pan);
    scene_.robot.head_tilt = joints_.Find("head_tilt_joint").value_or(scene_.robot.head_tilt);
    captured_pan_ = scene_.robot.head_pan;
    captured_tilt_ = scene_.robot.head_tilt;
    const std::uint64_t seed = options_.seed + 7919 * ++stats_.stereo_captures;
    worldmodel::Scene scene = scene_;
    const std::optional<std::string> held = held_;
    capturing_sweep_ = sweep;
    capture_ = std::async(std::launch::async, [scene, seed, held, sweep] {
      sim::SimulatedPr2 robot(scene, sim::SensorSimParams{}, seed);
      int held_solid = -1;
      for (std::size_t i = 0; held && i < robot.raycaster().solids().size(); ++i) {
        if (robot.raycaster().solids()[i].id == *held) held_solid = static_cast<int>(i);
      }
      const auto filtered = [held_solid](sim::SimulatedCloud c) {
        const float nan = std::numeric_limits<float>::quiet_NaN();
        for (std::size_t i = 0; held_solid >= 0 && i < c.cloud.size(); ++i) {
          if (c.truth_solid[i] == held_solid) c.cloud.points[i] = Eigen::Vector3f(nan, nan, nan);
        }
        return std::move(c.cloud);
      };
      Capture out;
      if (sweep) out.sweep = filtered(robot.CaptureLaserSweep());
      out.stereo = filtered(robot.CaptureStereo());
      return out;
    });
  }

  // Collects a finished capture; starts a new one when the head has settled somewhere else or
  // the scene changed.
  void CheckCapture(bool head_moving) {
    if (capture_.valid()) {
      if (capture_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return;
      Capture c = capture_.get();
      stereo_ = std::move(c.stereo);
      if (c.sweep) {
        sweep_ = std::move(*c.sweep);
        lines_ = SweepToScanLines(sweep_, scene_.robot.torso_m, robot_->params().laser, 1.0);
        restart_sweep_ = true;
      }
      capturing_sweep_ = false;
    }
    if (head_moving) return;
    const double pan = joints_.Find("head_pan_joint").value_or(captured_pan_);
    const double tilt = joints_.Find("head_tilt_joint").value_or(captured_tilt_);
    if (scene_changed_ || std::abs(pan - captured_pan_) > 1e-6 ||
        std::abs(tilt - captured_tilt_) > 1e-6) {
      stereo_.reset();
      StartCapture(scene_changed_);
      scene_changed_ = false;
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
  std::future<Capture> capture_;
  bool capturing_sweep_ = false;
  bool restart_sweep_ = false;
  bool scene_changed_ = false;
  std::optional<GripperCommand> gripper_;
  std::optional<std::string> held_;  // the true id of the object in the gripper
  Eigen::Isometry3d X_tool_held_ = Eigen::Isometry3d::Identity();
  double captured_pan_ = 0.0, captured_tilt_ = 0.0;
  std::optional<ActiveTrajectory> arm_, head_;
  ::ros::Publisher stereo_pub_, scan_pub_, laser_cloud_pub_, joints_pub_;
  ::ros::Subscriber arm_sub_, head_sub_, gripper_sub_;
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
