#include "worldmodel/overlap.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "tests/worldmodel/geometry_reference.h"
#include "worldmodel/pose.h"

namespace pickplace::worldmodel {
namespace {

using reference::kPi;
using reference::LargestDimension;
using reference::PoseFrom;
using reference::ProjectedRadius;
using reference::RandomUnitVector;
using reference::SupportPoint;
using reference::Uniform;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::array<double, 3> kTolerances = {0.0, 1e-3, 5e-3};
// The rounding band promised in overlap.h.
constexpr double kBand = 1e-9;

// Collects failures so that a systematic bug reports a few examples, not thousands of lines.
class FailureLog {
 public:
  void Record(const std::string& what) {
    if (count_ < 8) examples_ += what + "\n";
    ++count_;
  }
  int count() const { return count_; }
  const std::string& examples() const { return examples_; }

 private:
  int count_ = 0;
  std::string examples_;
};

std::string Describe(const Shape& shape) {
  std::ostringstream out;
  out << std::setprecision(17) << ShapeKindName(shape) << " t=["
      << PoseOf(shape).translation().transpose() << "] R=["
      << Eigen::Matrix3d(PoseOf(shape).linear()).reshaped().transpose() << "] ";
  if (const auto* box = std::get_if<OrientedBox>(&shape)) {
    out << "h=[" << box->half_extents().transpose() << "]";
  } else {
    const auto& c = std::get<Cylinder>(shape);
    out << "r=" << c.radius() << " height=" << c.height();
  }
  return out.str();
}

std::string DescribePair(const Shape& a, const Shape& b, double tolerance) {
  std::ostringstream out;
  out << std::setprecision(17) << "a: " << Describe(a) << "\n  b: " << Describe(b)
      << "\n  tolerance " << tolerance;
  return out.str();
}

// The brute-force gap: s = the smallest signed distance from a sample of one shape to the other
// shape (a point-level function, here the reference one of geometry_reference.h, which the
// SignedDistance tests check against the library's and against brute force). Every sample is
// a point of its shape, so s >= the true distance whenever the shapes are apart. In the other
// direction, s <= distance + h with h the larger of the two surface covering radii: if apart,
// the closest point x of a lies on a's surface, within h of a sample p, and the signed distance
// is 1-Lipschitz; if they intersect, either a's surface meets b (same argument) or b lies inside
// a and b's surface samples are inside a.
struct SampledGap {
  double s = std::numeric_limits<double>::infinity();
  double h = 0.0;
};

SampledGap SampleGap(const Shape& a, const Shape& b, double cells_per_shape) {
  const reference::Solid solid_a(a);
  const reference::Solid solid_b(b);
  const reference::Samples sa = solid_a.Sample(LargestDimension(a) / cells_per_shape);
  const reference::Samples sb = solid_b.Sample(LargestDimension(b) / cells_per_shape);
  SampledGap gap;
  gap.h = std::max(sa.surface_covering_m, sb.surface_covering_m);
  for (const auto& p : sa.points) gap.s = std::min(gap.s, solid_b.SignedDistance(p));
  for (const auto& p : sb.points) gap.s = std::min(gap.s, solid_a.SignedDistance(p));
  return gap;
}

// A random pair around contact: b is pushed along a random direction u until the projections
// of a and b on u just touch, then moved by a random offset (mostly small, sometimes deep or far).
std::pair<Shape, Shape> RandomPairNearContact(std::mt19937_64& rng, bool a_is_box, bool b_is_box) {
  const Eigen::Vector3d centre(Uniform(rng, -1, 1), Uniform(rng, -1, 1), Uniform(rng, 0, 1));
  const Shape a =
      reference::RandomShapeOfKind(rng, a_is_box, reference::RandomOrientation(rng), centre);
  const Eigen::Matrix3d R_b =
      reference::RelatedRotation(rng, PoseOf(a).linear(), !a_is_box && !b_is_box);
  const Shape b0 = reference::RandomShapeOfKind(rng, b_is_box, R_b, Eigen::Vector3d::Zero());
  Eigen::Vector3d u = RandomUnitVector(rng);
  if (Uniform(rng, 0, 1) < 0.2) {
    u = ((rng() & 1) ? 1.0 : -1.0) * PoseOf(a).linear().col(static_cast<int>(rng() % 3));
  }
  const double reach = ProjectedRadius(a, u) + ProjectedRadius(b0, u);
  const double pick = Uniform(rng, 0, 1);
  double offset;
  if (pick < 0.3) {
    offset = -Uniform(rng, 0, 0.7) * reach;
  } else if (pick < 0.6) {
    offset = Uniform(rng, -0.01, 0.01);
  } else if (pick < 0.9) {
    offset = Uniform(rng, -1, 1) * reference::LogUniform(rng, 1e-9, 1e-3);
  } else {
    offset = Uniform(rng, 0, 0.5);
  }
  return {a, WithPose(b0, PoseFrom(R_b, centre + (reach + offset) * u))};
}

// Requirement 1: Overlaps and Distance against brute-force sampling on random pairs.
void CheckRandomPairs(bool a_is_box, bool b_is_box, std::uint64_t seed) {
  constexpr int kPairs = 10000;
  constexpr double kCells = 8;
  std::mt19937_64 rng(seed);
  FailureLog failures;
  int overlapping = 0;
  for (int n = 0; n < kPairs; ++n) {
    const auto [a, b] = RandomPairNearContact(rng, a_is_box, b_is_box);
    const double tolerance = kTolerances[rng() % kTolerances.size()];
    const SampledGap gap = SampleGap(a, b, kCells);
    const bool overlap = Overlaps(a, b, tolerance);
    overlapping += overlap;
    const double distance = Distance(a, b);
    // Described only on failure: formatting every case would dominate the run time.
    const auto what = [&] {
      std::ostringstream out;
      out << std::setprecision(17) << "pair " << n << ": overlap=" << overlap
          << " distance=" << distance << " s=" << gap.s << " h=" << gap.h << "\n  "
          << DescribePair(a, b, tolerance);
      return out.str();
    };
    if (overlap ? !(gap.s <= tolerance + gap.h + kBand) : !(gap.s > tolerance)) {
      failures.Record("Overlaps disagrees with sampling, " + what());
    }
    if (!(distance <= std::max(gap.s, 0.0) + kBand) || !(gap.s - distance <= gap.h + kBand)) {
      failures.Record("Distance disagrees with sampling, " + what());
    }
    if (Overlaps(b, a, tolerance) != overlap) failures.Record("Overlaps not symmetric, " + what());
  }
  EXPECT_EQ(failures.count(), 0) << failures.examples();
  ::testing::Test::RecordProperty("pairs", kPairs);
  ::testing::Test::RecordProperty("overlapping", overlapping);
  // The generator must exercise both answers.
  EXPECT_GT(overlapping, kPairs / 5);
  EXPECT_LT(overlapping, kPairs * 4 / 5);
}

TEST(OverlapRandomTest, BoxBoxAgainstSampling) { CheckRandomPairs(true, true, 1001); }
TEST(OverlapRandomTest, BoxCylinderAgainstSampling) { CheckRandomPairs(true, false, 1002); }
TEST(OverlapRandomTest, CylinderCylinderAgainstSampling) { CheckRandomPairs(false, false, 1003); }

// A point on a's surface with its outward normal, how deep a stays solid below it, and how far
// it is from the face's border.
struct SurfacePoint {
  Eigen::Vector3d p;
  Eigen::Vector3d n;
  double depth_room = 0.0;
  double lateral_room = 0.0;
};

SurfacePoint RandomSurfacePoint(std::mt19937_64& rng, const Shape& a, double lateral_fraction) {
  SurfacePoint result;
  const Eigen::Isometry3d& X = PoseOf(a);
  if (const auto* box = std::get_if<OrientedBox>(&a)) {
    const Eigen::Vector3d h = box->half_extents();
    const int k = static_cast<int>(rng() % 3);
    const double sign = (rng() & 1) ? 1.0 : -1.0;
    Eigen::Vector3d q;
    result.lateral_room = kInf;
    for (int i = 0; i < 3; ++i) {
      if (i == k) continue;
      q[i] = Uniform(rng, -lateral_fraction, lateral_fraction) * h[i];
      result.lateral_room = std::min(result.lateral_room, h[i] - std::abs(q[i]));
    }
    q[k] = sign * h[k];
    result.p = X * q;
    result.n = sign * X.linear().col(k);
    result.depth_room = 2 * h[k];
    return result;
  }
  const auto& c = std::get<Cylinder>(a);
  const double half_height = 0.5 * c.height();
  const double phi = Uniform(rng, -kPi, kPi);
  const Eigen::Vector3d radial = X.linear() * Eigen::Vector3d(std::cos(phi), std::sin(phi), 0);
  if (rng() & 1) {  // side
    const double z = Uniform(rng, -lateral_fraction, lateral_fraction) * half_height;
    result.p = c.center() + z * c.axis() + c.radius() * radial;
    result.n = radial;
    result.depth_room = 2 * c.radius();
    result.lateral_room = half_height - std::abs(z);
  } else {  // cap
    const double sign = (rng() & 1) ? 1.0 : -1.0;
    const double rho = lateral_fraction * c.radius() * std::sqrt(Uniform(rng, 0, 1));
    result.p = c.center() + sign * half_height * c.axis() + rho * radial;
    result.n = sign * c.axis();
    result.depth_room = c.height();
    result.lateral_room = c.radius() - rho;
  }
  return result;
}

// b placed so that its support point in direction -n sits at p + eps n: for eps >= 0 the plane
// through p normal to n separates a and b and the two points are eps apart, so the distance is
// exactly eps; for eps < 0 that point of b lies inside a.
Shape PlaceAgainst(const Shape& b_at_origin, const SurfacePoint& contact, double eps) {
  const Eigen::Vector3d q = SupportPoint(b_at_origin, -contact.n);
  return WithPose(b_at_origin,
                  PoseFrom(PoseOf(b_at_origin).linear(), contact.p + eps * contact.n - q));
}

// Requirement 2: exact-contact constructions make the tolerance band tight.
void CheckExactContacts(bool a_is_box, bool b_is_box, std::uint64_t seed) {
  constexpr int kCases = 600;
  constexpr std::array<double, 11> kEps = {-1e-3,       -1e-6,       0.0,  1e-7,
                                           1e-6,        1e-3 - 2e-8, 1e-3, 1e-3 + 2e-8,
                                           5e-3 - 2e-8, 5e-3 + 2e-8, 1e-2};
  std::mt19937_64 rng(seed);
  FailureLog failures;
  int checked = 0;
  int placements = 0;
  for (int n = 0; n < kCases; ++n) {
    const Eigen::Vector3d centre(Uniform(rng, -1, 1), Uniform(rng, -1, 1), Uniform(rng, 0, 1));
    const Shape a =
        reference::RandomShapeOfKind(rng, a_is_box, reference::RandomOrientation(rng), centre);
    const SurfacePoint contact = RandomSurfacePoint(rng, a, 0.95);
    const Eigen::Matrix3d R_b =
        reference::RelatedRotation(rng, PoseOf(a).linear(), !a_is_box && !b_is_box);
    const Shape b0 = reference::RandomShapeOfKind(rng, b_is_box, R_b, Eigen::Vector3d::Zero());
    for (const double eps : kEps) {
      if (eps < 0 && 2 * -eps >= contact.depth_room) continue;  // would poke through a
      const Shape b = PlaceAgainst(b0, contact, eps);
      ++placements;
      // Described only on failure: formatting every case would dominate the run time.
      const auto what = [&] {
        std::ostringstream out;
        out << std::setprecision(17) << "case " << n << " eps " << eps << "\n  "
            << DescribePair(a, b, 0.0);
        return out.str();
      };
      for (const double tolerance : kTolerances) {
        if (std::abs(eps - tolerance) <= 1e-8) continue;
        const bool expected = eps <= tolerance;
        if (Overlaps(a, b, tolerance) != expected || Overlaps(b, a, tolerance) != expected) {
          failures.Record("Overlaps at tolerance " + std::to_string(tolerance) + ", " + what());
        }
        ++checked;
      }
      const double expected_distance = std::max(eps, 0.0);
      const double distance = Distance(a, b);
      if (!(std::abs(distance - expected_distance) < 1e-8) ||
          !(std::abs(Distance(b, a) - expected_distance) < 1e-8)) {
        std::ostringstream d;
        d << std::setprecision(17) << "Distance " << distance << ", ";
        failures.Record(d.str() + what());
      }
    }
  }
  EXPECT_EQ(failures.count(), 0) << failures.examples();
  ::testing::Test::RecordProperty("placements", placements);
  ::testing::Test::RecordProperty("overlap_checks", checked);
  EXPECT_GT(checked, kCases * 25);
}

TEST(OverlapContactTest, BoxAgainstBox) { CheckExactContacts(true, true, 2001); }
TEST(OverlapContactTest, BoxAgainstCylinder) { CheckExactContacts(true, false, 2002); }
TEST(OverlapContactTest, CylinderAgainstBox) { CheckExactContacts(false, true, 2003); }
TEST(OverlapContactTest, CylinderAgainstCylinder) { CheckExactContacts(false, false, 2004); }

// Hand-made cases with known answers, including the degenerate ones GJK must survive.
TEST(OverlapTest, AnalyticBoxBox) {
  const OrientedBox unit(Eigen::Isometry3d::Identity(), {1, 1, 1});
  // Face to face along x.
  EXPECT_TRUE(Overlaps(unit, OrientedBox(MakePose(2, 0, 0), {1, 1, 1})));
  EXPECT_FALSE(Overlaps(unit, OrientedBox(MakePose(2 + 1e-7, 0.5, 0.3), {1, 1, 1})));
  EXPECT_TRUE(Overlaps(unit, OrientedBox(MakePose(2 - 1e-7, 0.5, 0.3), {1, 1, 1})));
  EXPECT_NEAR(Distance(unit, OrientedBox(MakePose(12, 0, 0), {1, 1, 1})), 10.0, 1e-12);
  // Corner to corner along the diagonal: the axes show a gap of g, the true distance is sqrt(3) g,
  // so tolerances between the two must come out "apart".
  const double g = 1e-3;
  const OrientedBox diagonal(MakePose(2 + g, 2 + g, 2 + g), {1, 1, 1});
  EXPECT_NEAR(Distance(unit, diagonal), std::sqrt(3.0) * g, 1e-12);
  EXPECT_FALSE(Overlaps(unit, diagonal, 1.2e-3));
  EXPECT_FALSE(Overlaps(unit, diagonal, 1.73e-3));
  EXPECT_TRUE(Overlaps(unit, diagonal, 1.7321e-3));
  // Edge to edge, crossed at right angles: edges along z (of a) and along x (of b, after the
  // box is turned 45 degrees about x and y).
  const OrientedBox turned(MakePose(0, 0, 0, kPi / 4, 0, 0), {1, 1, 1});
  const double reach = std::sqrt(2.0);
  const OrientedBox above(MakePose(0, 0, 1 + reach + 1e-4), {1, 1, 1});
  EXPECT_NEAR(Distance(turned, above), 1e-4, 1e-12);
  EXPECT_FALSE(Overlaps(turned, above, 9.99e-5));
  EXPECT_TRUE(Overlaps(turned, above, 1.001e-4));
  // Identical and nested boxes.
  EXPECT_TRUE(Overlaps(unit, unit));
  EXPECT_EQ(Distance(unit, unit), 0.0);
  EXPECT_TRUE(Overlaps(unit, OrientedBox(MakePose(0.1, 0.2, 0.3, 1, 2, 3), {0.1, 0.1, 0.1})));
  // Two crossed 1 mm slabs.
  const OrientedBox slab(Eigen::Isometry3d::Identity(), {0.5, 0.05, 0.0005});
  EXPECT_TRUE(Overlaps(slab, OrientedBox(MakePose(0, 0, 0, 0, 0, kPi / 2), {0.5, 0.05, 0.0005})));
  EXPECT_FALSE(
      Overlaps(slab, OrientedBox(MakePose(0, 0, 0.001 + 1e-7, 0, 0, 1.0), {0.5, 0.05, 0.0005})));
}

TEST(OverlapTest, NearlyParallelBoxes) {
  // Edges parallel to within 1e-8 rad: the cross axes are ill-conditioned and GJK decides.
  const OrientedBox a(Eigen::Isometry3d::Identity(), {0.3, 0.2, 0.1});
  for (const double angle : {1e-13, 1e-10, 1e-8, 1e-6, 1e-4}) {
    for (const double gap : {-1e-7, 1e-7, 1e-5}) {
      Eigen::Isometry3d X = MakePose(0, 0, 0, 0, 0, angle);
      // Lowest corner of b (turned about z) lies on the plane z = 0.1 + gap.
      X.translation() = Eigen::Vector3d(0.05, 0.02, 0.1 + 0.1 + gap);
      const OrientedBox b(X, {0.3, 0.2, 0.1});
      EXPECT_EQ(Overlaps(a, b), gap < 0) << "angle " << angle << " gap " << gap;
      EXPECT_NEAR(Distance(a, b), std::max(gap, 0.0), 1e-9) << "angle " << angle;
    }
  }
}

TEST(OverlapTest, DegenerateShapes) {
  const OrientedBox point_a(MakePose(0, 0, 0), {0, 0, 0});
  const OrientedBox point_b(MakePose(0.3, 0.4, 0), {0, 0, 0});
  EXPECT_NEAR(Distance(point_a, point_b), 0.5, 1e-15);
  EXPECT_TRUE(Overlaps(point_a, point_a));
  EXPECT_FALSE(Overlaps(point_a, point_b, 0.49));
  EXPECT_TRUE(Overlaps(point_a, point_b, 0.5 + 1e-12));
  // A point inside a box, on its surface, and outside it.
  const OrientedBox box(MakePose(0, 0, 0, 0.2, 0.3, 0.4), {0.1, 0.2, 0.3});
  EXPECT_TRUE(Overlaps(box, OrientedBox(MakePose(0.01, 0.02, 0.03), {0, 0, 0})));
  const Eigen::Vector3d outside = box.pose() * Eigen::Vector3d(0.3, 0.4, 0.0);
  EXPECT_NEAR(Distance(box, OrientedBox(MakePose(outside), {0, 0, 0})), std::hypot(0.2, 0.2),
              1e-12);
  // Flat shapes in one plane: a disc and a square sheet.
  const Cylinder disc(Eigen::Isometry3d::Identity(), 0.1, 0.0);
  EXPECT_TRUE(Overlaps(disc, OrientedBox(MakePose(0.15, 0, 0), {0.1, 0.1, 0})));
  EXPECT_NEAR(Distance(disc, OrientedBox(MakePose(0.25, 0, 0), {0.1, 0.1, 0})), 0.05, 1e-12);
  // Turned sheet: its near edge faces the disc centre at 0.25 cos(0.3) - 0.1.
  EXPECT_NEAR(Distance(disc, OrientedBox(MakePose(0.25, 0, 0, 0, 0, 0.3), {0.1, 0.1, 0})),
              0.25 * std::cos(0.3) - 0.2, 1e-12);
  // Segments (zero-radius cylinders) crossing at right angles 1 cm apart.
  const Cylinder segment_x(MakePose(0, 0, 0, 0, kPi / 2, 0), 0.0, 1.0);
  const Cylinder segment_y(MakePose(0, 0, 0.01, kPi / 2, 0, 0), 0.0, 1.0);
  EXPECT_NEAR(Distance(segment_x, segment_y), 0.01, 1e-12);
  EXPECT_FALSE(Overlaps(segment_x, segment_y, 0.0099));
  EXPECT_TRUE(Overlaps(segment_x, segment_y, 0.0101));
  // Zero-size cylinder (a point) against a cylinder.
  const Cylinder can(MakePose(0, 0, 0.1), 0.03, 0.2);
  EXPECT_TRUE(Overlaps(can, Cylinder(MakePose(0.01, 0, 0.15, 0.3, 0, 0), 0, 0)));
  EXPECT_NEAR(Distance(can, Cylinder(MakePose(0.07, 0, 0.1, 0.3, 0, 0), 0, 0)), 0.04, 1e-12);
}

TEST(OverlapTest, AnalyticWithCylinders) {
  const OrientedBox table(MakePose(0, 0, 0.7), {0.4, 0.6, 0.015});
  const double top = 0.715;
  // A can standing on the table: cap on face.
  EXPECT_FALSE(Overlaps(table, Cylinder(MakePose(0.1, 0, top + 0.1 + 1e-7), 0.03, 0.2)));
  EXPECT_TRUE(Overlaps(table, Cylinder(MakePose(0.1, 0, top + 0.1 - 1e-7), 0.03, 0.2)));
  EXPECT_TRUE(Overlaps(table, Cylinder(MakePose(0.1, 0, top + 0.1 + 1e-7), 0.03, 0.2), 1e-6));
  // A can lying on the table: a line contact.
  const Cylinder lying(MakePose(0, 0.2, top + 0.03 + 1e-7, 0, kPi / 2, 0.4), 0.03, 0.2);
  EXPECT_FALSE(Overlaps(table, lying));
  EXPECT_NEAR(Distance(table, lying), 1e-7, 1e-10);
  // A tilted can whose rim touches the table.
  const double tilt = 0.3;
  const double rim_drop = 0.1 * std::cos(tilt) + 0.03 * std::sin(tilt);
  const Cylinder tilted(MakePose(0, 0, top + rim_drop + 2e-6, tilt, 0, 0), 0.03, 0.2);
  EXPECT_NEAR(Distance(table, tilted), 2e-6, 1e-10);
  EXPECT_FALSE(Overlaps(tilted, table, 1.9e-6));
  EXPECT_TRUE(Overlaps(tilted, table, 2.1e-6));
  // A can inside a box and a box inside a can.
  EXPECT_TRUE(
      Overlaps(OrientedBox(MakePose(0, 0, 0), {1, 1, 1}), Cylinder(MakePose(0.1, 0, 0), 0.1, 0.2)));
  EXPECT_TRUE(Overlaps(Cylinder(MakePose(0, 0, 0), 1, 2),
                       OrientedBox(MakePose(0.1, 0, 0), {0.1, 0.1, 0.1})));

  // Parallel cylinders side by side, end to end, antiparallel.
  const Cylinder c(MakePose(0, 0, 0), 0.05, 0.2);
  EXPECT_NEAR(Distance(c, Cylinder(MakePose(0.18, 0, 0.05), 0.03, 0.2)), 0.1, 1e-15);
  EXPECT_NEAR(Distance(c, Cylinder(MakePose(0.0, 0.02, 0.35), 0.03, 0.2)), 0.15, 1e-15);
  EXPECT_NEAR(Distance(c, Cylinder(MakePose(0.3, 0.4, 0.5, kPi, 0, 0), 0.05, 0.2)),
              std::hypot(0.4, 0.3), 1e-12);
  EXPECT_FALSE(Overlaps(c, Cylinder(MakePose(0.08 + 1e-7, 0, 0), 0.03, 0.2)));
  EXPECT_TRUE(Overlaps(c, Cylinder(MakePose(0.08 - 1e-7, 0, 0), 0.03, 0.2)));
  // Crossed rods: axes 2 cm + 1 mm apart, radii 1 cm each.
  const Cylinder rod_x(MakePose(0, 0, 0, 0, kPi / 2, 0), 0.01, 1.0);
  const Cylinder rod_y(MakePose(0, 0, 0.021, kPi / 2, 0, 0), 0.01, 1.0);
  EXPECT_NEAR(Distance(rod_x, rod_y), 0.001, 1e-10);
  EXPECT_FALSE(Overlaps(rod_x, rod_y, 0.00099));
  EXPECT_TRUE(Overlaps(rod_x, rod_y, 0.00101));
}

TEST(OverlapTest, RejectsBadTolerances) {
  const OrientedBox box(Eigen::Isometry3d::Identity(), {0.1, 0.1, 0.1});
  const Cylinder cylinder(Eigen::Isometry3d::Identity(), 0.1, 0.1);
  for (const double tol : {-1e-9, kNaN, kInf, -kInf}) {
    EXPECT_THROW(Overlaps(box, box, tol), std::invalid_argument);
    EXPECT_THROW(Overlaps(box, cylinder, tol), std::invalid_argument);
    EXPECT_THROW(Overlaps(cylinder, box, tol), std::invalid_argument);
    EXPECT_THROW(Overlaps(cylinder, cylinder, tol), std::invalid_argument);
    EXPECT_THROW(Overlaps(Shape(box), Shape(cylinder), tol), std::invalid_argument);
    EXPECT_THROW(ContainedIn(Shape(cylinder), box, tol), std::invalid_argument);
  }
}

// Requirement 4, boxes. Constructed: b's support point q is pushed |eps| into a face of a, far
// enough from that face's border and from the opposite face that the ball of radius |eps| around
// q is inside a. Then the depth is exactly |eps|: moving b by |eps| along n separates them (the
// face plane), and any shorter move leaves q inside both.
TEST(PenetrationDepthTest, BoxesConstructed) {
  std::mt19937_64 rng(3001);
  FailureLog failures;
  for (int n = 0; n < 400; ++n) {
    const Eigen::Vector3d h = reference::RandomHalfExtents(rng).cwiseMax(0.02);
    const OrientedBox a(PoseFrom(reference::RandomOrientation(rng), RandomUnitVector(rng)), h);
    const SurfacePoint contact = RandomSurfacePoint(rng, a, 0.4);
    const Eigen::Matrix3d R_b = reference::RelatedRotation(rng, a.pose().linear(), false);
    const Shape b0 =
        OrientedBox(PoseFrom(R_b, Eigen::Vector3d::Zero()), reference::RandomHalfExtents(rng));
    for (const double eps : {-1e-3, -5e-3}) {
      ASSERT_GE(contact.lateral_room, -eps);
      const OrientedBox b = std::get<OrientedBox>(PlaceAgainst(b0, contact, eps));
      const Eigen::Vector3d q = contact.p + eps * contact.n;
      const auto depth = PenetrationDepth(a, b);
      // Described only on failure: formatting every case would dominate the run time.
      const auto what = [&] {
        std::ostringstream out;
        out << std::setprecision(17) << "case " << n << " eps " << eps << "\n  "
            << DescribePair(a, b, 0.0);
        return out.str();
      };
      if (!depth) {
        failures.Record("no depth, " + what());
        continue;
      }
      if (!(std::abs(depth->depth_m + eps) <= 1e-9) ||
          !(std::abs(depth->direction.norm() - 1.0) <= 1e-12)) {
        failures.Record("depth " + std::to_string(depth->depth_m) + ", " + what());
        continue;
      }
      const OrientedBox separated = b.TransformedBy(
          Eigen::Isometry3d(Eigen::Translation3d((depth->depth_m + 1e-6) * depth->direction)));
      const SampledGap gap = SampleGap(a, separated, 6);
      if (Overlaps(a, separated) || !(gap.s > 0.0)) failures.Record("not separated, " + what());
      const Eigen::Vector3d t = (depth->depth_m - 1e-4) * depth->direction;
      const OrientedBox still = b.TransformedBy(Eigen::Isometry3d(Eigen::Translation3d(t)));
      // q + t is a common point: inside a (within |eps| of q) and inside the moved b.
      if (!(a.SignedDistance(q + t) <= 0.0) || !(still.SignedDistance(q + t) <= 1e-12) ||
          !Overlaps(a, still)) {
        failures.Record("separated too early, " + what());
      }
    }
  }
  EXPECT_EQ(failures.count(), 0) << failures.examples();
}

// Boxes, random overlapping pairs: the depth is the smallest overlap of the projections over
// the 15 candidate axes (computed here from the poses), no random direction does better, and
// moving b by depth + 1e-6 separates the boxes.
TEST(PenetrationDepthTest, BoxesRandom) {
  std::mt19937_64 rng(3002);
  FailureLog failures;
  int with_depth = 0;
  for (int n = 0; n < 1500; ++n) {
    const auto [sa, sb] = RandomPairNearContact(rng, true, true);
    const auto& a = std::get<OrientedBox>(sa);
    const auto& b = std::get<OrientedBox>(sb);
    const auto depth = PenetrationDepth(a, b);
    const SampledGap gap = SampleGap(sa, sb, 6);
    if (!depth) {
      if (!(gap.s > 0.0))
        failures.Record("no depth but sampled overlap\n  " + DescribePair(sa, sb, 0));
      continue;
    }
    ++with_depth;
    const Eigen::Vector3d d = b.center() - a.center();
    const auto overlap_along = [&](const Eigen::Vector3d& u) {
      return ProjectedRadius(sa, u) + ProjectedRadius(sb, u) - std::abs(d.dot(u));
    };
    double best = kInf;
    for (int i = 0; i < 3; ++i) {
      best = std::min(best, overlap_along(a.pose().linear().col(i)));
      best = std::min(best, overlap_along(b.pose().linear().col(i)));
      for (int j = 0; j < 3; ++j) {
        const Eigen::Vector3d cross = a.pose().linear().col(i).cross(b.pose().linear().col(j));
        if (cross.norm() > 1e-6) best = std::min(best, overlap_along(cross.normalized()));
      }
    }
    // Described only on failure: formatting every case would dominate the run time.
    const auto what = [&] {
      std::ostringstream out;
      out << std::setprecision(17) << "depth " << depth->depth_m << " best axis " << best << "\n  "
          << DescribePair(sa, sb, 0);
      return out.str();
    };
    if (!(std::abs(depth->depth_m - std::max(best, 0.0)) <= 1e-9)) {
      failures.Record("depth is not the smallest axis overlap, " + what());
    }
    for (int k = 0; k < 50; ++k) {
      if (overlap_along(RandomUnitVector(rng)) < depth->depth_m - 1e-9) {
        failures.Record("a random direction is shallower, " + what());
        break;
      }
    }
    if (depth->direction.dot(d) < -1e-12)
      failures.Record("direction points from b to a, " + what());
    const OrientedBox separated = b.TransformedBy(
        Eigen::Isometry3d(Eigen::Translation3d((depth->depth_m + 1e-6) * depth->direction)));
    if (Overlaps(a, separated) || !(SampleGap(sa, separated, 6).s > 0.0)) {
      failures.Record("not separated, " + what());
    }
  }
  EXPECT_EQ(failures.count(), 0) << failures.examples();
  EXPECT_GT(with_depth, 200);
  EXPECT_FALSE(PenetrationDepth(OrientedBox(Eigen::Isometry3d::Identity(), {1, 1, 1}),
                                OrientedBox(MakePose(2.001, 0, 0), {1, 1, 1})));
  const auto same = PenetrationDepth(OrientedBox(Eigen::Isometry3d::Identity(), {0.3, 0.1, 0.2}),
                                     OrientedBox(Eigen::Isometry3d::Identity(), {0.3, 0.1, 0.2}));
  ASSERT_TRUE(same);
  EXPECT_NEAR(same->depth_m, 0.2, 1e-15);
  EXPECT_NEAR(std::abs(same->direction.y()), 1.0, 1e-15);
}

// A point common to two parallel cylinders when their axial and radial ranges overlap: the middle
// of the axial overlap, on the segment between the axes in the middle of the radial overlap.
Eigen::Vector3d ParallelCommonPoint(const Cylinder& a, const Cylinder& b) {
  const Eigen::Vector3d u = a.pose().linear().col(2);
  const Eigen::Vector3d d = b.center() - a.center();
  const double axial = d.dot(u);
  const Eigen::Vector3d radial = d - axial * u;
  const double rho = radial.norm();
  const Eigen::Vector3d e = rho > 0 ? Eigen::Vector3d(radial / rho) : a.pose().linear().col(0);
  const double z = 0.5 * (std::max(-0.5 * a.height(), axial - 0.5 * b.height()) +
                          std::min(0.5 * a.height(), axial + 0.5 * b.height()));
  const double t =
      0.5 * (std::max(-a.radius(), rho - b.radius()) + std::min(a.radius(), rho + b.radius()));
  return a.center() + z * u + t * e;
}

// Requirement 4, parallel cylinders: the depth is the smaller of the axial and radial overlaps
// (computed here from projections), moving b by depth + 1e-6 separates, by depth - 1e-4 leaves a
// common point.
TEST(PenetrationDepthTest, ParallelCylinders) {
  std::mt19937_64 rng(3003);
  FailureLog failures;
  int with_depth = 0;
  for (int n = 0; n < 1500; ++n) {
    const auto [sa, sb] = RandomPairNearContact(rng, false, false);
    const auto& a = std::get<Cylinder>(sa);
    auto b = std::get<Cylinder>(sb);
    if (a.axis().cross(b.axis()).norm() > 1e-9) {
      // Make it parallel: keep b's centre and dimensions, take a's axis (either direction).
      b = Cylinder(
          PoseFrom(a.pose().linear() * reference::RotationZ(Uniform(rng, 0, 6)), b.center()),
          b.radius(), b.height());
    }
    const auto depth = PenetrationDepth(a, b);
    if (!depth) {
      if (!(SampleGap(a, b, 6).s > 0.0))
        failures.Record("no depth but sampled overlap\n  " + DescribePair(a, b, 0));
      continue;
    }
    ++with_depth;
    const Eigen::Vector3d u = a.axis();
    const Eigen::Vector3d d = b.center() - a.center();
    const Eigen::Vector3d radial = d - d.dot(u) * u;
    const auto overlap_along = [&](const Eigen::Vector3d& w) {
      return ProjectedRadius(a, w) + ProjectedRadius(b, w) - std::abs(d.dot(w));
    };
    // Coaxial: every direction across the axis is as good as any other.
    const Eigen::Vector3d across =
        radial.norm() > 1e-12 ? Eigen::Vector3d(radial.normalized()) : a.pose().linear().col(0);
    const double expected = std::min(overlap_along(u), overlap_along(across));
    // Described only on failure: formatting every case would dominate the run time.
    const auto what = [&] {
      std::ostringstream out;
      out << std::setprecision(17) << "depth " << depth->depth_m << " expected " << expected
          << "\n  " << DescribePair(a, b, 0);
      return out.str();
    };
    if (!(std::abs(depth->depth_m - std::max(expected, 0.0)) <= 1e-9))
      failures.Record("depth, " + what());
    const Cylinder separated = b.TransformedBy(
        Eigen::Isometry3d(Eigen::Translation3d((depth->depth_m + 1e-6) * depth->direction)));
    if (Overlaps(a, separated) || !(SampleGap(a, separated, 6).s > 0.0)) {
      failures.Record("not separated, " + what());
    }
    if (depth->depth_m > 2e-4) {
      const Cylinder still = b.TransformedBy(
          Eigen::Isometry3d(Eigen::Translation3d((depth->depth_m - 1e-4) * depth->direction)));
      const Eigen::Vector3d common = ParallelCommonPoint(a, still);
      if (!(a.SignedDistance(common) <= 1e-12) || !(still.SignedDistance(common) <= 1e-12) ||
          !Overlaps(a, still)) {
        failures.Record("separated too early, " + what());
      }
    }
  }
  EXPECT_EQ(failures.count(), 0) << failures.examples();
  EXPECT_GT(with_depth, 300);

  const Cylinder c(Eigen::Isometry3d::Identity(), 0.05, 0.2);
  EXPECT_THROW(PenetrationDepth(c, Cylinder(MakePose(0, 0, 0, 1e-6, 0, 0), 0.05, 0.2)),
               std::invalid_argument);
  EXPECT_NO_THROW(PenetrationDepth(c, Cylinder(MakePose(0, 0, 0, kPi, 0, 0), 0.05, 0.2)));
  EXPECT_FALSE(PenetrationDepth(c, Cylinder(MakePose(0.2, 0, 0), 0.05, 0.2)));
  const auto coaxial = PenetrationDepth(c, Cylinder(MakePose(0, 0, 0.15), 0.01, 0.2));
  ASSERT_TRUE(coaxial);
  EXPECT_NEAR(coaxial->depth_m, 0.05, 1e-15);
  EXPECT_NEAR(coaxial->direction.z(), 1.0, 1e-15);
}

// Requirement 3, ContainedIn against sampling: "contained" means every sample is inside the
// inflated box; "not contained" means a sample or an exact support point along a face normal
// sticks out.
TEST(ContainedInTest, AgainstSampling) {
  std::mt19937_64 rng(4001);
  FailureLog failures;
  int contained = 0;
  constexpr int kCases = 3000;
  for (int n = 0; n < kCases; ++n) {
    const Eigen::Vector3d h(Uniform(rng, 0.05, 0.3), Uniform(rng, 0.05, 0.3),
                            Uniform(rng, 0.05, 0.3));
    const OrientedBox outer(PoseFrom(reference::RandomOrientation(rng), RandomUnitVector(rng)), h);
    const Eigen::Vector3d offset(Uniform(rng, -1, 1) * h.x(), Uniform(rng, -1, 1) * h.y(),
                                 Uniform(rng, -1, 1) * h.z());
    const Shape inner = reference::RandomShapeOfKind(
        rng, rng() & 1, reference::RelatedRotation(rng, outer.pose().linear(), false),
        outer.pose() * (0.7 * offset));
    const double tolerance = kTolerances[rng() % kTolerances.size()];
    const bool result = ContainedIn(inner, outer, tolerance);
    contained += result;
    bool sticks_out = false;
    const reference::Solid box(outer);
    for (const auto& p : reference::Solid(inner).Sample(LargestDimension(inner) / 8).points) {
      if (result && !box.InInflatedBox(p, tolerance + kBand)) {
        failures.Record("sample outside\n  " + DescribePair(inner, outer, tolerance));
        break;
      }
      sticks_out = sticks_out || !box.InInflatedBox(p, tolerance);
    }
    for (int k = 0; k < 3 && !result; ++k) {
      for (const double sign : {-1.0, 1.0}) {
        const Eigen::Vector3d u = sign * outer.pose().linear().col(k);
        sticks_out =
            sticks_out || !box.InInflatedBox(reference::ToP3(SupportPoint(inner, u)), tolerance);
      }
    }
    if (!result && !sticks_out)
      failures.Record("nothing sticks out\n  " + DescribePair(inner, outer, tolerance));
  }
  EXPECT_EQ(failures.count(), 0) << failures.examples();
  EXPECT_GT(contained, kCases / 5);
  EXPECT_LT(contained, kCases * 4 / 5);
}

// Constructed: the inner shape's extreme point along one face normal is placed eps beyond that
// face; it is contained exactly when eps <= tolerance.
TEST(ContainedInTest, ExactFaceContact) {
  std::mt19937_64 rng(4002);
  int checked = 0;
  for (int n = 0; n < 500; ++n) {
    const OrientedBox outer(PoseFrom(reference::RandomOrientation(rng), RandomUnitVector(rng)),
                            {0.3, 0.3, 0.3});
    const int k = static_cast<int>(rng() % 3);
    const Eigen::Vector3d u = ((rng() & 1) ? 1.0 : -1.0) * outer.pose().linear().col(k);
    const Eigen::Matrix3d R = reference::RelatedRotation(rng, outer.pose().linear(), false);
    // Small enough (<= 0.1 from its centre in any direction) to stay clear of the other faces.
    const Shape inner0 =
        (rng() & 1) ? Shape(OrientedBox(PoseFrom(R, Eigen::Vector3d::Zero()), {0.05, 0.04, 0.03}))
                    : Shape(Cylinder(PoseFrom(R, Eigen::Vector3d::Zero()), 0.04, 0.1));
    for (const double eps : {-1e-3, -1e-7, 1e-7, 1e-3 - 2e-8, 1e-3 + 2e-8, 6e-3}) {
      const Eigen::Vector3d face_point = outer.center() + 0.3 * u;
      const Shape inner =
          WithPose(inner0, PoseFrom(R, face_point + eps * u - SupportPoint(inner0, u)));
      for (const double tolerance : kTolerances) {
        if (std::abs(eps - tolerance) <= 1e-8) continue;
        EXPECT_EQ(ContainedIn(inner, outer, tolerance), eps <= tolerance)
            << "eps " << eps << " tolerance " << tolerance << "\n  "
            << DescribePair(inner, outer, tolerance);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 8000);
  const OrientedBox box(MakePose(0, 0, 0, 0.1, 0.2, 0.3), {0.1, 0.2, 0.3});
  EXPECT_TRUE(ContainedIn(box, box));
  EXPECT_TRUE(ContainedIn(Shrunk(box, 0.001), box));
  EXPECT_FALSE(ContainedIn(box, std::get<OrientedBox>(Shrunk(box, 0.001))));
  EXPECT_TRUE(ContainedIn(box, std::get<OrientedBox>(Shrunk(box, 0.001)), 0.001));
}

}  // namespace
}  // namespace pickplace::worldmodel
