#pragma once

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace pickplace::drivers::sim {

/// An animated GIF (GIF89a) written frame by frame: every frame is mapped to a fixed 256-colour
/// palette (a 6 x 7 x 6 colour cube and four greys, nearest colour, no dithering) and LZW
/// compressed; the animation loops forever. Non-copyable (owns the file).
class GifWriter {
 public:
  /// Opens `path` for a `width` x `height` animation showing each frame for `delay_cs`
  /// hundredths of a second. Throws std::invalid_argument for a size outside 1 ... 65535 or a
  /// delay outside 0 ... 65535, std::runtime_error when the file cannot be opened.
  GifWriter(const std::string& path, int width, int height, int delay_cs);
  GifWriter(const GifWriter&) = delete;
  GifWriter& operator=(const GifWriter&) = delete;
  /// Finishes the file if Finish was not called (errors are then ignored).
  ~GifWriter();

  /// Appends a frame: width x height pixels, row-major, 3 bytes each in R, G, B order. Throws
  /// std::invalid_argument for a wrong size, std::logic_error after Finish.
  void AddFrame(const std::vector<std::uint8_t>& rgb);
  /// Writes the trailer and closes the file. Throws std::runtime_error when writing failed.
  void Finish();

  int frames() const { return frames_; }

  /// The palette index of a colour (the nearest palette entry).
  static std::uint8_t PaletteIndex(std::uint8_t r, std::uint8_t g, std::uint8_t b);
  /// The palette's colour `index` as R, G, B.
  static void PaletteColour(std::uint8_t index, std::uint8_t* r, std::uint8_t* g, std::uint8_t* b);

 private:
  void Put(const std::vector<std::uint8_t>& bytes);
  std::string path_;
  std::ofstream out_;
  int width_;
  int height_;
  int delay_cs_;
  int frames_ = 0;
  bool finished_ = false;
};

}  // namespace pickplace::drivers::sim
