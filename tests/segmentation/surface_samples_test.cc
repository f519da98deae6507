#include "segmentation/surface_samples.h"

#include <cmath>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

namespace pickplace::segmentation {
namespace {

using worldmodel::PointCloud;

constexpr double kFocal = 525.0;

// A pinhole camera (640 x 480, 525 px) looking at the plane n . p = d (sensor frame, d > 0 in
// front): each pixel's ray meets the plane, or NaN when it does not.
PointCloud PlaneCloud(const Eigen::Vector3d& n, double d, int width = 640, int height = 480) {
  PointCloud c;
  c.width = width;
  c.height = height;
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const Eigen::Vector3d ray((u - 0.5 * width) / kFocal, (v - 0.5 * height) / kFocal, 1.0);
      const double t = d / n.dot(ray);
      if (t > 0.0 && t < 10.0) {
        c.points.push_back((t * ray).cast<float>());
      } else {
        c.points.emplace_back(NAN, NAN, NAN);
      }
    }
  }
  return c;
}

double AngleDeg(const Eigen::Vector3f& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.cast<double>().normalized().dot(b.normalized()), -1.0, 1.0)) *
         180.0 / M_PI;
}

TEST(SurfaceSamplesTest, OrganizedPlaneGivesItsNormalTowardsTheSensor) {
  // A table-like plane seen obliquely: normal (0, -0.8, -0.6) faces the sensor at the origin.
  const Eigen::Vector3d n(0.0, -0.8, -0.6);
  const PointCloud cloud = PlaneCloud(-n, 0.9);
  const SurfaceSamples s = SampleSurface(cloud, SamplingParams{});
  EXPECT_TRUE(s.organized);
  EXPECT_EQ(s.grid_width, 320);
  EXPECT_EQ(s.grid_height, 240);
  EXPECT_NEAR(s.spacing_per_m, 2.0 / kFocal, 0.15 * 2.0 / kFocal);  // pixel pitch x stride
  std::size_t valid = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (!s.valid[k]) continue;
    ++valid;
    ASSERT_TRUE(s.normal[k].allFinite()) << k;
    EXPECT_LT(AngleDeg(s.normal[k], n), 1.0) << k;
    EXPECT_NEAR(-n.dot(s.position[k].cast<double>()), 0.9, 1e-4);
    EXPECT_NEAR(s.range[k], s.position[k].norm(), 1e-5);
  }
  EXPECT_GT(valid, 0.9 * s.size());
  // Every finite input point maps to the sample of its 2 x 2 block.
  for (std::size_t i = 0; i < cloud.size(); i += 97) {
    const int r = static_cast<int>(i / 640), c = static_cast<int>(i % 640);
    if (cloud.points[i].allFinite()) {
      EXPECT_EQ(s.sample_of_point[i], (r / 2) * 320 + c / 2);
    } else {
      EXPECT_EQ(s.sample_of_point[i], -1);
    }
  }
  // On one smooth surface every pair of valid grid neighbours is an edge.
  std::size_t neighbours = 0;
  for (int r = 0; r < 240; ++r) {
    for (int c = 0; c < 320; ++c) {
      const std::size_t k = static_cast<std::size_t>(r) * 320 + c;
      if (!s.valid[k]) continue;
      if (c + 1 < 320 && s.valid[k + 1]) ++neighbours;
      if (r + 1 < 240 && s.valid[k + 320]) ++neighbours;
    }
  }
  EXPECT_EQ(s.edges.size(), neighbours);
}

TEST(SurfaceSamplesTest, DepthDiscontinuitiesCutTheGraphAndNormalsDoNotMix) {
  // Left half at 1 m, right half at 1.5 m, both facing the sensor.
  PointCloud cloud = PlaneCloud(Eigen::Vector3d::UnitZ(), 1.0);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (i % 640 >= 321) cloud.points[i] *= 1.5f;  // column 321 on: the far plane
  }
  const SurfaceSamples s = SampleSurface(cloud, SamplingParams{});
  for (const auto& e : s.edges) {
    const bool far_a = s.position[e[0]].z() > 1.25f, far_b = s.position[e[1]].z() > 1.25f;
    EXPECT_EQ(far_a, far_b) << "edge across the discontinuity";
  }
  for (std::size_t k = 0; k < s.size(); ++k) {
    ASSERT_TRUE(s.valid[k]);
    EXPECT_LT(AngleDeg(s.normal[k], -Eigen::Vector3d::UnitZ()), 1.0) << k;
  }
  // Block column 160 holds pixel columns 320 (near) and 321 (far): it takes the near surface.
  EXPECT_NEAR(s.position[100 * 320 + 160].z(), 1.0f, 1e-4f);
  EXPECT_EQ(s.point_count[100 * 320 + 160], 2u);
  EXPECT_EQ(s.point_count[100 * 320 + 159], 4u);
}

TEST(SurfaceSamplesTest, UnorganizedCloudUsesVoxelsAndKdTreeNormals) {
  // Points on the plane z = 1 + 0.5 x, shuffled, no particular order.
  PointCloud cloud;
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-0.2f, 0.2f);
  for (int i = 0; i < 20000; ++i) {
    const float x = u(rng), y = u(rng);
    cloud.points.emplace_back(x, y, 1.0f + 0.5f * x);
  }
  cloud.width = static_cast<std::uint32_t>(cloud.points.size());
  SamplingParams params;
  const SurfaceSamples s = SampleSurface(cloud, params);
  EXPECT_FALSE(s.organized);
  ASSERT_GT(s.size(), 1000u);
  const Eigen::Vector3d n = Eigen::Vector3d(0.5, 0.0, -1.0).normalized();  // towards the origin
  std::size_t with_normal = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (!s.normal[k].allFinite()) continue;
    ++with_normal;
    EXPECT_LT(AngleDeg(s.normal[k], n), 3.0);
  }
  EXPECT_GT(with_normal, 0.95 * s.size());
  const double diagonal = std::sqrt(3.0) * params.voxel_size_m;
  for (std::size_t i = 0; i < cloud.size(); i += 13) {
    const std::int32_t k = s.sample_of_point[i];
    ASSERT_GE(k, 0);
    EXPECT_LE((s.position[k] - cloud.points[i]).norm(), diagonal + 1e-6);
  }
  for (const auto& e : s.edges) {
    EXPECT_LT(e[0], e[1]);
    EXPECT_LE((s.position[e[0]] - s.position[e[1]]).norm(), 1.8 * params.voxel_size_m + 1e-6);
  }
  EXPECT_GT(s.edges.size(), 2 * s.size());
}

TEST(SurfaceSamplesTest, EmptyAndAllNanClouds) {
  const SurfaceSamples empty = SampleSurface(PointCloud{}, SamplingParams{});
  EXPECT_EQ(empty.size(), 0u);
  PointCloud nan;
  nan.width = 8;
  nan.height = 6;
  nan.points.assign(48, Eigen::Vector3f::Constant(NAN));
  const SurfaceSamples s = SampleSurface(nan, SamplingParams{});
  EXPECT_EQ(s.size(), 12u);
  for (auto v : s.valid) EXPECT_EQ(v, 0);
  EXPECT_TRUE(s.edges.empty());
  PointCloud unorganized_nan;
  unorganized_nan.width = 5;
  unorganized_nan.points.assign(5, Eigen::Vector3f::Constant(NAN));
  EXPECT_EQ(SampleSurface(unorganized_nan, SamplingParams{}).size(), 0u);
}

TEST(SurfaceSamplesTest, RejectsInconsistentCloudsAndBadParameters) {
  PointCloud bad;
  bad.width = 3;
  bad.height = 2;
  bad.points.assign(5, Eigen::Vector3f::Zero());
  EXPECT_THROW(SampleSurface(bad, SamplingParams{}), std::invalid_argument);
  const PointCloud good = PlaneCloud(Eigen::Vector3d::UnitZ(), 1.0, 16, 12);
  SamplingParams p;
  p.grid_stride = 0;
  EXPECT_THROW(SampleSurface(good, p), std::invalid_argument);
  p = SamplingParams{};
  p.voxel_size_m = -1.0;
  EXPECT_THROW(SampleSurface(good, p), std::invalid_argument);
  p = SamplingParams{};
  p.noise.sigma_at_1m_m = NAN;
  EXPECT_THROW(SampleSurface(good, p), std::invalid_argument);
}

TEST(NoiseModelTest, GrowsWithTheSquareOfTheRange) {
  const NoiseModel noise;
  EXPECT_DOUBLE_EQ(noise.Sigma(2.0), 4.0 * noise.Sigma(1.0));
  SurfaceSamples s;
  s.organized = true;
  s.spacing_per_m = 0.004;
  EXPECT_DOUBLE_EQ(s.Spacing(1.5), 0.006);
  EXPECT_DOUBLE_EQ(s.MaxJump(1.0, noise), noise.max_jump_spacings * 0.004 + 3 * noise.Sigma(1.0));
}

}  // namespace
}  // namespace pickplace::segmentation
