#include "drivers/pictures/cloud_image.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace pickplace::drivers {

void WriteCameraPicture(const worldmodel::PointCloud& cloud, const std::string& path) {
  cloud.Validate();
  if (!cloud.organized()) {
    throw std::invalid_argument(path + ": a camera picture needs an organized cloud");
  }
  const int w = static_cast<int>(cloud.width), h = static_cast<int>(cloud.height);
  cv::Mat image(h, 2 * w, CV_8UC3, cv::Scalar(0, 0, 0));
  std::vector<float> depths;
  for (const auto& p : cloud.points) {
    if (p.allFinite()) depths.push_back(p.z());
  }
  float near = 0, far = 1;
  if (!depths.empty()) {
    // Robust range: 2nd to 98th percentile, so a few far floor points do not wash it out.
    std::sort(depths.begin(), depths.end());
    near = depths[depths.size() / 50];
    far = std::max(near + 1e-3f, depths[depths.size() - 1 - depths.size() / 50]);
  }
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      const auto& p = cloud.points[i];
      if (!p.allFinite()) continue;
      if (cloud.has_colours()) {
        const auto c = cloud.colours[i];
        image.at<cv::Vec3b>(v, u) = cv::Vec3b(c.b, c.g, c.r);
      } else {
        image.at<cv::Vec3b>(v, u) = cv::Vec3b(200, 200, 200);
      }
      const float t = std::clamp((p.z() - near) / (far - near), 0.0f, 1.0f);
      const auto level = static_cast<unsigned char>(std::lround(255.0f * (1.0f - 0.85f * t)));
      image.at<cv::Vec3b>(v, w + u) = cv::Vec3b(level, level, level);
    }
  }
  bool ok = false;
  try {
    ok = cv::imwrite(path, image);
  } catch (const cv::Exception& e) {
    throw PictureError(path + ": cannot write picture: " + e.what());
  }
  if (!ok) throw PictureError(path + ": cannot write picture (is the folder writable?)");
}

}  // namespace pickplace::drivers
