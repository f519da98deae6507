#pragma once

#include <cstdint>
#include <memory>

#include "drivers/sim/raycaster.h"
#include "drivers/sim/simulated_cloud.h"
#include "drivers/sim/stereo_camera.h"
#include "drivers/sim/tilting_laser.h"
#include "pipeline/sensor_frame.h"
#include "worldmodel/scene.h"

namespace pickplace::drivers::sim {

/// Sensor models of the simulated PR2.
struct SensorSimParams {
  StereoParams stereo;
  LaserParams laser;
  double floor_half_size_m =
      6.0;  ///< the floor is a square of this half size around the world origin
};

/// A PR2 standing in a scene: it senses the true scene with its narrow stereo camera and tilting
/// laser, from the head and torso state the scene gives. Deterministic for a seed: the n-th
/// capture of a sensor is the same on every run. Non-copyable (it owns the raycaster).
class SimulatedPr2 {
 public:
  /// Throws std::invalid_argument when the scene's solids cannot be built.
  SimulatedPr2(worldmodel::Scene scene, SensorSimParams params, std::uint64_t seed);
  SimulatedPr2(const SimulatedPr2&) = delete;
  SimulatedPr2& operator=(const SimulatedPr2&) = delete;

  /// One narrow-stereo frame from the current head pose.
  SimulatedCloud CaptureStereo();
  /// One assembled tilting-laser sweep.
  SimulatedCloud CaptureLaserSweep();
  /// A stereo frame, a laser sweep and the joint state, as the perception pipeline takes them.
  pipeline::SensorFrame Sense();

  /// The robot's joint state, named as in pr2_description.
  pipeline::JointState Joints() const;

  /// X_world_base: base_link in the scene's world frame.
  Eigen::Isometry3d BasePose() const;
  /// X_base_optical of the narrow stereo camera now.
  Eigen::Isometry3d StereoPose() const;

  /// Replaces the true scene (objects moved, arm or head moved) and rebuilds the raycaster; the
  /// capture counters and the clock carry on. Throws std::invalid_argument as the constructor.
  void SetScene(worldmodel::Scene scene);
  /// Moves the simulated clock on by `dt_s` >= 0 seconds (a motion took that long).
  void AdvanceClock(double dt_s) { now_s_ += dt_s > 0 ? dt_s : 0.0; }

  const worldmodel::Scene& scene() const { return scene_; }
  const Raycaster& raycaster() const { return *raycaster_; }
  const SensorSimParams& params() const { return params_; }
  double now_s() const { return now_s_; }

 private:
  worldmodel::Scene scene_;
  SensorSimParams params_;
  std::uint64_t seed_;
  std::unique_ptr<Raycaster> raycaster_;
  int table_solid_ = -1;
  std::uint64_t stereo_count_ = 0;
  std::uint64_t laser_count_ = 0;
  double now_s_ = 0.0;
};

}  // namespace pickplace::drivers::sim
