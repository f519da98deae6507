#include "drivers/sim/gif_writer.h"

#include <gif_lib.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

namespace pickplace::drivers::sim {
namespace {

namespace fs = std::filesystem;

// Decodes a GIF with giflib (the independent reference): each frame's palette indices.
struct Decoded {
  int width = 0, height = 0;
  std::vector<std::vector<std::uint8_t>> frames;
  std::vector<int> delays_cs;
  std::vector<std::uint8_t> palette;  // RGB
};

Decoded Decode(const std::string& path) {
  int error = 0;
  GifFileType* gif = DGifOpenFileName(path.c_str(), &error);
  EXPECT_NE(gif, nullptr) << GifErrorString(error);
  Decoded d;
  if (!gif) return d;
  EXPECT_EQ(DGifSlurp(gif), GIF_OK) << GifErrorString(gif->Error);
  d.width = gif->SWidth;
  d.height = gif->SHeight;
  if (gif->SColorMap) {
    for (int i = 0; i < gif->SColorMap->ColorCount; ++i) {
      d.palette.push_back(gif->SColorMap->Colors[i].Red);
      d.palette.push_back(gif->SColorMap->Colors[i].Green);
      d.palette.push_back(gif->SColorMap->Colors[i].Blue);
    }
  }
  for (int i = 0; i < gif->ImageCount; ++i) {
    const SavedImage& im = gif->SavedImages[i];
    const std::size_t n = static_cast<std::size_t>(im.ImageDesc.Width) * im.ImageDesc.Height;
    d.frames.emplace_back(im.RasterBits, im.RasterBits + n);
    GraphicsControlBlock gcb;
    if (DGifSavedExtensionToGCB(gif, i, &gcb) == GIF_OK) d.delays_cs.push_back(gcb.DelayTime);
  }
  DGifCloseFile(gif, &error);
  return d;
}

std::vector<std::uint8_t> ToRgb(const std::vector<std::uint8_t>& indices) {
  std::vector<std::uint8_t> rgb;
  for (std::uint8_t i : indices) {
    std::uint8_t r, g, b;
    GifWriter::PaletteColour(i, &r, &g, &b);
    rgb.insert(rgb.end(), {r, g, b});
  }
  return rgb;
}

TEST(GifWriterTest, GiflibDecodesEveryFrameExactly) {
  const std::string path = (fs::temp_directory_path() / "gif_writer_test.gif").string();
  const int w = 300, h = 211;
  std::mt19937 rng(4);
  std::vector<std::vector<std::uint8_t>> frames;
  // Noise (the LZW dictionary fills and is cleared many times), flat colour, and stripes.
  std::vector<std::uint8_t> noise(w * h), flat(w * h, 17), stripes(w * h);
  for (auto& v : noise) v = static_cast<std::uint8_t>(rng() % 256);
  for (int i = 0; i < w * h; ++i) stripes[i] = static_cast<std::uint8_t>((i / 7) % 256);
  frames = {noise, flat, stripes};
  {
    GifWriter gif(path, w, h, 12);
    for (const auto& f : frames) gif.AddFrame(ToRgb(f));
    EXPECT_EQ(gif.frames(), 3);
    gif.Finish();
  }
  const Decoded d = Decode(path);
  EXPECT_EQ(d.width, w);
  EXPECT_EQ(d.height, h);
  ASSERT_EQ(d.frames.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(d.frames[i], frames[i]) << "frame " << i;
  EXPECT_EQ(d.delays_cs, (std::vector<int>{12, 12, 12}));
  // The palette in the file is the writer's.
  ASSERT_EQ(d.palette.size(), 768u);
  for (int i = 0; i < 256; ++i) {
    std::uint8_t r, g, b;
    GifWriter::PaletteColour(static_cast<std::uint8_t>(i), &r, &g, &b);
    EXPECT_EQ(d.palette[3 * i], r);
    EXPECT_EQ(d.palette[3 * i + 2], b);
  }
  fs::remove(path);
}

TEST(GifWriterTest, PaletteIndexIsTheNearestEntryByBruteForce) {
  std::mt19937 rng(9);
  for (int k = 0; k < 3000; ++k) {
    const std::uint8_t r = rng() % 256, g = rng() % 256, b = rng() % 256;
    int best_d = 1 << 30;
    for (int i = 0; i < 256; ++i) {
      std::uint8_t pr, pg, pb;
      GifWriter::PaletteColour(static_cast<std::uint8_t>(i), &pr, &pg, &pb);
      best_d = std::min(best_d, (pr - r) * (pr - r) + (pg - g) * (pg - g) + (pb - b) * (pb - b));
    }
    std::uint8_t pr, pg, pb;
    GifWriter::PaletteColour(GifWriter::PaletteIndex(r, g, b), &pr, &pg, &pb);
    // The per-channel cube rounding is nearest in the cube; the greys are compared exactly.
    const int d = (pr - r) * (pr - r) + (pg - g) * (pg - g) + (pb - b) * (pb - b);
    EXPECT_EQ(d, best_d) << int(r) << " " << int(g) << " " << int(b);
  }
}

TEST(GifWriterTest, BadInputThrows) {
  const std::string path = (fs::temp_directory_path() / "gif_writer_bad.gif").string();
  EXPECT_THROW(GifWriter(path, 0, 10, 5), std::invalid_argument);
  EXPECT_THROW(GifWriter(path, 10, 10, -1), std::invalid_argument);
  EXPECT_THROW(GifWriter("/nonexistent/dir/x.gif", 10, 10, 5), std::runtime_error);
  GifWriter gif(path, 4, 4, 5);
  EXPECT_THROW(gif.AddFrame(std::vector<std::uint8_t>(10)), std::invalid_argument);
  gif.Finish();
  EXPECT_THROW(gif.AddFrame(std::vector<std::uint8_t>(48)), std::logic_error);
  fs::remove(path);
}

}  // namespace
}  // namespace pickplace::drivers::sim
