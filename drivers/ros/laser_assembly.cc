#include "drivers/ros/laser_assembly.h"

#include <cmath>

#include <tf2/exceptions.h>

#include "drivers/ros/cloud_conversions.h"

namespace pickplace::drivers::ros1 {
namespace {

double PitchOf(const Eigen::Isometry3d& X_target_scan) {
  const Eigen::Vector3d x = X_target_scan.linear().col(0);
  return std::atan2(-x.z(), std::hypot(x.x(), x.y()));
}

// Pose between a and b at fraction s in [0, 1]: translation lerped, rotation slerped.
Eigen::Isometry3d Interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double s) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const Eigen::Quaterniond qa(a.linear()), qb(b.linear());
  X.linear() = qa.slerp(s, qb).toRotationMatrix();
  X.translation() = (1.0 - s) * a.translation() + s * b.translation();
  return X;
}

}  // namespace

std::vector<Eigen::Vector3d> ScanPoints(const sensor_msgs::LaserScan& scan) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(scan.ranges.size());
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double r = scan.ranges[i];
    if (!std::isfinite(r) || r < scan.range_min || r > scan.range_max) continue;
    const double a = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    out.emplace_back(r * std::cos(a), r * std::sin(a), 0.0);
  }
  return out;
}

std::optional<Eigen::Isometry3d> LookupPose(const tf2::BufferCore& tf, const std::string& target,
                                            const std::string& frame, double stamp_s,
                                            std::string* error) {
  if (!(stamp_s >= 0.0 && stamp_s < 4294967296.0)) {  // ros::Time throws outside 32-bit seconds
    if (error) *error = "time " + std::to_string(stamp_s) + " s is not a valid ROS time";
    return std::nullopt;
  }
  try {
    const auto t = tf.lookupTransform(target, frame, ::ros::Time(stamp_s));
    return FromTransformMsg(t.transform);
  } catch (const tf2::TransformException& e) {
    if (error) *error = e.what();
    return std::nullopt;
  }
}

SweepAssembler::SweepAssembler(const tf2::BufferCore& tf, SweepAssemblerParams params)
    : tf_(tf), params_(std::move(params)) {}

void SweepAssembler::AddScan(const sensor_msgs::LaserScan& scan) {
  const double t = scan.header.stamp.toSec();
  if (t < last_stamp_s_) {
    ++scans_dropped_;
    last_error_ = "scan older than the previous one";
    return;
  }
  last_stamp_s_ = t;
  pending_.push_back(scan);
}

bool SweepAssembler::Transform(const sensor_msgs::LaserScan& msg, Scan* out) {
  const double t0 = msg.header.stamp.toSec();
  const std::size_t n = msg.ranges.size();
  const double t1 = t0 + (n > 1 ? (n - 1) * static_cast<double>(msg.time_increment) : 0.0);
  std::string err;
  const auto X0 = LookupPose(tf_, params_.target_frame, msg.header.frame_id, t0, &err);
  if (!X0) {
    last_error_ = err;
    return false;
  }
  std::optional<Eigen::Isometry3d> X1 = X0;
  if (t1 > t0) {
    X1 = LookupPose(tf_, params_.target_frame, msg.header.frame_id, t1, &err);
    if (!X1) {
      last_error_ = err;
      return false;
    }
  }
  out->stamp_s = t0;
  out->frame_id = msg.header.frame_id;
  out->pitch = PitchOf(*X0);
  out->p_target.clear();
  out->p_target.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = msg.ranges[i];
    if (!std::isfinite(r) || r < msg.range_min || r > msg.range_max) continue;
    const double a = msg.angle_min + static_cast<double>(i) * msg.angle_increment;
    const Eigen::Vector3d p(r * std::cos(a), r * std::sin(a), 0.0);
    if (t1 > t0) {
      out->p_target.push_back(Interpolate(*X0, *X1, static_cast<double>(i) / (n - 1)) * p);
    } else {
      out->p_target.push_back(*X0 * p);
    }
  }
  return true;
}

std::vector<Sweep> SweepAssembler::Process() {
  std::vector<Sweep> done;
  while (!pending_.empty()) {
    Scan scan;
    if (!Transform(pending_.front(), &scan)) {
      if (last_stamp_s_ - pending_.front().header.stamp.toSec() > params_.tf_timeout_s) {
        pending_.pop_front();
        ++scans_dropped_;
        continue;
      }
      break;  // wait for tf
    }
    pending_.pop_front();
    ++scans_used_;
    if (!sweep_.empty()) {
      const double d = scan.pitch - sweep_.back().pitch;
      const int dir = d > params_.direction_deadband_rad    ? 1
                      : d < -params_.direction_deadband_rad ? -1
                                                            : 0;
      if (dir != 0 && direction_ != 0 && dir != direction_) {
        if (auto c = EndSweep()) done.push_back(std::move(*c));
      }
      if (dir != 0) direction_ = dir;
    }
    sweep_.push_back(std::move(scan));
  }
  return done;
}

std::optional<Sweep> SweepAssembler::EndSweep() {
  std::vector<Scan> scans;
  scans.swap(sweep_);
  if (static_cast<int>(scans.size()) < params_.min_scans) return std::nullopt;
  const double mid_s = 0.5 * (scans.front().stamp_s + scans.back().stamp_s);
  const std::string& frame = scans[scans.size() / 2].frame_id;
  std::string err;
  const auto X_target_mid = LookupPose(tf_, params_.target_frame, frame, mid_s, &err);
  if (!X_target_mid) {
    last_error_ = err;
    return std::nullopt;
  }
  const Eigen::Isometry3d X_mid_target = X_target_mid->inverse();
  worldmodel::PointCloud cloud;
  cloud.frame_id = frame;
  cloud.stamp_s = mid_s;
  cloud.X_base_sensor = *X_target_mid;
  for (const auto& s : scans) {
    for (const auto& p : s.p_target) cloud.points.push_back((X_mid_target * p).cast<float>());
  }
  cloud.width = static_cast<std::uint32_t>(cloud.points.size());
  cloud.height = 1;
  return Sweep{std::move(cloud), scans.front().stamp_s, scans.back().stamp_s, scans.size()};
}

std::vector<Sweep> SweepAssembler::Flush() {
  std::vector<Sweep> done = Process();
  if (auto last = EndSweep()) done.push_back(std::move(*last));
  direction_ = 0;
  return done;
}

void SweepAssembler::Reset() {
  pending_.clear();
  sweep_.clear();
  direction_ = 0;
  last_stamp_s_ = -1.0;
}

}  // namespace pickplace::drivers::ros1
