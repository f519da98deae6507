#include "pipeline/cloud_thinning.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace pickplace::pipeline {

std::size_t ThinCloud(const worldmodel::PointCloud& cloud, std::size_t max_points,
                      worldmodel::PointCloud& out) {
  if (max_points == 0) throw std::invalid_argument("ThinCloud: max_points must be positive");
  out.X_base_sensor = cloud.X_base_sensor;
  out.frame_id = cloud.frame_id;
  out.stamp_s = cloud.stamp_s;
  const bool colours = cloud.has_colours();
  out.points.clear();
  out.colours.clear();
  if (cloud.size() <= max_points) {
    out = cloud;
    return 1;
  }
  std::size_t k = 1;
  if (cloud.organized()) {
    const auto kept = [&](std::size_t step) {
      return ((cloud.width + step - 1) / step) * ((cloud.height + step - 1) / step);
    };
    k = static_cast<std::size_t>(std::ceil(std::sqrt(double(cloud.size()) / double(max_points))));
    while (kept(k) > max_points) ++k;
    out.width = static_cast<std::uint32_t>((cloud.width + k - 1) / k);
    out.height = static_cast<std::uint32_t>((cloud.height + k - 1) / k);
    out.points.reserve(kept(k));
    if (colours) out.colours.reserve(kept(k));
    for (std::size_t r = 0; r < cloud.height; r += k) {
      for (std::size_t c = 0; c < cloud.width; c += k) {
        const std::size_t i = r * cloud.width + c;
        out.points.push_back(cloud.points[i]);
        if (colours) out.colours.push_back(cloud.colours[i]);
      }
    }
  } else {
    k = (cloud.size() + max_points - 1) / max_points;
    out.height = 1;
    out.points.reserve(cloud.size() / k + 1);
    if (colours) out.colours.reserve(cloud.size() / k + 1);
    for (std::size_t i = 0; i < cloud.size(); i += k) {
      out.points.push_back(cloud.points[i]);
      if (colours) out.colours.push_back(cloud.colours[i]);
    }
    out.width = static_cast<std::uint32_t>(out.points.size());
  }
  return k;
}

worldmodel::PointCloud ResampleOrganized(const worldmodel::PointCloud& in, std::uint32_t width,
                                         std::uint32_t height) {
  in.Validate();
  if (!in.organized() || in.width < 2 || in.height < 2 || width == 0 || height == 0) {
    throw std::invalid_argument(
        "ResampleOrganized: needs an organized cloud of at least 2 x 2 and a non-zero size");
  }
  worldmodel::PointCloud out;
  out.width = width;
  out.height = height;
  out.X_base_sensor = in.X_base_sensor;
  out.frame_id = in.frame_id;
  out.points.resize(std::size_t{width} * height);
  if (in.has_colours()) out.colours.resize(out.points.size());
  const double sx = double(in.width) / width, sy = double(in.height) / height;
  for (std::uint32_t r = 0; r < height; ++r) {
    const double v = (r + 0.5) * sy - 0.5;
    const int r0 = std::max(0, std::min(int(in.height) - 2, int(std::floor(v))));
    const double fv = std::clamp(v - r0, 0.0, 1.0);
    for (std::uint32_t c = 0; c < width; ++c) {
      const double u = (c + 0.5) * sx - 0.5;
      const int c0 = std::max(0, std::min(int(in.width) - 2, int(std::floor(u))));
      const double fu = std::clamp(u - c0, 0.0, 1.0);
      const auto at = [&](int rr, int cc) { return std::size_t(rr) * in.width + cc; };
      const Eigen::Vector3f& a = in.points[at(r0, c0)];
      const Eigen::Vector3f& b = in.points[at(r0, c0 + 1)];
      const Eigen::Vector3f& d = in.points[at(r0 + 1, c0)];
      const Eigen::Vector3f& e = in.points[at(r0 + 1, c0 + 1)];
      const std::size_t nearest = at(r0 + (fv >= 0.5), c0 + (fu >= 0.5));
      const std::size_t o = std::size_t(r) * width + c;
      const bool smooth = a.allFinite() && b.allFinite() && d.allFinite() && e.allFinite() &&
                          (a - b).norm() < 0.02f && (a - d).norm() < 0.02f &&
                          (a - e).norm() < 0.02f;
      if (smooth) {
        const float wu = float(fu), wv = float(fv);
        out.points[o] = (1 - wv) * ((1 - wu) * a + wu * b) + wv * ((1 - wu) * d + wu * e);
      } else {
        out.points[o] = in.points[nearest];
      }
      if (in.has_colours()) out.colours[o] = in.colours[nearest];
    }
  }
  return out;
}

}  // namespace pickplace::pipeline
