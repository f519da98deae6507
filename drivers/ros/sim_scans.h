#pragma once

// The simulated tilting laser's sweep as the PR2 publishes it: one sensor_msgs/LaserScan per scan
// line. Includes ROS headers: only drivers/ros and its tests include this file.

#include <vector>

#include <sensor_msgs/LaserScan.h>

#include "drivers/sim/tilting_laser.h"
#include "worldmodel/point_cloud.h"

namespace pickplace::drivers::ros1 {

/// One scan line of a sweep and the laser_tilt_mount_joint angle it was taken at.
struct ScanLine {
  sensor_msgs::LaserScan scan;  ///< frame laser_tilt_link, stamp in seconds of the caller's clock
  double tilt = 0.0;            ///< radians, positive looks down
};

/// Splits a sweep the simulator assembled (sim::SimulateLaserSweep: returns in the mount frame at
/// mid-sweep, X_base_sensor that frame's pose) back into its `params.scans` scan lines: each
/// return lies in exactly one scan's plane (the simulator casts beams in the mount's xy-plane at
/// the scan's tilt and adds noise along the beam), so it goes to the scan whose plane it lies in,
/// at the beam its direction gives, with its range. Beams without a return get +Inf (REP 117).
/// Scan s is stamped start_s + duration * s / (scans - 1), tilt from tilt_min to tilt_max; range
/// limits are the model's widened by five noise deviations. Throws std::invalid_argument when a
/// point lies in no scan's plane (the cloud is not such a sweep) or the parameters are invalid.
std::vector<ScanLine> SweepToScanLines(const worldmodel::PointCloud& sweep, double torso_m,
                                       const sim::LaserParams& params, double start_s);

}  // namespace pickplace::drivers::ros1
