#include "worldmodel/collision_map.h"

#include <cmath>
#include <filesystem>
#include <random>
#include <set>
#include <tuple>

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include "worldmodel/pose.h"

namespace pickplace::worldmodel {
namespace {

OrientedBox Box(double x, double y, double z, double hx, double hy, double hz) {
  return OrientedBox(MakePose(x, y, z), {hx, hy, hz});
}

// A table top (z = 0.75) with a can on it, as known objects.
std::vector<KnownObject> Known() {
  return {
      {"table", KnownKind::kTable, Box(1.0, 0, 0.735, 0.4, 0.6, 0.015), false},
      {"thing0", KnownKind::kObject, Cylinder(MakePose(0.9, -0.1, 0.7925), 0.033, 0.085), true},
  };
}

CollisionMap MapWithLayers() {
  CollisionMap map;
  map.SetKnownObjects(Known());
  std::vector<Eigen::Vector3d> stereo;
  // Points on the can (belong to it), a stray cluster above the table, and a book-like slab.
  for (int i = 0; i < 50; ++i) stereo.emplace_back(0.9 - 0.033, -0.1, 0.76 + 0.001 * i);
  stereo.emplace_back(1.105, 0.205, 0.765);  // a stray point 1.5 cm above the table
  for (double z = 0.8025; z < 1.0; z += 0.005) stereo.emplace_back(0.705, 0.305, z);
  map.SetStereoPoints(stereo);
  std::vector<Eigen::Vector3d> laser;
  for (double x = 0.2; x < 2.0; x += 0.01) laser.emplace_back(x, 0.5, 0.0);          // the floor
  for (double z = 0.8025; z < 1.0; z += 0.005) laser.emplace_back(0.705, 0.305, z);  // stereo too
  laser.emplace_back(0.9, -0.1, 0.8);                                                // on the can
  map.SetLaserPoints(laser, {0.05, 0, 1.0});
  return map;
}

TEST(CollisionMapTest, StereoPointsOfKnownObjectsStayOutOfLayerTwo) {
  const CollisionMap map = MapWithLayers();
  // 1 stray voxel + the slab's 0.2 m column of 1 cm voxels.
  EXPECT_EQ(map.stereo_voxel_count(), 1u + 20u);
  for (const auto& c : map.StereoVoxelCentres()) {
    for (const auto& k : map.known_objects()) EXPECT_GT(SignedDistance(k.shape, c), 0.01);
  }
}

TEST(CollisionMapTest, LaserLayerDropsCellsTheStereoOrAKnownObjectCovers) {
  const CollisionMap map = MapWithLayers();
  ASSERT_GT(map.laser_cell_count(), 50u);
  for (const auto& c : map.LaserCellCentres()) {
    EXPECT_LT(std::abs(c.z()), 0.02) << c.transpose();  // only the floor is left
  }
}

// The laser layer against a brute-force statement of its rule: a cell hit by a return stays
// unless a stereo voxel centre lies within half a laser cell plus a stereo voxel of its centre
// (max-norm), a known object lies within the laser margin of it, or enough of the sweep's rays
// (every return's, tested against the cell's cube) pass clean through it.
TEST(CollisionMapTest, LaserLayerMatchesBruteForceRule) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  const std::vector<KnownObject> known = Known();
  for (int trial = 0; trial < 5; ++trial) {
    CollisionMap map;
    map.SetKnownObjects(known);
    std::vector<Eigen::Vector3d> stereo, laser;
    for (int i = 0; i < 400; ++i) stereo.emplace_back(0.9 + u(rng), u(rng), 0.9 + u(rng));
    for (int i = 0; i < 3000; ++i) laser.emplace_back(0.9 + u(rng), u(rng), 0.9 + u(rng));
    map.SetStereoPoints(stereo);
    const Eigen::Vector3d origin(0.05, 0, 1.0);
    map.SetLaserPoints(laser, origin);

    const double res = map.params().laser_resolution_m, sv = map.params().stereo_voxel_m;
    int free_cells = 0;
    const auto stereo_centres = map.StereoVoxelCentres();
    std::set<std::tuple<long, long, long>> expected;
    std::set<std::tuple<long, long, long>> seen;
    for (const auto& p : laser) {
      const Eigen::Vector3d idx = (p / res).array().floor();
      if (!seen.emplace(long(idx.x()), long(idx.y()), long(idx.z())).second) continue;
      const Eigen::Vector3d c = (idx.array() + 0.5) * res;
      bool covered = false;
      for (const auto& v : stereo_centres) {
        covered = covered || ((v - c).cwiseAbs().array() <= 0.5 * res + sv + 1e-9).all();
      }
      for (const auto& k : known) {
        covered = covered || SignedDistance(k.shape, c) <= map.params().laser_known_margin_m;
      }
      // Free space: every return's ray from the origin, against the cell's cube.
      int hits = 0, through = 0;
      for (const auto& q : laser) {
        const Eigen::Vector3d dir = (q - origin).normalized();
        const double r = (q - origin).norm();
        double t0 = 0, t1 = 1e9;
        for (int a = 0; a < 3; ++a) {
          double ta = (c[a] - 0.5 * res - origin[a]) / dir[a];
          double tb = (c[a] + 0.5 * res - origin[a]) / dir[a];
          if (ta > tb) std::swap(ta, tb);
          t0 = std::max(t0, ta);
          t1 = std::min(t1, tb);
        }
        if (t0 > t1) continue;
        if (r >= t0 && r <= t1) ++hits;
        if (r > t1 + map.params().laser_free_margin_m) ++through;
      }
      if (through >= map.params().laser_free_min_rays &&
          through >= map.params().laser_free_ratio * hits) {
        covered = true;
        ++free_cells;
      }
      if (!covered) expected.emplace(long(idx.x()), long(idx.y()), long(idx.z()));
    }
    std::set<std::tuple<long, long, long>> got;
    for (const auto& c : map.LaserCellCentres()) {
      const Eigen::Vector3d idx = (c / res).array().floor();
      got.emplace(long(idx.x()), long(idx.y()), long(idx.z()));
    }
    EXPECT_EQ(got, expected) << "trial " << trial;
    EXPECT_GT(expected.size(), 100u);
    EXPECT_GT(free_cells, 10) << "trial " << trial;  // the rule is exercised
  }
}

// A sweep of a wall 1 m away and a 1 cm pole in front of it, from one origin, plus stray returns
// between the origin and the wall (range noise far out of its tail, mixed pixels): the strays'
// cells have the wall's rays through them and are free space; the wall and the pole stay.
TEST(CollisionMapTest, LaserCellsTheSweepSeesThroughAreFreeSpace) {
  const Eigen::Vector3d origin(0.0, 0.0, 1.0);
  std::vector<Eigen::Vector3d> laser;
  const auto ray_to = [&](const Eigen::Vector3d& target, double range_scale) {
    laser.push_back(origin + range_scale * (target - origin));
  };
  // The wall x = 1.0 (y, z within +-0.2 of the origin's line of sight), rays 0.25 deg apart.
  const double step = 0.25 * M_PI / 180.0;
  for (double a = -0.2; a <= 0.2; a += step) {
    for (double b = -0.2; b <= 0.2; b += 3 * step) {
      const Eigen::Vector3d dir(1.0, std::tan(a), std::tan(b));
      const Eigen::Vector3d wall = origin + dir;  // x = 1
      // The pole: x = 0.8, |y - 0.05| <= 5 mm, every z.
      const double t_pole = 0.8;
      const double y_pole = origin.y() + t_pole * dir.y();
      if (std::abs(y_pole - 0.05) <= 0.005) {
        ray_to(origin + t_pole * dir, 1.0);
      } else {
        ray_to(wall, 1.0);
      }
    }
  }
  // Strays: three returns 40 cm short of the wall, well away from the pole.
  const std::vector<Eigen::Vector3d> strays = {
      {0.6, -0.10, 1.02}, {0.6, -0.05, 0.95}, {0.7, -0.12, 1.08}};
  for (const auto& p : strays) laser.push_back(p);

  CollisionMap map;
  map.SetStereoPoints(std::vector<Eigen::Vector3d>{});
  map.SetLaserPoints(laser, origin);
  const auto laser_hit = [&](const Eigen::Vector3d& p) {
    const auto h = map.CheckSphere(p, 0.004, {});
    return h && h->layer == CollisionLayer::kLaserPoints;
  };
  for (const auto& p : strays) EXPECT_FALSE(laser_hit(p)) << p.transpose();
  EXPECT_TRUE(laser_hit({1.0, -0.1, 1.0}));  // the wall
  EXPECT_TRUE(laser_hit({1.0, 0.12, 0.9}));
  EXPECT_TRUE(laser_hit({0.8, 0.05, 1.0}));  // the pole
  EXPECT_TRUE(laser_hit({0.8, 0.05, 1.1}));

  // With the rule off, the strays are obstacles.
  CollisionMapParams off;
  off.laser_free_min_rays = 0;
  CollisionMap plain(off);
  plain.SetStereoPoints(std::vector<Eigen::Vector3d>{});
  plain.SetLaserPoints(laser, origin);
  for (const auto& p : strays) {
    const auto h = plain.CheckSphere(p, 0.004, {});
    EXPECT_TRUE(h && h->layer == CollisionLayer::kLaserPoints) << p.transpose();
  }
}

// The stereo layer against a brute-force statement of its rule: a voxel is occupied when at
// least one of its points lies farther than the margin from every known object. The points are
// dense around the objects' surfaces, where whole voxels are decided from their centres and the
// voxels in between point by point.
TEST(CollisionMapTest, StereoLayerMatchesBruteForceRule) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-0.12, 0.12);
  const std::vector<KnownObject> known = Known();
  for (int trial = 0; trial < 4; ++trial) {
    CollisionMap map;
    map.SetKnownObjects(known);
    std::vector<Eigen::Vector3d> stereo;
    for (int i = 0; i < 20000; ++i) stereo.emplace_back(0.9 + u(rng), -0.1 + u(rng), 0.78 + u(rng));
    // A few far away (another voxel grid region) and some that are not points at all.
    for (int i = 0; i < 50; ++i) stereo.emplace_back(5.0 + u(rng), u(rng), u(rng));
    stereo.emplace_back(std::nan(""), 0.0, 0.0);
    if (trial % 2) {
      map.SetStereoPoints(stereo);
    } else {
      map.SetStereoPoints(stereo.data(), stereo.size());
    }
    const double voxel = map.params().stereo_voxel_m;
    const double margin = map.params().known_object_margin_m;
    std::set<std::tuple<long, long, long>> expected;
    for (const auto& p : stereo) {
      if (!p.allFinite()) continue;
      bool is_known = false;
      for (const auto& k : known) is_known = is_known || SignedDistance(k.shape, p) <= margin;
      if (is_known) continue;
      const Eigen::Vector3d idx = (p / voxel).array().floor();
      expected.emplace(long(idx.x()), long(idx.y()), long(idx.z()));
    }
    std::set<std::tuple<long, long, long>> got;
    for (const auto& c : map.StereoVoxelCentres()) {
      const Eigen::Vector3d idx = (c / voxel).array().floor();
      got.emplace(long(idx.x()), long(idx.y()), long(idx.z()));
    }
    EXPECT_EQ(got, expected) << "trial " << trial;
    EXPECT_GT(expected.size(), 1000u);
  }
}

TEST(CollisionMapTest, QueriesReportTheLayerAndObject) {
  const CollisionMap map = MapWithLayers();
  const auto table = map.CheckPoint({1.0, 0.0, 0.74});
  ASSERT_TRUE(table.has_value());
  EXPECT_EQ(table->layer, CollisionLayer::kKnownObjects);
  EXPECT_EQ(table->object_id, "table");
  const auto stray = map.CheckSphere({1.105, 0.205, 0.78}, 0.012);
  ASSERT_TRUE(stray.has_value());
  EXPECT_EQ(stray->layer, CollisionLayer::kStereoPoints);
  const auto floor = map.CheckBox(Box(1.0, 0.5, 0.03, 0.05, 0.05, 0.02));
  ASSERT_TRUE(floor.has_value());
  EXPECT_EQ(floor->layer, CollisionLayer::kLaserPoints);
  EXPECT_FALSE(map.CheckSphere({0.5, -0.4, 1.2}, 0.1).has_value());
  EXPECT_FALSE(map.CheckPoint({0.5, -0.4, 1.2}).has_value());
  EXPECT_THROW(map.CheckSphere({0, 0, std::nan("")}, 0.1), std::invalid_argument);
}

TEST(CollisionMapTest, NamedExceptionsExcuseExactlyWhatTheySay) {
  const CollisionMap map = MapWithLayers();
  // Fingers around the can: in collision with it, free when it is excepted.
  const Eigen::Vector3d finger(0.9 - 0.03, -0.1, 0.79);
  ASSERT_TRUE(map.CheckSphere(finger, 0.01).has_value());
  CollisionExceptions grasp;
  grasp.ignore_objects = {"thing0"};
  EXPECT_FALSE(map.CheckSphere(finger, 0.01, grasp).has_value());
  // A held object set down on the table: touches the table and the stray point above it.
  const OrientedBox held = Box(1.1, 0.2, 0.79, 0.02, 0.02, 0.04);
  ASSERT_TRUE(map.CheckBox(held).has_value());
  CollisionExceptions place;
  place.support_surface = "table";
  place.support_band_m = 0.01;  // the stray voxel's centre is 1.5 cm above the table: outside
  const auto still = map.CheckBox(held, place);
  ASSERT_TRUE(still.has_value());
  EXPECT_EQ(still->layer, CollisionLayer::kStereoPoints);
  place.ignore_stereo_points = true;
  EXPECT_FALSE(map.CheckBox(held, place).has_value());
  CollisionExceptions default_band;
  default_band.support_surface = "table";  // 2 cm band: the stray voxel is excused
  EXPECT_FALSE(map.CheckBox(held, default_band).has_value());
  // Ignoring the table does not ignore the can.
  EXPECT_TRUE(map.CheckSphere({0.9, -0.1, 0.8}, 0.01, place).has_value());
}

// Fingers near the table top: the noise-surface rule excuses the stray point above the table but
// not the table itself.
TEST(CollisionMapTest, NoiseSurfaceExcusesStrayPointsButNotTheSurface) {
  const CollisionMap map = MapWithLayers();
  const Eigen::Vector3d near_stray(1.105, 0.205, 0.775);  // 1 cm above the stray point
  const auto hit = map.CheckSphere(near_stray, 0.012);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->layer, CollisionLayer::kStereoPoints);
  CollisionExceptions fingers;
  fingers.noise_surface = "table";
  EXPECT_FALSE(map.CheckSphere(near_stray, 0.012, fingers).has_value());
  // The table still collides under the rule.
  const auto table = map.CheckSphere({1.0, 0.0, 0.755}, 0.01, fingers);
  ASSERT_TRUE(table.has_value());
  EXPECT_EQ(table->object_id, "table");
  // A stray point above the band is not excused.
  fingers.support_band_m = 0.005;
  EXPECT_TRUE(map.CheckSphere(near_stray, 0.012, fingers).has_value());
}

TEST(CollisionMapTest, SphereQueriesAgreeWithBruteForce) {
  const CollisionMap map = MapWithLayers();
  const auto stereo = map.StereoVoxelCentres();
  const auto laser = map.LaserCellCentres();
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> x(0.1, 1.6), y(-0.7, 0.7), z(-0.05, 1.1), r(0.0, 0.08);
  int hits = 0;
  for (int i = 0; i < 5000; ++i) {
    const Eigen::Vector3d c(x(rng), y(rng), z(rng));
    const double radius = r(rng);
    bool brute = false;
    for (const auto& k : map.known_objects()) brute |= SignedDistance(k.shape, c) <= radius;
    const auto cube_hit = [&](const std::vector<Eigen::Vector3d>& cells, double half) {
      for (const auto& v : cells) {
        if (((c - v).cwiseAbs().array() - half).max(0.0).matrix().norm() <= radius) return true;
      }
      return false;
    };
    brute |= cube_hit(stereo, 0.005) || cube_hit(laser, 0.01);
    EXPECT_EQ(map.CheckSphere(c, radius).has_value(), brute) << c.transpose() << " r " << radius;
    hits += brute;
  }
  EXPECT_GT(hits, 200);
}

TEST(CollisionMapTest, OctreeFileOpensWithOctoMap) {
  const CollisionMap map = MapWithLayers();
  const auto path = (std::filesystem::temp_directory_path() / "collision_map_test.bt").string();
  map.WriteLaserOctree(path);
  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary(path));
  EXPECT_DOUBLE_EQ(tree.getResolution(), 0.02);
  tree.expand();
  std::size_t occupied = 0;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it)
    occupied += tree.isNodeOccupied(*it);
  EXPECT_EQ(occupied, map.laser_cell_count());
  std::filesystem::remove(path);
  EXPECT_THROW(map.WriteLaserOctree("/no/such/folder/x.bt"), std::runtime_error);
}

TEST(CollisionMapTest, DumpLabelsEveryLayer) {
  const CollisionMap map = MapWithLayers();
  std::size_t counts[4] = {0, 0, 0, 0};
  for (const auto& d : map.DumpPoints(0.01)) counts[static_cast<int>(d.layer)]++;
  EXPECT_GT(counts[1], 1000u);
  EXPECT_EQ(counts[2], map.stereo_voxel_count());
  EXPECT_EQ(counts[3], map.laser_cell_count());
}

TEST(CollisionMapTest, SurfaceSamplesLieOnTheSurfaceAndCoverIt) {
  std::mt19937_64 rng(5);
  const std::vector<Shape> shapes = {
      OrientedBox(MakePose(0.1, 0.2, 0.3, 0.4, 0.5, 0.6), {0.1, 0.03, 0.2}),
      Cylinder(MakePose(0.0, 0.0, 0.5, 0.2, 0, 0), 0.04, 0.12)};
  for (const auto& s : shapes) {
    const auto samples = SampleShapeSurface(s, 0.01);
    for (const auto& p : samples) EXPECT_NEAR(SignedDistance(s, p), 0.0, 1e-9);
    // Random surface points (from rays out of the centre) have a sample within the spacing.
    std::normal_distribution<double> g;
    for (int i = 0; i < 300; ++i) {
      const Eigen::Vector3d d = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
      const Eigen::Vector3d c = PoseOf(s).translation();
      double lo = 0, hi = 1;
      for (int k = 0; k < 60; ++k) {
        const double mid = 0.5 * (lo + hi);
        (SignedDistance(s, c + mid * d) < 0 ? lo : hi) = mid;
      }
      const Eigen::Vector3d q = c + lo * d;
      double best = 1e9;
      for (const auto& p : samples) best = std::min(best, (p - q).norm());
      EXPECT_LT(best, 0.01);
    }
  }
  EXPECT_THROW(SampleShapeSurface(shapes[0], 0.0), std::invalid_argument);
}

TEST(CollisionMapTest, BadParametersThrow) {
  CollisionMapParams p;
  p.stereo_voxel_m = 0;
  EXPECT_THROW(CollisionMap{p}, std::invalid_argument);
  CollisionMap map;
  EXPECT_THROW(map.SetLaserPoints({}, {0, 0, std::nan("")}), std::invalid_argument);
}

}  // namespace
}  // namespace pickplace::worldmodel
