#include "drivers/pictures/map_pictures.h"

#include <cmath>
#include <limits>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "drivers/pictures/cloud_image.h"

namespace pickplace::drivers {
namespace {

using worldmodel::CollisionLayer;

/// A z-buffered point splatter.
class Canvas {
 public:
  explicit Canvas(const PictureView& view)
      : view_(view),
        X_camera_base_(view.X_base_camera.inverse()),
        f_(0.5 * view.width / std::tan(0.5 * view.horizontal_fov_rad)),
        image_(view.height, view.width, CV_8UC3, cv::Scalar(255, 255, 255)),
        depth_(view.height, view.width, CV_32F,
               cv::Scalar(std::numeric_limits<float>::infinity())) {}

  bool Project(const Eigen::Vector3d& p_base, cv::Point2d* uv, double* z) const {
    const Eigen::Vector3d p = X_camera_base_ * p_base;
    if (p.z() < 0.05) return false;
    *uv = cv::Point2d(0.5 * view_.width + f_ * p.x() / p.z(),
                      0.5 * view_.height + f_ * p.y() / p.z());
    *z = p.z();
    return true;
  }

  /// A square splat whose size follows the point's footprint `size_m` at its depth.
  void Splat(const Eigen::Vector3d& p_base, double size_m, const cv::Vec3b& bgr) {
    cv::Point2d uv;
    double z;
    if (!Project(p_base, &uv, &z)) return;
    const int r = std::max(0, static_cast<int>(std::lround(0.5 * f_ * size_m / z)));
    const int u0 = static_cast<int>(std::lround(uv.x)), v0 = static_cast<int>(std::lround(uv.y));
    for (int v = v0 - r; v <= v0 + r; ++v) {
      for (int u = u0 - r; u <= u0 + r; ++u) {
        if (u < 0 || v < 0 || u >= view_.width || v >= view_.height) continue;
        float& d = depth_.at<float>(v, u);
        if (z < d) {
          d = static_cast<float>(z);
          image_.at<cv::Vec3b>(v, u) = bgr;
        }
      }
    }
  }

  void Line(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const cv::Scalar& bgr) {
    cv::Point2d pa, pb;
    double za, zb;
    if (Project(a, &pa, &za) && Project(b, &pb, &zb)) cv::line(image_, pa, pb, bgr, 1, cv::LINE_AA);
  }

  void Text(const Eigen::Vector3d& at, const std::string& text, const cv::Scalar& bgr) {
    cv::Point2d uv;
    double z;
    if (Project(at, &uv, &z)) {
      cv::putText(image_, text, uv, cv::FONT_HERSHEY_SIMPLEX, 0.45, bgr, 1, cv::LINE_AA);
    }
  }

  void Legend(const std::vector<std::pair<std::string, cv::Vec3b>>& items) {
    int y = 22;
    for (const auto& [label, colour] : items) {
      cv::rectangle(image_, cv::Rect(12, y - 11, 14, 14),
                    cv::Scalar(colour[0], colour[1], colour[2]), cv::FILLED);
      cv::putText(image_, label, cv::Point(32, y), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                  cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
      y += 20;
    }
  }

  void Write(const std::string& path) const {
    bool ok = false;
    try {
      ok = cv::imwrite(path, image_);
    } catch (const cv::Exception& e) {
      throw PictureError(path + ": cannot write picture: " + e.what());
    }
    if (!ok) throw PictureError(path + ": cannot write picture (is the folder writable?)");
  }

 private:
  PictureView view_;
  Eigen::Isometry3d X_camera_base_;
  double f_;
  cv::Mat image_;
  cv::Mat depth_;
};

const cv::Vec3b kGreen(60, 170, 40);  // BGR
const cv::Vec3b kGrey(150, 150, 150);
const cv::Vec3b kMagenta(200, 40, 210);

void DrawEdges(Canvas& canvas, const worldmodel::Shape& shape, const cv::Scalar& bgr) {
  if (const auto* box = std::get_if<worldmodel::OrientedBox>(&shape)) {
    const auto c = box->Corners();
    for (int i = 0; i < 8; ++i) {
      for (int k = 0; k < 3; ++k) {
        const int j = i ^ (1 << k);
        if (j > i) canvas.Line(c[i], c[j], bgr);
      }
    }
    return;
  }
  const auto& cyl = std::get<worldmodel::Cylinder>(shape);
  const int n = 24;
  for (double z : {-0.5 * cyl.height(), 0.5 * cyl.height()}) {
    for (int i = 0; i < n; ++i) {
      const double a0 = 2 * M_PI * i / n, a1 = 2 * M_PI * (i + 1) / n;
      canvas.Line(
          cyl.pose() * Eigen::Vector3d(cyl.radius() * std::cos(a0), cyl.radius() * std::sin(a0), z),
          cyl.pose() * Eigen::Vector3d(cyl.radius() * std::cos(a1), cyl.radius() * std::sin(a1), z),
          bgr);
    }
  }
}

}  // namespace

PictureView LookAtView(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();  // image right
  const Eigen::Vector3d y = z.cross(x);                                      // image down
  PictureView view;
  view.X_base_camera.linear().col(0) = x;
  view.X_base_camera.linear().col(1) = y;
  view.X_base_camera.linear().col(2) = z;
  view.X_base_camera.translation() = eye;
  return view;
}

PictureView ViewFromRobotSide(const Eigen::Vector3d& target, double distance_m,
                              double elevation_rad) {
  // Behind the target along -x of base_link, raised: the robot's own point of view, pulled back.
  const Eigen::Vector3d eye = target + distance_m * Eigen::Vector3d(-std::cos(elevation_rad),
                                                                    0.25 * std::cos(elevation_rad),
                                                                    std::sin(elevation_rad));
  return LookAtView(eye, target);
}

void WriteCollisionMapPicture(const worldmodel::CollisionMap& map, const PictureView& view,
                              const std::string& path) {
  Canvas canvas(view);
  const auto& p = map.params();
  for (const auto& d : map.DumpPoints(0.004)) {
    switch (d.layer) {
      case CollisionLayer::kKnownObjects:
        canvas.Splat(d.p_base, 0.004, kGreen);
        break;
      case CollisionLayer::kStereoPoints:
        canvas.Splat(d.p_base, p.stereo_voxel_m, kGrey);
        break;
      case CollisionLayer::kLaserPoints:
        canvas.Splat(d.p_base, p.laser_resolution_m, kMagenta);
        break;
    }
  }
  canvas.Legend({{"known objects", kGreen}, {"stereo points", kGrey}, {"laser points", kMagenta}});
  canvas.Write(path);
}

void WriteKnownObjectsPicture(const std::vector<worldmodel::KnownObject>& objects,
                              const std::vector<Eigen::Vector3d>& stereo,
                              const std::vector<worldmodel::Rgb>& colours, const PictureView& view,
                              const std::string& path) {
  Canvas canvas(view);
  for (std::size_t i = 0; i < stereo.size(); ++i) {
    if (!stereo[i].allFinite()) continue;
    const cv::Vec3b bgr =
        colours.empty() ? kGrey : cv::Vec3b(colours[i].b, colours[i].g, colours[i].r);
    canvas.Splat(stereo[i], 0.004, bgr);
  }
  for (const auto& o : objects) {
    DrawEdges(canvas, o.shape, cv::Scalar(20, 110, 10));
  }
  for (const auto& o : objects) {
    if (o.kind != worldmodel::KnownKind::kObject) continue;
    const Eigen::Vector3d top = worldmodel::Support(o.shape, Eigen::Vector3d::UnitZ());
    canvas.Text(Eigen::Vector3d(worldmodel::PoseOf(o.shape).translation().x(),
                                worldmodel::PoseOf(o.shape).translation().y(), top.z() + 0.02),
                o.id, cv::Scalar(20, 110, 10));
  }
  canvas.Legend({{"known objects", cv::Vec3b(20, 110, 10)}, {"stereo cloud", kGrey}});
  canvas.Write(path);
}

void WriteMotionPicture(const std::vector<worldmodel::KnownObject>& objects,
                        const std::vector<MotionPictureFrame>& frames,
                        const std::vector<Eigen::Vector3d>& tool_path,
                        const std::vector<std::pair<std::string, worldmodel::Rgb>>& legend,
                        const PictureView& view, const std::string& path) {
  Canvas canvas(view);
  // Known objects as a sparse dotted surface, so that the arm shows through the cabinet's walls.
  for (const auto& o : objects) {
    for (const auto& p : worldmodel::SampleShapeSurface(o.shape, 0.012))
      canvas.Splat(p, 0.003, kGreen);
  }
  // Sphere surfaces on a Fibonacci lattice, sparse enough to see through a little.
  constexpr int kSpherePoints = 60;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (const auto& f : frames) {
    const cv::Vec3b bgr(f.colour.b, f.colour.g, f.colour.r);
    for (const auto& [c, r] : f.spheres) {
      for (int i = 0; i < kSpherePoints; ++i) {
        const double z = 1.0 - 2.0 * (i + 0.5) / kSpherePoints;
        const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
        const Eigen::Vector3d d(rho * std::cos(golden * i), rho * std::sin(golden * i), z);
        canvas.Splat(c + r * d, 0.006, bgr);
      }
    }
    if (f.held) {
      for (const auto& p : worldmodel::SampleShapeSurface(*f.held, 0.006)) {
        canvas.Splat(p, 0.006, cv::Vec3b(40, 200, 230));
      }
    }
  }
  for (const auto& o : objects) {
    DrawEdges(canvas, o.shape, cv::Scalar(20, 90, 20));
    canvas.Text(o.shape.index() == 0 ? std::get<worldmodel::OrientedBox>(o.shape).center()
                                     : std::get<worldmodel::Cylinder>(o.shape).pose().translation(),
                o.id, cv::Scalar(20, 60, 20));
  }
  for (std::size_t i = 1; i < tool_path.size(); ++i) {
    canvas.Line(tool_path[i - 1], tool_path[i], cv::Scalar(30, 30, 30));
  }
  std::vector<std::pair<std::string, cv::Vec3b>> items = {{"known objects", kGreen}};
  for (const auto& [name, c] : legend) items.push_back({name, cv::Vec3b(c.b, c.g, c.r)});
  canvas.Legend(items);
  canvas.Write(path);
}

}  // namespace pickplace::drivers
