#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "pipeline/sensor_frame.h"

namespace pickplace::drivers {

/// A recording folder that cannot be read or written; the message names the file and problem.
class RecordingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One frame of a recording: file names relative to the recording folder.
struct RecordingFrame {
  std::string stereo_file;  ///< narrow-stereo PCD
  std::string laser_file;   ///< assembled laser sweep PCD; empty when the frame has none
  double stamp_s = 0.0;
  pipeline::JointState joints;
};

/// manifest.yaml of a recording folder (docs/recording_format.md).
struct RecordingManifest {
  int version = 1;
  std::string generator = "pickplace";
  std::string scene_file;  ///< ground-truth scene, relative; empty for real recordings
  std::uint64_t seed = 0;
  std::vector<RecordingFrame> frames;
};

inline constexpr const char* kManifestName = "manifest.yaml";

/// Writes `frames` into `dir` (created if needed) as stereo.pcd / laser.pcd for a single frame,
/// stereo_NNN.pcd / laser_NNN.pcd for several, plus manifest.yaml naming them. `scene_file` is
/// recorded in the manifest as is (the caller writes it). Returns the manifest written.
/// Throws RecordingError (or PcdError) when a file cannot be written.
RecordingManifest WriteRecording(const std::string& dir,
                                 const std::vector<pipeline::SensorFrame>& frames,
                                 const std::string& scene_file, std::uint64_t seed);

/// Reads and checks a manifest. Throws RecordingError naming the file and field on a missing
/// file, bad YAML, an unknown version, or a frame without a stereo file.
RecordingManifest ReadManifest(const std::string& path);

/// A recording read back: its manifest and frames (clouds loaded).
struct Recording {
  std::string dir;
  RecordingManifest manifest;
  std::vector<pipeline::SensorFrame> frames;
};

/// Reads a recording folder (its manifest.yaml and every cloud it names). Throws RecordingError
/// or PcdError naming what is missing or broken.
Recording ReadRecording(const std::string& dir);

}  // namespace pickplace::drivers
