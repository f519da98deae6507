#include "drivers/sim/execution_animation.h"

#include <cmath>
#include <limits>
#include <map>

#include <opencv2/imgproc.hpp>

#include "drivers/sim/gif_writer.h"
#include "worldmodel/collision_map.h"
#include "worldmodel/robot/pr2_arm.h"

namespace pickplace::drivers::sim {
namespace {

constexpr double kSpacingM = 0.005;  // surface sampling of the solids

cv::Vec3b Bgr(const worldmodel::Rgb& c, double shade = 1.0) {
  auto s = [&](int v) { return static_cast<unsigned char>(std::clamp(v * shade, 0.0, 255.0)); };
  return cv::Vec3b(s(c.b), s(c.g), s(c.r));
}

// Edge points of a solid (box edges, cylinder rims), every `step_m`.
std::vector<Eigen::Vector3d> EdgePoints(const worldmodel::Shape& shape, double step_m) {
  std::vector<Eigen::Vector3d> out;
  auto segment = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step_m)));
    for (int i = 0; i <= n; ++i) out.push_back(a + (b - a) * (static_cast<double>(i) / n));
  };
  if (const auto* box = std::get_if<worldmodel::OrientedBox>(&shape)) {
    const auto c = box->Corners();
    for (int i = 0; i < 8; ++i) {
      for (int k = 0; k < 3; ++k) {
        const int j = i ^ (1 << k);
        if (j > i) segment(c[i], c[j]);
      }
    }
    return out;
  }
  const auto& cyl = std::get<worldmodel::Cylinder>(shape);
  const int n = 48;
  for (double z : {-0.5 * cyl.height(), 0.5 * cyl.height()}) {
    for (int i = 0; i < n; ++i) {
      const double a0 = 2 * M_PI * i / n, a1 = 2 * M_PI * (i + 1) / n;
      segment(
          cyl.pose() * Eigen::Vector3d(cyl.radius() * std::cos(a0), cyl.radius() * std::sin(a0), z),
          cyl.pose() *
              Eigen::Vector3d(cyl.radius() * std::cos(a1), cyl.radius() * std::sin(a1), z));
    }
  }
  return out;
}

}  // namespace

struct ExecutionAnimation::Impl {
  PictureView view;
  Eigen::Isometry3d X_camera_base;
  double f = 0;
  GifWriter gif;
  cv::Mat image;
  cv::Mat depth;

  Impl(const std::string& path, const PictureView& v, int delay_cs)
      : view(v),
        X_camera_base(v.X_base_camera.inverse()),
        f(0.5 * v.width / std::tan(0.5 * v.horizontal_fov_rad)),
        gif(path, v.width, v.height, delay_cs) {}

  void Clear() {
    image = cv::Mat(view.height, view.width, CV_8UC3, cv::Scalar(250, 250, 250));
    depth = cv::Mat(view.height, view.width, CV_32F,
                    cv::Scalar(std::numeric_limits<float>::infinity()));
  }

  void Splat(const Eigen::Vector3d& p_base, double size_m, const cv::Vec3b& bgr,
             double bias_m = 0.0) {
    const Eigen::Vector3d p = X_camera_base * p_base;
    if (p.z() < 0.05) return;
    const double u = 0.5 * view.width + f * p.x() / p.z();
    const double v = 0.5 * view.height + f * p.y() / p.z();
    const int r = std::max(0, static_cast<int>(std::lround(0.5 * f * size_m / p.z())));
    const int u0 = static_cast<int>(std::lround(u)), v0 = static_cast<int>(std::lround(v));
    const float z = static_cast<float>(p.z() + bias_m);
    for (int y = v0 - r; y <= v0 + r; ++y) {
      for (int x = u0 - r; x <= u0 + r; ++x) {
        if (x < 0 || y < 0 || x >= view.width || y >= view.height) continue;
        float& d = depth.at<float>(y, x);
        if (z < d) {
          d = z;
          image.at<cv::Vec3b>(y, x) = bgr;
        }
      }
    }
  }

  void Solid(const worldmodel::Shape& shape_base, const worldmodel::Rgb& colour) {
    // A little shading by height keeps faces apart without normals.
    for (const auto& p : worldmodel::SampleShapeSurface(shape_base, kSpacingM)) {
      Splat(p, kSpacingM * 1.3, Bgr(colour));
    }
    for (const auto& p : EdgePoints(shape_base, 0.003)) {
      Splat(p, 0.003, Bgr(colour, 0.45), -0.004);
    }
  }
};

ExecutionAnimation::ExecutionAnimation(const std::string& gif_path, const PictureView& view,
                                       int delay_cs)
    : impl_(std::make_unique<Impl>(gif_path, view, delay_cs)) {}

ExecutionAnimation::~ExecutionAnimation() = default;

int ExecutionAnimation::frames() const { return impl_->gif.frames(); }

void ExecutionAnimation::Finish() { impl_->gif.Finish(); }

void ExecutionAnimation::AddFrame(const worldmodel::Scene& truth, const std::string& caption) {
  Impl& d = *impl_;
  d.Clear();
  const Eigen::Isometry3d X_base_world = worldmodel::BaseLinkPose(truth.robot).inverse();
  for (const auto& solid : worldmodel::SceneSolids(truth)) {
    if (solid.id.rfind("table_leg", 0) == 0) continue;  // below the view's interest
    d.Solid(worldmodel::TransformShape(solid.shape, X_base_world), solid.colour);
  }
  for (const auto& region : truth.regions) {
    const worldmodel::Rgb c = region.kind == worldmodel::RegionKind::kGoal
                                  ? worldmodel::Rgb{230, 140, 20}
                                  : worldmodel::Rgb{120, 120, 200};
    const worldmodel::Shape box = worldmodel::TransformShape(region.box, X_base_world);
    for (const auto& p : EdgePoints(box, 0.004)) d.Splat(p, 0.002, Bgr(c), -0.01);
  }
  worldmodel::RobotCollisionParams arm{0.0, truth.robot.right_gripper_m};
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (const auto& s :
       worldmodel::RightArmSpheres(truth.robot.torso_m, truth.robot.right_arm, arm)) {
    const worldmodel::Rgb c = s.link == worldmodel::kGripperFingerLink
                                  ? worldmodel::Rgb{60, 60, 60}
                                  : worldmodel::Rgb{150, 155, 165};
    // Dense enough for a closed surface: about one point per 8 mm square.
    const int points = std::clamp(
        static_cast<int>(4 * M_PI * s.radius_m * s.radius_m / (0.008 * 0.008)), 60, 8000);
    for (int i = 0; i < points; ++i) {
      const double z = 1.0 - 2.0 * (i + 0.5) / points;
      const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
      const Eigen::Vector3d n(rho * std::cos(golden * i), rho * std::sin(golden * i), z);
      d.Splat(s.centre + s.radius_m * n, 0.012, Bgr(c, 0.75 + 0.25 * n.z()));
    }
  }
  cv::rectangle(d.image, cv::Rect(0, 0, d.view.width, 26), cv::Scalar(255, 255, 255), cv::FILLED);
  cv::putText(d.image, caption, cv::Point(8, 18), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(d.view.width) * d.view.height * 3);
  for (int y = 0; y < d.view.height; ++y) {
    for (int x = 0; x < d.view.width; ++x) {
      const cv::Vec3b& p = d.image.at<cv::Vec3b>(y, x);
      const std::size_t i = 3 * (static_cast<std::size_t>(y) * d.view.width + x);
      rgb[i] = p[2];
      rgb[i + 1] = p[1];
      rgb[i + 2] = p[0];
    }
  }
  d.gif.AddFrame(rgb);
}

}  // namespace pickplace::drivers::sim
