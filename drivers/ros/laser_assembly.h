#pragma once

// Tilting-laser scans assembled into sweeps with tf. Includes ROS headers: only drivers/ros and
// its tests include this file.

#include <deque>
#include <optional>
#include <string>
#include <vector>

#include <sensor_msgs/LaserScan.h>
#include <tf2/buffer_core.h>
#include <Eigen/Geometry>

#include "worldmodel/point_cloud.h"

namespace pickplace::drivers::ros1 {

/// The returns of one scan in the scan's own frame (metres): beam i at angle_min + i *
/// angle_increment in the frame's xy-plane; ranges outside [range_min, range_max] or not finite
/// are no return (REP 117) and skipped.
std::vector<Eigen::Vector3d> ScanPoints(const sensor_msgs::LaserScan& scan);

/// Parameters of sweep assembly.
struct SweepAssemblerParams {
  std::string target_frame = "base_link";  ///< where the points are gathered
  int min_scans = 10;                      ///< shorter sweeps are dropped
  /// Tilt changes smaller than this (radians) between scans do not decide the sweep direction.
  double direction_deadband_rad = 1e-4;
  /// A scan whose transform has not arrived after this long (seconds of scan time, against the
  /// newest scan) is dropped.
  double tf_timeout_s = 0.5;
};

/// One assembled sweep: the cloud (in the scan frame at mid-sweep) and when it began and ended.
struct Sweep {
  worldmodel::PointCloud cloud;
  double start_s = 0.0;  ///< first scan's stamp
  double end_s = 0.0;    ///< last scan's stamp
  std::size_t scans = 0;
};

/// Assembles a tilting laser's scans into sweeps, as the PR2's laser assembler does: each scan is
/// transformed into the target frame with tf at its time (beam by beam, interpolating between the
/// scan's first and last beam time when time_increment is set); a sweep ends where the tilt
/// direction reverses (the tilt measured as the pitch of the scan frame's x axis in the target
/// frame), or at Flush(). The sweep comes out in the scan frame at the sweep's mid time (the
/// project's PCD convention), with X_base_sensor that frame's pose in the target frame.
/// Scans wait in a queue until tf can transform them. Not thread-safe; holds a reference to the
/// tf buffer, which must outlive it.
class SweepAssembler {
 public:
  SweepAssembler(const tf2::BufferCore& tf, SweepAssemblerParams params = {});

  /// Queues a scan. Scans must come in time order (older ones are ignored and counted).
  void AddScan(const sensor_msgs::LaserScan& scan);

  /// Transforms the queued scans that tf can now transform and returns the sweeps they
  /// completed (usually none or one).
  std::vector<Sweep> Process();

  /// Process(), then ends the current sweep: the sweeps completed, the last one included when it
  /// has at least min_scans scans.
  std::vector<Sweep> Flush();

  /// Drops everything queued and the sweep in progress.
  void Reset();

  std::size_t scans_used() const { return scans_used_; }
  std::size_t scans_dropped() const { return scans_dropped_; }
  /// The last tf error that made a scan wait or be dropped (empty when none).
  const std::string& last_error() const { return last_error_; }

 private:
  struct Scan {
    double stamp_s;
    std::string frame_id;
    double pitch;
    std::vector<Eigen::Vector3d> p_target;
  };
  std::optional<Sweep> EndSweep();
  bool Transform(const sensor_msgs::LaserScan& msg, Scan* out);

  const tf2::BufferCore& tf_;
  SweepAssemblerParams params_;
  std::deque<sensor_msgs::LaserScan> pending_;
  std::vector<Scan> sweep_;
  int direction_ = 0;  // +1 tilting down (pitch growing), -1 up, 0 unknown
  double last_stamp_s_ = -1.0;
  std::size_t scans_used_ = 0;
  std::size_t scans_dropped_ = 0;
  std::string last_error_;
};

/// The pose of `frame` in `target` at `stamp_s` from tf as an Eigen pose, or nullopt with the tf
/// error in `error` (also for a time that is no ROS time: negative, NaN, 2^32 s or later).
std::optional<Eigen::Isometry3d> LookupPose(const tf2::BufferCore& tf, const std::string& target,
                                            const std::string& frame, double stamp_s,
                                            std::string* error);

}  // namespace pickplace::drivers::ros1
