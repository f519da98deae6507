#include "drivers/sim/execution_animation.h"

#include <gif_lib.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "drivers/sim/gif_writer.h"
#include "tests/drivers/sim/sim_test_util.h"

namespace pickplace::drivers::sim {
namespace {

namespace fs = std::filesystem;

// The colour giflib decodes at pixel (u, v) of frame `frame`.
std::array<int, 3> PixelAt(GifFileType* gif, int frame, int u, int v) {
  const SavedImage& im = gif->SavedImages[frame];
  const int index = im.RasterBits[v * im.ImageDesc.Width + u];
  const GifColorType c = gif->SColorMap->Colors[index];
  return {c.Red, c.Green, c.Blue};
}

TEST(ExecutionAnimationTest, FramesShowTheTrueObjectsWhereTheCameraProjectsThem) {
  const std::string path = (fs::temp_directory_path() / "execution_animation_test.gif").string();
  worldmodel::Scene scene = SwapScene();
  const Eigen::Isometry3d X_base_world = worldmodel::BaseLinkPose(scene.robot).inverse();
  const Eigen::Vector3d can_base =
      X_base_world * worldmodel::PoseOf(scene.FindObject("thing0")->shape).translation();
  PictureView view = ViewFromRobotSide(can_base, 1.2, 0.6);
  view.width = 320;
  view.height = 240;
  {
    ExecutionAnimation animation(path, view, 10);
    animation.AddFrame(scene, "frame 1");
    // The can moves 20 cm to the right (-y) in the second frame.
    Eigen::Isometry3d X = worldmodel::PoseOf(scene.FindObject("thing0")->shape);
    X.translation().y() -= 0.20;
    for (auto& o : scene.objects) {
      if (o.id == "thing0") o.shape = worldmodel::WithPose(o.shape, X);
    }
    animation.AddFrame(scene, "frame 2");
    EXPECT_EQ(animation.frames(), 2);
    animation.Finish();
  }
  int error = 0;
  GifFileType* gif = DGifOpenFileName(path.c_str(), &error);
  ASSERT_NE(gif, nullptr);
  ASSERT_EQ(DGifSlurp(gif), GIF_OK);
  EXPECT_EQ(gif->SWidth, 320);
  EXPECT_EQ(gif->SHeight, 240);
  ASSERT_EQ(gif->ImageCount, 2);
  // Pinhole projection of the can's centre, independently of the renderer.
  const double f = 0.5 * view.width / std::tan(0.5 * view.horizontal_fov_rad);
  auto project = [&](const Eigen::Vector3d& p_base) {
    const Eigen::Vector3d p = view.X_base_camera.inverse() * p_base;
    return std::pair<int, int>(
        static_cast<int>(std::lround(0.5 * view.width + f * p.x() / p.z())),
        static_cast<int>(std::lround(0.5 * view.height + f * p.y() / p.z())));
  };
  // The can's front face faces the camera: its colour (190, 35, 30) quantised to the palette.
  std::uint8_t r, g, b;
  GifWriter::PaletteColour(GifWriter::PaletteIndex(190, 35, 30), &r, &g, &b);
  const std::array<int, 3> red = {r, g, b};
  const auto [u1, v1] = project(can_base);
  EXPECT_EQ(PixelAt(gif, 0, u1, v1), red);
  EXPECT_NE(PixelAt(gif, 1, u1, v1), red);  // it has gone
  const auto [u2, v2] = project(can_base - Eigen::Vector3d(0, 0.20, 0));
  EXPECT_EQ(PixelAt(gif, 1, u2, v2), red);
  DGifCloseFile(gif, &error);
  fs::remove(path);
}

TEST(ExecutionAnimationTest, AnUnwritablePathThrows) {
  EXPECT_THROW(ExecutionAnimation("/nonexistent/dir/a.gif", PictureView{}), std::runtime_error);
}

}  // namespace
}  // namespace pickplace::drivers::sim
