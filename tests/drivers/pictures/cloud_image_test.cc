#include "drivers/pictures/cloud_image.h"

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

namespace pickplace::drivers {
namespace {

TEST(CloudImageTest, ColoursLeftDepthRightNoPointsBlack) {
  worldmodel::PointCloud c;
  c.width = 4;
  c.height = 2;
  const float nan = std::nanf("");
  c.points = {{0, 0, 1}, {0, 0, 2}, {nan, nan, nan}, {0, 0, 1},
              {0, 0, 1}, {0, 0, 1}, {0, 0, 1},       {0, 0, 3}};
  c.colours.assign(8, worldmodel::Rgb{255, 0, 0});
  const std::string path =
      (std::filesystem::temp_directory_path() / "cloud_image_test.png").string();
  WriteCameraPicture(c, path);
  const cv::Mat img = cv::imread(path);
  ASSERT_EQ(img.cols, 8);
  ASSERT_EQ(img.rows, 2);
  EXPECT_EQ(img.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 255));  // red, BGR
  EXPECT_EQ(img.at<cv::Vec3b>(0, 2), cv::Vec3b(0, 0, 0));    // no point
  // Depth: nearer is brighter.
  EXPECT_GT(img.at<cv::Vec3b>(0, 4)[0], img.at<cv::Vec3b>(0, 5)[0]);
  EXPECT_GT(img.at<cv::Vec3b>(1, 4)[0], img.at<cv::Vec3b>(1, 7)[0]);
  std::filesystem::remove(path);
  c.height = 1;
  c.width = 8;
  EXPECT_THROW(WriteCameraPicture(c, path), std::invalid_argument);
  c.height = 2;
  c.width = 4;
  EXPECT_THROW(WriteCameraPicture(c, "/no/such/folder/x.png"), PictureError);
}

}  // namespace
}  // namespace pickplace::drivers
