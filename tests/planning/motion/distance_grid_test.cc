#include "planning/motion/distance_grid.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace pickplace::planning::motion::internal {
namespace {

TEST(QuantiseDown, NeverAboveTheDistanceAndSaturates) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(0.0, 0.4);
  for (int i = 0; i < 10000; ++i) {
    const double v = d(rng);
    const std::uint8_t q = QuantiseDown(v);
    EXPECT_LE(q * kQuantumM, v);
    if (v < kMaxStoredM - 0.002) {
      EXPECT_GT((q + 1) * kQuantumM + 2e-7, v);
    }
  }
  EXPECT_EQ(QuantiseDown(0.0), 0);
  EXPECT_EQ(QuantiseDown(-1.0), 0);
  EXPECT_EQ(QuantiseDown(10.0), kSaturated);
}

TEST(CellBox, LinearIndexAndGrowth) {
  const CellBox b{{-2, 3, -1}, {4, 5, 6}};
  EXPECT_EQ(b.Count(), 120u);
  EXPECT_TRUE(b.Contains({-2, 3, -1}));
  EXPECT_TRUE(b.Contains({1, 7, 4}));
  EXPECT_FALSE(b.Contains({2, 7, 4}));
  EXPECT_EQ(b.Linear({-2, 3, -1}), 0u);
  EXPECT_EQ(b.Linear({1, 7, 4}), 119u);
  const CellBox g = b.Grown(2);
  EXPECT_EQ(g.lo, Eigen::Vector3i(-4, 1, -3));
  EXPECT_EQ(g.size, Eigen::Vector3i(8, 9, 10));
}

TEST(CellIndex, MatchesFloorConventionOfTheMap) {
  EXPECT_EQ(CellIndex(0.0, 0.01), 0);
  EXPECT_EQ(CellIndex(-0.0001, 0.01), -1);
  EXPECT_EQ(CellIndex(0.0199, 0.01), 1);
  EXPECT_TRUE(CellCentre({-1, 0, 2}, 0.02).isApprox(Eigen::Vector3d(-0.01, 0.01, 0.05)));
  EXPECT_DOUBLE_EQ(PointCellDistance({0.035, 0.005, 0.005}, {0, 0, 0}, 0.01), 0.025);
  EXPECT_DOUBLE_EQ(PointCellDistance({0.005, 0.005, 0.005}, {0, 0, 0}, 0.01), 0.0);
}

// Brute force in quarter cells squared: the nearest occupied cube's sum over the axes of
// (2|delta| - 1)^2 where delta != 0; -1 when nothing is occupied.
long BruteQuarterCellsSquared(const Eigen::Vector3i& c,
                              const std::vector<Eigen::Vector3i>& occupied) {
  long best = -1;
  for (const auto& o : occupied) {
    long s = 0;
    for (int a = 0; a < 3; ++a) {
      const int delta = std::abs(c[a] - o[a]);
      if (delta) s += (2L * delta - 1) * (2L * delta - 1);
    }
    if (best < 0 || s < best) best = s;
  }
  return best;
}

// Random occupancy in a small box, against brute force over all occupied cubes.
TEST(CubeDistanceTransform, EqualsBruteForceDistanceToCubes) {
  for (const int seed : {1, 2, 3}) {
    std::mt19937 rng(seed);
    const CellBox box{{-7, 2, -3}, {23, 17, 19}};
    OccupancyBits bits(0.01, box);
    std::vector<Eigen::Vector3i> occupied;
    std::uniform_int_distribution<int> x(box.lo.x(), box.lo.x() + box.size.x() - 1);
    std::uniform_int_distribution<int> y(box.lo.y(), box.lo.y() + box.size.y() - 1);
    std::uniform_int_distribution<int> z(box.lo.z(), box.lo.z() + box.size.z() - 1);
    for (int i = 0; i < 6 + seed * 5; ++i) {
      const Eigen::Vector3i c(x(rng), y(rng), z(rng));
      if (bits.Set(c)) occupied.push_back(c);
    }
    const int cap = 9;
    const auto d = CubeDistanceTransform(bits, cap);
    for (int k = 0; k < box.size.z(); ++k) {
      for (int j = 0; j < box.size.y(); ++j) {
        for (int i = 0; i < box.size.x(); ++i) {
          const Eigen::Vector3i c = box.lo + Eigen::Vector3i(i, j, k);
          const long best = BruteQuarterCellsSquared(c, occupied);
          const std::uint16_t got = d[box.Linear(c)];
          if (best <= 4L * cap * cap) {
            ASSERT_EQ(got, best) << "seed " << seed << " cell " << c.transpose();
          } else {
            ASSERT_EQ(got, kFarQuarterCells);
          }
          // And in metres the value is the distance from the centre to the nearest cube.
          if (best <= 4L * cap * cap) {
            double metric = 1e9;
            for (const auto& o : occupied) {
              metric = std::min(metric, PointCellDistance(CellCentre(c, 0.01), o, 0.01));
            }
            ASSERT_NEAR(0.005 * std::sqrt(double(got)), metric, 1e-12);
          }
        }
      }
    }
  }
}

// The transform of a sub-box (the collision checker's grid inside the box grown by the cap) is
// exact there, whether the set cells lie anywhere or in one corner only (the passes then run
// only near them); every set cell counts, also those outside the sub-box.
TEST(CubeDistanceTransform, ASubBoxIsExactWhereverTheSetCellsLie) {
  for (const int seed : {1, 2, 3, 4, 5, 6}) {
    std::mt19937 rng(seed);
    const CellBox box{{-9, 4, -5}, {71, 23, 37}};  // more than one 64-bit word per row
    OccupancyBits bits(0.01, box);
    std::vector<Eigen::Vector3i> occupied;
    // Seeds 1-3 anywhere; 4-6 in a corner block only (the rest of the box beyond the cap).
    const Eigen::Vector3i hi = seed <= 3 ? box.size : Eigen::Vector3i(9, 7, 8);
    for (int i = 0; i < 3 + 4 * seed; ++i) {
      const Eigen::Vector3i c(std::uniform_int_distribution<int>(0, hi.x() - 1)(rng),
                              std::uniform_int_distribution<int>(0, hi.y() - 1)(rng),
                              std::uniform_int_distribution<int>(0, hi.z() - 1)(rng));
      if (bits.Set(box.lo + c)) occupied.push_back(box.lo + c);
    }
    const int cap = 6;
    // Far beyond the cap.
    const auto expected = [&](const Eigen::Vector3i& c) {
      const long best = BruteQuarterCellsSquared(c, occupied);
      return best >= 0 && best <= 4L * cap * cap ? static_cast<std::uint16_t>(best)
                                                 : kFarQuarterCells;
    };
    for (int trial = 0; trial < 5; ++trial) {
      CellBox out;
      for (int a = 0; a < 3; ++a) {
        const int lo = std::uniform_int_distribution<int>(0, box.size[a] - 1)(rng);
        const int size = std::uniform_int_distribution<int>(1, box.size[a] - lo)(rng);
        out.lo[a] = box.lo[a] + lo;
        out.size[a] = size;
      }
      if (trial == 0) out = box;
      const auto part = CubeDistanceTransform(bits, cap, out);
      ASSERT_EQ(part.size(), out.Count());
      for (int k = 0; k < out.size.z(); ++k) {
        for (int j = 0; j < out.size.y(); ++j) {
          for (int i = 0; i < out.size.x(); ++i) {
            const Eigen::Vector3i c = out.lo + Eigen::Vector3i(i, j, k);
            ASSERT_EQ(part[out.Linear(c)], expected(c))
                << "seed " << seed << " trial " << trial << " cell " << c.transpose();
          }
        }
      }
    }
  }
  OccupancyBits bits(0.01, CellBox{{0, 0, 0}, {5, 4, 3}});
  EXPECT_THROW(CubeDistanceTransform(bits, 3, CellBox{{1, 1, 1}, {5, 1, 1}}),
               std::invalid_argument);
  EXPECT_THROW(CubeDistanceTransform(bits, 3, CellBox{{0, 0, 0}, {0, 1, 1}}),
               std::invalid_argument);
}

TEST(CubeDistanceTransform, EmptyBitsAreFarEverywhere) {
  OccupancyBits bits(0.01, CellBox{{0, 0, 0}, {5, 4, 3}});
  for (const auto v : CubeDistanceTransform(bits, 10)) EXPECT_EQ(v, kFarQuarterCells);
}

TEST(OccupancyBits, AnyWithinMatchesBruteForce) {
  std::mt19937 rng(11);
  const CellBox box{{-40, -40, -40}, {80, 80, 80}};
  OccupancyBits bits(0.01, box);
  std::vector<Eigen::Vector3i> occupied;
  std::uniform_int_distribution<int> u(-30, 29);
  for (int i = 0; i < 400; ++i) {
    const Eigen::Vector3i c(u(rng), u(rng), u(rng));
    if (bits.Set(c)) occupied.push_back(c);
  }
  std::uniform_real_distribution<double> pos(-0.2, 0.2), rad(0.0, 0.09);
  int hits = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d p(pos(rng), pos(rng), pos(rng));
    const double r = rad(rng);
    ASSERT_TRUE(bits.SphereInside(p, r));
    int expected = 0;
    for (const auto& o : occupied) expected += PointCellDistance(p, o, 0.01) <= r;
    int got = 0;
    bits.AnyWithin(p, r, [&](const Eigen::Vector3i& c) {
      EXPECT_TRUE(bits.Test(c));
      EXPECT_LE(PointCellDistance(p, c, 0.01), r + 1e-9);
      ++got;
      return false;
    });
    ASSERT_EQ(got, expected) << "sphere " << i;
    hits += expected > 0;
  }
  EXPECT_GT(hits, 300);  // the test exercises hits as well as misses
  EXPECT_FALSE(bits.SphereInside(Eigen::Vector3d(0.39, 0, 0), 0.02));
}

TEST(OccupancyBits, AnyInRowMasksWordBoundaries) {
  OccupancyBits bits(0.01, CellBox{{-5, 0, 0}, {200, 1, 1}});
  for (const int x : {-5, 58, 59, 122, 123, 194}) bits.Set({x, 0, 0});
  for (int x0 = -6; x0 < 196; x0 += 7) {
    for (int x1 = x0; x1 < 197; x1 += 11) {
      int expected = 0;
      for (const int x : {-5, 58, 59, 122, 123, 194}) expected += x >= x0 && x <= x1;
      int got = 0;
      bits.AnyInRow(0, 0, x0, x1, [&](const Eigen::Vector3i&) {
        ++got;
        return false;
      });
      ASSERT_EQ(got, expected) << x0 << " " << x1;
    }
  }
}

TEST(FastShapeDistance, AgreesWithWorldmodelSignedDistance) {
  std::mt19937 rng(5);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(0.3, -0.2, 0.8);
  const worldmodel::Shape shapes[] = {worldmodel::OrientedBox(X, {0.1, 0.05, 0.2}),
                                      worldmodel::Cylinder(X, 0.04, 0.12)};
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  for (const auto& s : shapes) {
    const FastShapeDistance fast(s);
    for (int i = 0; i < 2000; ++i) {
      const Eigen::Vector3d p = X.translation() + Eigen::Vector3d(u(rng), u(rng), u(rng));
      ASSERT_NEAR(fast(p), std::max(worldmodel::SignedDistance(s, p), 0.0), 1e-12);
    }
  }
}

TEST(SinCos, AgreesWithLibm) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> small(-7.0, 7.0), large(-100.0, 100.0), huge(-1e6, 1e6);
  for (int i = 0; i < 200000; ++i) {
    const double x = i % 3 == 0 ? small(rng) : i % 3 == 1 ? large(rng) : huge(rng);
    double s, c;
    SinCos(x, &s, &c);
    ASSERT_NEAR(s, std::sin(x), 1e-15) << x;
    ASSERT_NEAR(c, std::cos(x), 1e-15) << x;
  }
  for (const double x : {0.0, -0.0, M_PI / 4, M_PI / 2, M_PI, -M_PI, 3 * M_PI / 4, 100.0, -100.0}) {
    double s, c;
    SinCos(x, &s, &c);
    EXPECT_NEAR(s, std::sin(x), 1e-15) << x;
    EXPECT_NEAR(c, std::cos(x), 1e-15) << x;
  }
}

TEST(ShapeDistanceGrid, LowerBoundsTheDistance) {
  std::mt19937 rng(8);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(0.1, 0.0, 0.5);
  const std::vector<worldmodel::Shape> shapes = {
      worldmodel::OrientedBox(X, {0.1, 0.2, 0.05}),
      worldmodel::Cylinder(Eigen::Isometry3d(Eigen::Translation3d(0.4, 0.1, 0.6)), 0.05, 0.3)};
  const ShapeDistanceGrid grid(shapes, 0.01);
  std::uniform_real_distribution<double> u(-0.6, 1.0);
  int tight = 0;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    double d = 1e9;
    for (const auto& s : shapes) d = std::min(d, std::max(worldmodel::SignedDistance(s, p), 0.0));
    const double lb = grid.LowerBound(p);
    ASSERT_LE(lb, d + 1e-12);
    if (d < 0.2) {
      // d(p) <= d(v) + e and lb = q - e >= d(v) - 1 mm - e: within a cell diagonal and 1 mm.
      EXPECT_GE(lb, d - 2 * 0.00867 - 0.001);
      ++tight;
    }
  }
  EXPECT_GT(tight, 1000);
}

}  // namespace
}  // namespace pickplace::planning::motion::internal
