#pragma once

// Rosbag recordings: the simulator's bag writer and the bag reader behind `pickplace process
// FILE.bag`. No ROS types in this header (apps/ includes it); the implementation uses
// rosbag_storage and tf2.

#include <cstddef>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "drivers/sim/tilting_laser.h"
#include "pipeline/sensor_frame.h"
#include "worldmodel/point_cloud.h"

namespace pickplace::drivers::ros1 {

/// A bag that cannot be read or written, or lacks what a recording needs; the one-line message
/// names the file and what is missing (topic, transform, index).
class BagError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Topic names, as on the PR2 (docs/recording_format.md).
struct BagTopics {
  std::string stereo = "/narrow_stereo_textured/points2";  ///< sensor_msgs/PointCloud2
  std::string scan = "/tilt_scan";                         ///< sensor_msgs/LaserScan
  std::string laser_cloud = "/tilt_scan_cloud";  ///< assembled sweep, sensor_msgs/PointCloud2
  std::string joint_states = "/joint_states";    ///< sensor_msgs/JointState
};

/// How the laser goes into a simulated bag: raw scan lines, the assembled sweep, or both.
enum class BagLaser { kScans, kCloud, kBoth };

/// Parses "scans", "cloud" or "both"; throws std::invalid_argument otherwise.
BagLaser ParseBagLaser(const std::string& name);

/// The ROS time (seconds) that simulated time 0 maps to in a bag: ROS time 0 means "latest" to
/// tf, so simulated recordings start at a fixed, valid epoch (2001-09-09T01:46:40Z).
inline constexpr double kSimEpoch_s = 1.0e9;

/// One simulated capture as `simulate` makes it: a laser sweep (assembled, sim::SimulateLaserSweep)
/// starting at `sweep_start_s`, then a stereo frame, with the robot's joint state (without the
/// laser tilt joint, which the writer sweeps). Times in simulated seconds.
struct SimulatedCapture {
  worldmodel::PointCloud stereo;
  worldmodel::PointCloud laser_sweep;
  double sweep_start_s = 0.0;
  sim::LaserParams laser;
  pipeline::JointState joints;
};

/// Writes a rosbag (uncompressed, format 2.0) of one simulated capture: /tf_static (latched) with
/// the PR2's fixed sensor-chain transforms; per scan line /joint_states and /tf with the tilt
/// joint moving, and /tilt_scan (LaserScan in laser_tilt_link) when `laser` asks for scans; the
/// assembled sweep on topics.laser_cloud (in laser_tilt_link at mid-sweep) when it asks for the
/// cloud; then /joint_states, /tf and the stereo cloud (in narrow_stereo_optical_frame).
/// Message times are kSimEpoch_s + simulated time. Returns the number of messages written.
/// Throws BagError when the file cannot be written, std::invalid_argument on invalid clouds.
std::size_t WriteSimulatedBag(const std::string& path, const SimulatedCapture& capture,
                              BagLaser laser = BagLaser::kScans, const BagTopics& topics = {});

/// What to read from a bag.
struct BagReadOptions {
  BagTopics topics;
  /// The laser from topics.laser_cloud when the bag has it, else assembled from topics.scan.
  bool prefer_laser_cloud = true;
};

/// A bag read as recording frames.
struct BagRecording {
  /// One frame per stereo cloud, in time order; each carries the laser sweeps completed since the
  /// previous frame (the latest), the joint state at the cloud's time, clouds with their sensor
  /// pose in base_link from the bag's tf.
  std::vector<pipeline::SensorFrame> frames;
  std::map<std::string, std::size_t> topic_counts;  ///< messages per topic in the bag
  std::string laser_source;        ///< the topic the laser came from, empty without laser
  std::size_t sweeps = 0;          ///< laser sweeps found
  std::vector<std::string> notes;  ///< what was missing but not fatal (no laser, dropped scans)
};

/// Reads a bag written by WriteSimulatedBag or recorded on a PR2 (the topics of `options`, /tf,
/// /tf_static, /joint_states). Throws BagError with a one-line reason: not a rosbag, truncated or
/// unindexed ("rosbag reindex"), no stereo topic (the message lists the bag's topics), a stereo
/// cloud tf cannot place in base_link, a malformed message.
BagRecording ReadBag(const std::string& path, const BagReadOptions& options = {});

}  // namespace pickplace::drivers::ros1
