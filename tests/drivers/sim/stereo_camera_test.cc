#include "drivers/sim/stereo_camera.h"

#include <cmath>

#include <gtest/gtest.h>

#include "drivers/sim/simulated_pr2.h"
#include "tests/drivers/sim/sim_test_util.h"
#include "worldmodel/pose.h"

namespace pickplace::drivers::sim {
namespace {

using worldmodel::MakePose;

class SwapStereoTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    robot_ = new SimulatedPr2(SwapScene(), SensorSimParams{}, 5);
    frame_ = new SimulatedCloud(robot_->CaptureStereo());
  }
  static void TearDownTestSuite() {
    delete frame_;
    delete robot_;
  }
  static Eigen::Vector3d World(std::size_t i) {
    return robot_->BasePose() * frame_->cloud.PointInBase(i);
  }
  static int SolidIndex(const std::string& id) {
    const auto& s = robot_->raycaster().solids();
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (s[i].id == id) return static_cast<int>(i);
    }
    return -100;
  }
  static SimulatedPr2* robot_;
  static SimulatedCloud* frame_;
};
SimulatedPr2* SwapStereoTest::robot_ = nullptr;
SimulatedCloud* SwapStereoTest::frame_ = nullptr;

TEST_F(SwapStereoTest, IsAnOrganizedColouredCloudInTheOpticalFrame) {
  const auto& c = frame_->cloud;
  EXPECT_EQ(c.width, 640u);
  EXPECT_EQ(c.height, 480u);
  EXPECT_EQ(c.size(), 640u * 480u);
  EXPECT_TRUE(c.has_colours());
  EXPECT_EQ(c.frame_id, "narrow_stereo_optical_frame");
  EXPECT_TRUE(c.X_base_sensor.isApprox(robot_->StereoPose(), 1e-12));
  const std::size_t finite = c.CountFinite();
  EXPECT_GT(finite, c.size() / 2);
  EXPECT_LT(finite, c.size());  // holes and shadows exist
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c.points[i].allFinite()) {
      EXPECT_GT(c.points[i].z(), 0.29f);  // in front of the camera
    }
  }
}

TEST_F(SwapStereoTest, EveryPointLiesOnATrueSurfaceWithinFiveSigma) {
  const auto& c = frame_->cloud;
  const auto& solids = robot_->raycaster().solids();
  std::size_t checked = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!c.points[i].allFinite() || frame_->truth_stray[i]) continue;
    const double d = DistanceToSurface(solids, World(i), robot_->params().floor_half_size_m);
    ASSERT_LE(d, 5.0 * frame_->noise_sigma_m[i] + 1e-5) << "pixel " << i;
    ++checked;
  }
  EXPECT_GT(checked, 100000u);
}

TEST_F(SwapStereoTest, DepthNoiseHasTheModelledSpread) {
  // Residual along the ray against the noiseless hit, normalised by the modelled sigma.
  const auto& c = frame_->cloud;
  const Eigen::Isometry3d X_world_optical = robot_->BasePose() * robot_->StereoPose();
  double sum2 = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < c.size(); i += 7) {
    if (!c.points[i].allFinite() || frame_->truth_stray[i]) continue;
    const Eigen::Vector3d dir =
        (X_world_optical.linear() * c.points[i].cast<double>()).normalized();
    const auto hit = robot_->raycaster().Cast(X_world_optical.translation(), dir, 10.0);
    ASSERT_TRUE(hit.has_value());
    const double residual = c.points[i].cast<double>().norm() - hit->range_m;
    sum2 += std::pow(residual / frame_->noise_sigma_m[i], 2);
    ++n;
  }
  const double rms = std::sqrt(sum2 / n);
  EXPECT_GT(rms, 0.9);
  EXPECT_LT(rms, 1.1);
}

TEST_F(SwapStereoTest, StrayPointsFloatJustAboveTheTableTop) {
  const auto& c = frame_->cloud;
  const int table = SolidIndex("table_top");
  const double top = robot_->scene().table.TopHeight();
  std::size_t strays = 0, table_points = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!c.points[i].allFinite()) continue;
    if (frame_->truth_solid[i] == table) ++table_points;
    if (!frame_->truth_stray[i]) continue;
    ++strays;
    EXPECT_EQ(frame_->truth_solid[i], table);
    const double h = World(i).z() - top;
    EXPECT_GT(h, 0.005 - 1e-3);
    EXPECT_LT(h, 0.025 + 1e-3);
  }
  EXPECT_GT(strays, 0u);
  EXPECT_LT(strays, table_points / 50);
}

TEST_F(SwapStereoTest, SeesBothObjectsAndTheCabinetInterior) {
  const auto& c = frame_->cloud;
  const int can = SolidIndex("thing0"), box = SolidIndex("thing1");
  std::size_t can_points = 0, box_points = 0, interior = 0;
  const auto& cab = *robot_->scene().cabinet;
  // The bottom compartment, 5 mm inside its walls, table and shelf.
  const worldmodel::OrientedBox compartment(
      cab.X_world_cabinet * MakePose(0, 0, 0.12),
      {cab.outer_size.x() / 2 - 0.005, cab.outer_size.y() / 2 - cab.wall_thickness_m - 0.005,
       0.12 - 0.005});
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!c.points[i].allFinite()) continue;
    can_points += frame_->truth_solid[i] == can;
    box_points += frame_->truth_solid[i] == box;
    interior += compartment.Contains(World(i)) ? 1 : 0;
  }
  EXPECT_GT(can_points, 300u);
  EXPECT_GT(box_points, 1000u);
  EXPECT_GT(interior, 5000u);
}

TEST_F(SwapStereoTest, ObjectsKeepTheirColours) {
  const auto& c = frame_->cloud;
  const int box = SolidIndex("thing1"), can = SolidIndex("thing0");
  double blue = 0, red = 0;
  std::size_t nb = 0, nr = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (frame_->truth_solid[i] == box) {
      blue += c.colours[i].b - c.colours[i].r;
      ++nb;
    }
    if (frame_->truth_solid[i] == can) {
      red += c.colours[i].r - c.colours[i].b;
      ++nr;
    }
  }
  ASSERT_GT(nb, 0u);
  ASSERT_GT(nr, 0u);
  EXPECT_GT(blue / nb, 60.0);
  EXPECT_GT(red / nr, 60.0);
}

TEST(StereoCameraTest, DeterministicForASeedAndIndependentOfThreads) {
  const worldmodel::Scene scene = SwapScene();
  Raycaster rc(worldmodel::SceneSolids(scene));
  const Eigen::Isometry3d X_base = worldmodel::BaseLinkPose(scene.robot);
  const Eigen::Isometry3d X_opt = worldmodel::NarrowStereoOpticalPose(0.02, -0.2, 0.6);
  StereoParams one, two;
  one.threads = 1;
  two.threads = 2;
  const auto a = SimulateStereo(rc, X_base * X_opt, X_opt, 0, one, 9);
  const auto b = SimulateStereo(rc, X_base * X_opt, X_opt, 0, two, 9);
  const auto other = SimulateStereo(rc, X_base * X_opt, X_opt, 0, two, 10);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.cloud.size(); ++i) {
    const bool fa = a.cloud.points[i].allFinite(), fb = b.cloud.points[i].allFinite();
    ASSERT_EQ(fa, fb) << i;
    if (fa) {
      ASSERT_EQ(a.cloud.points[i], b.cloud.points[i]) << i;
      if (other.cloud.points[i].allFinite() && other.cloud.points[i] != a.cloud.points[i]) ++differ;
    }
  }
  EXPECT_GT(differ, a.cloud.CountFinite() / 2);
}

TEST(StereoCameraTest, GrazingSurfacesLeaveHolesAndFacingSurfacesDoNot) {
  // A wall 1 m ahead of the camera: facing it, every pixel matches; tilted to 87 degrees, none do.
  const Eigen::Isometry3d X_world_optical = MakePose(0, 0, 0);  // looking along +z
  StereoParams p;
  p.intrinsics.width = 64;
  p.intrinsics.height = 48;
  p.intrinsics.cx = 31.5;
  p.intrinsics.cy = 23.5;
  p.intrinsics.focal_px = 77.25;
  p.require_right_camera = false;
  p.stray_fraction = 0;
  const worldmodel::Solid facing{"wall",
                                 worldmodel::SolidKind::kObject,
                                 worldmodel::OrientedBox(MakePose(0, 0, 1.05), {5, 5, 0.05}),
                                 {},
                                 false};
  Raycaster facing_rc({facing}, false);
  const auto f = SimulateStereo(facing_rc, X_world_optical, X_world_optical, -1, p, 1);
  EXPECT_EQ(f.cloud.CountFinite(), f.cloud.size());
  const worldmodel::Solid grazing{
      "wall",
      worldmodel::SolidKind::kObject,
      worldmodel::OrientedBox(MakePose(0, 0, 1.0, 0, 87.0 * M_PI / 180.0, 0), {5, 5, 0.01}),
      {},
      false};
  Raycaster grazing_rc({grazing}, false);
  p.intrinsics.focal_px = 2000;  // a narrow view: every ray meets the wall at about 87 degrees
  const auto g = SimulateStereo(grazing_rc, X_world_optical, X_world_optical, -1, p, 1);
  std::size_t hit_wall = 0;
  for (std::size_t i = 0; i < g.cloud.size(); ++i) {
    const Eigen::Vector3d d((i % 64 - 31.5) / 2000.0, (i / 64 - 23.5) / 2000.0, 1.0);
    hit_wall += grazing_rc.Cast({0, 0, 0}, d.normalized(), 3.0).has_value();
  }
  EXPECT_EQ(hit_wall, g.cloud.size());
  EXPECT_EQ(g.cloud.CountFinite(), 0u);
}

}  // namespace
}  // namespace pickplace::drivers::sim
