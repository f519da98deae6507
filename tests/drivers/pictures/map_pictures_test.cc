#include "drivers/pictures/map_pictures.h"

#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "drivers/pictures/cloud_image.h"
#include "drivers/sim/simulated_pr2.h"
#include "tests/drivers/sim/sim_test_util.h"

namespace pickplace::drivers {
namespace {

namespace fs = std::filesystem;

// The swap scene's collision map built from the simulator's ground truth: the true solids as
// known objects, the stereo and laser clouds for layers 2 and 3.
struct TruthMap {
  worldmodel::CollisionMap map;
  std::vector<Eigen::Vector3d> stereo;
  std::vector<worldmodel::Rgb> colours;
};

TruthMap BuildTruthMap() {
  sim::SensorSimParams p;
  p.laser.scans = 40;
  sim::SimulatedPr2 robot(sim::SwapScene(), p, 3);
  const Eigen::Isometry3d X_base_world = robot.BasePose().inverse();
  TruthMap t;
  std::vector<worldmodel::KnownObject> known;
  for (const auto& s : robot.raycaster().solids()) {
    known.push_back({s.id,
                     s.kind == worldmodel::SolidKind::kObject ? worldmodel::KnownKind::kObject
                                                              : worldmodel::KnownKind::kCabinet,
                     worldmodel::TransformShape(s.shape, X_base_world), s.movable});
  }
  t.map.SetKnownObjects(known);
  const auto stereo = robot.CaptureStereo().cloud;
  for (std::size_t i = 0; i < stereo.size(); ++i) {
    if (!stereo.points[i].allFinite()) continue;
    t.stereo.push_back(stereo.PointInBase(i));
    t.colours.push_back(stereo.colours[i]);
  }
  t.map.SetStereoPoints(t.stereo);
  const auto laser = robot.CaptureLaserSweep().cloud;
  std::vector<Eigen::Vector3d> lp;
  for (std::size_t i = 0; i < laser.size(); ++i) lp.push_back(laser.PointInBase(i));
  t.map.SetLaserPoints(lp, laser.X_base_sensor.translation());
  return t;
}

std::size_t CountPixels(const cv::Mat& img, const cv::Vec3b& bgr, int tol) {
  std::size_t n = 0;
  for (int v = 0; v < img.rows; ++v) {
    for (int u = 0; u < img.cols; ++u) {
      const cv::Vec3b c = img.at<cv::Vec3b>(v, u);
      if (std::abs(c[0] - bgr[0]) <= tol && std::abs(c[1] - bgr[1]) <= tol &&
          std::abs(c[2] - bgr[2]) <= tol) {
        ++n;
      }
    }
  }
  return n;
}

TEST(MapPicturesTest, CollisionMapPictureShowsAllThreeLayersInTheirColours) {
  const TruthMap t = BuildTruthMap();
  ASSERT_GT(t.map.laser_cell_count(), 100u);
  ASSERT_GT(t.map.stereo_voxel_count(), 10u);
  const std::string path = (fs::temp_directory_path() / "map_pictures_test_map.png").string();
  // Kept after the test for a look: /tmp/map_pictures_test_map.png.
  WriteCollisionMapPicture(t.map, ViewFromRobotSide({0.8, -0.15, 0.7}), path);
  const cv::Mat img = cv::imread(path);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 960);
  EXPECT_EQ(img.rows, 720);
  EXPECT_GT(CountPixels(img, cv::Vec3b(60, 170, 40), 2), 20000u);  // known objects
  EXPECT_GT(CountPixels(img, cv::Vec3b(200, 40, 210), 2), 2000u);  // laser only
  EXPECT_GT(CountPixels(img, cv::Vec3b(150, 150, 150), 2), 20u);   // stray stereo points
}

TEST(MapPicturesTest, KnownObjectsPictureDrawsTheStereoCloudAndObjectEdges) {
  const TruthMap t = BuildTruthMap();
  const std::string path = (fs::temp_directory_path() / "map_pictures_test_known.png").string();
  WriteKnownObjectsPicture(t.map.known_objects(), t.stereo, t.colours,
                           ViewFromRobotSide({0.8, -0.15, 0.7}), path);
  const cv::Mat img = cv::imread(path);
  ASSERT_FALSE(img.empty());
  EXPECT_GT(CountPixels(img, cv::Vec3b(20, 110, 10), 40), 2000u);  // edges
  // The blue box's points (BGR: strong blue).
  std::size_t blue = 0;
  for (int v = 0; v < img.rows; ++v) {
    for (int u = 0; u < img.cols; ++u) {
      const cv::Vec3b c = img.at<cv::Vec3b>(v, u);
      blue += c[0] > 120 && c[2] < 60;
    }
  }
  EXPECT_GT(blue, 500u);
}

TEST(MapPicturesTest, UnwritablePathsThrow) {
  const TruthMap t = BuildTruthMap();
  EXPECT_THROW(WriteCollisionMapPicture(t.map, PictureView{}, "/no/such/folder/a.png"),
               PictureError);
}

}  // namespace
}  // namespace pickplace::drivers
