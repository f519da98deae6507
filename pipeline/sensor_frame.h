#pragma once

#include <optional>
#include <string>
#include <vector>

#include "worldmodel/point_cloud.h"

namespace pickplace::pipeline {

/// Joint positions by name, as sensor_msgs/JointState carries them (radians, metres).
struct JointState {
  std::vector<std::string> names;
  std::vector<double> positions;

  /// The position of a joint, or nullopt when the state does not name it.
  std::optional<double> Find(const std::string& name) const {
    for (std::size_t i = 0; i < names.size() && i < positions.size(); ++i) {
      if (names[i] == name) return positions[i];
    }
    return std::nullopt;
  }
};

/// Everything one perception update consumes (docs/architecture.md, "The loop"): a narrow-stereo
/// cloud and, when a sweep finished, an assembled tilting-laser cloud, each in its sensor frame
/// with the sensor pose in base_link; the joint state; the time.
struct SensorFrame {
  worldmodel::PointCloud stereo;
  std::optional<worldmodel::PointCloud> laser;
  /// A laser sweep was asked for (a scan, the end of an arm command) but never arrived; `laser`
  /// is then empty. Frames that never ask for one (a look, a stereo-only sense) leave it false.
  bool laser_missing = false;
  JointState joints;
  double stamp_s = 0.0;
};

}  // namespace pickplace::pipeline
