#pragma once

#include <memory>
#include <string>

#include "drivers/pictures/map_pictures.h"
#include "worldmodel/scene.h"

namespace pickplace::drivers::sim {

/// An animation of a simulated execution, written frame by frame as an animated GIF: each frame
/// draws the true scene from a fixed virtual camera in base_link (table top, cabinet, objects in
/// their own colours, the goal and parking regions as outlines, the right arm as its collision
/// spheres) with a caption. Non-copyable.
class ExecutionAnimation {
 public:
  /// Opens `gif_path` for frames of `view`'s size, each shown `delay_cs` hundredths of a second.
  /// Throws std::runtime_error when the file cannot be written, std::invalid_argument for a bad
  /// size.
  ExecutionAnimation(const std::string& gif_path, const PictureView& view, int delay_cs = 8);
  ExecutionAnimation(const ExecutionAnimation&) = delete;
  ExecutionAnimation& operator=(const ExecutionAnimation&) = delete;
  ~ExecutionAnimation();

  /// Draws and appends a frame of `truth` (world frame; drawn in the robot's base_link) with
  /// `caption` written at the top.
  void AddFrame(const worldmodel::Scene& truth, const std::string& caption);
  /// Finishes the file. Throws std::runtime_error when writing failed.
  void Finish();
  /// Frames written so far.
  int frames() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pickplace::drivers::sim
