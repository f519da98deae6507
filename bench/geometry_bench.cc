// Side-by-side timings of worldmodel's overlap and distance tests and FCL's (fcl::collide and
// fcl::distance with FCL's default settings, libccd GJK), on the same seeded random pairs placed
// around contact. Each FCL benchmark also reports, as counters, on how many pairs FCL's answer
// differs from ours. (Which one is right is for the tests to say: tests/worldmodel checks ours
// against brute-force sampling.)

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include "worldmodel/overlap.h"
#include "worldmodel/shape.h"

namespace pickplace::worldmodel {
namespace {

constexpr int kPairs = 4096;
constexpr std::uint64_t kSeed = 20240611;
// FCL's GJK stops at a 1e-6 relative tolerance: distance answers closer than this agree.
constexpr double kDistanceAgreement_m = 1e-6;

Eigen::Isometry3d RandomPose(std::mt19937_64& rng, const Eigen::Vector3d& centre) {
  std::normal_distribution<double> normal;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng))
                   .normalized()
                   .toRotationMatrix();
  X.translation() = centre;
  return X;
}

Eigen::Vector3d RandomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  return Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
}

Shape RandomShape(std::mt19937_64& rng, bool box, const Eigen::Vector3d& centre) {
  std::uniform_real_distribution<double> size(0.01, 0.3);
  if (box) return OrientedBox(RandomPose(rng, centre), {size(rng), size(rng), size(rng)});
  return Cylinder(RandomPose(rng, centre), size(rng), 2.0 * size(rng));
}

// A pair whose projections on a random direction touch, then pushed together by up to a quarter
// of that reach or apart by up to 2%: about half overlap, and many lie within millimetres of
// contact.
struct Pair {
  Shape a;
  Shape b;
};

std::vector<Pair> MakePairs(bool b_is_box, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> offset(-0.25, 0.02);
  std::vector<Pair> pairs;
  pairs.reserve(kPairs);
  while (static_cast<int>(pairs.size()) < kPairs) {
    const Shape a = RandomShape(rng, true, Eigen::Vector3d::Zero());
    const Shape b0 = RandomShape(rng, b_is_box, Eigen::Vector3d::Zero());
    const Eigen::Vector3d u = RandomUnit(rng);
    const double reach = Support(a, u).dot(u) - Support(b0, -u).dot(u);
    Eigen::Isometry3d X_b = PoseOf(b0);
    X_b.translation() = (1.0 + offset(rng)) * reach * u;
    pairs.push_back({a, WithPose(b0, X_b)});
  }
  return pairs;
}

// Pairs at contact: b's extreme point towards a face of a sits a random -10 .. 10 um off that
// face, so half touch by at most 10 um and half miss by at most 10 um (the plane of the face
// separates them). This is where tolerances and termination rules show.
std::vector<Pair> MakeContactPairs(bool b_is_box, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> lateral(-0.9, 0.9);
  std::uniform_real_distribution<double> eps(-1e-5, 1e-5);
  std::vector<Pair> pairs;
  pairs.reserve(kPairs);
  while (static_cast<int>(pairs.size()) < kPairs) {
    const Shape a = RandomShape(rng, true, Eigen::Vector3d::Zero());
    const auto& box = std::get<OrientedBox>(a);
    const int k = static_cast<int>(rng() % 3);
    const double sign = (rng() & 1) ? 1.0 : -1.0;
    Eigen::Vector3d p_box =
        box.half_extents().cwiseProduct(Eigen::Vector3d(lateral(rng), lateral(rng), lateral(rng)));
    p_box[k] = sign * box.half_extents()[k];
    const Eigen::Vector3d p = box.pose() * p_box;
    const Eigen::Vector3d n = sign * box.pose().linear().col(k);
    const Shape b0 = RandomShape(rng, b_is_box, Eigen::Vector3d::Zero());
    Eigen::Isometry3d X_b = PoseOf(b0);
    X_b.translation() = p + eps(rng) * n - Support(b0, -n);
    pairs.push_back({a, WithPose(b0, X_b)});
  }
  return pairs;
}

const std::vector<Pair>& BoxBoxContactPairs() {
  static const std::vector<Pair> pairs = MakeContactPairs(true, kSeed + 2);
  return pairs;
}

const std::vector<Pair>& BoxCylinderContactPairs() {
  static const std::vector<Pair> pairs = MakeContactPairs(false, kSeed + 3);
  return pairs;
}

const std::vector<Pair>& BoxBoxPairs() {
  static const std::vector<Pair> pairs = MakePairs(true, kSeed);
  return pairs;
}

const std::vector<Pair>& BoxCylinderPairs() {
  static const std::vector<Pair> pairs = MakePairs(false, kSeed + 1);
  return pairs;
}

// The same pair as FCL objects (FCL's boxes take full side lengths; its cylinders, like ours, are
// centred with their axis along z).
struct FclPair {
  std::shared_ptr<fcl::CollisionGeometryd> a;
  std::shared_ptr<fcl::CollisionGeometryd> b;
  fcl::Transform3d X_a;
  fcl::Transform3d X_b;
};

std::shared_ptr<fcl::CollisionGeometryd> ToFcl(const Shape& shape) {
  if (const auto* box = std::get_if<OrientedBox>(&shape)) {
    return std::make_shared<fcl::Boxd>(box->size());
  }
  const auto& c = std::get<Cylinder>(shape);
  return std::make_shared<fcl::Cylinderd>(c.radius(), c.height());
}

std::vector<FclPair> ToFcl(const std::vector<Pair>& pairs) {
  std::vector<FclPair> result;
  result.reserve(pairs.size());
  for (const Pair& p : pairs) {
    result.push_back({ToFcl(p.a), ToFcl(p.b), fcl::Transform3d(PoseOf(p.a).matrix()),
                      fcl::Transform3d(PoseOf(p.b).matrix())});
  }
  return result;
}

bool FclCollide(const FclPair& p) {
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  fcl::collide(p.a.get(), p.X_a, p.b.get(), p.X_b, request, result);
  return result.isCollision();
}

double FclDistance(const FclPair& p) {
  fcl::DistanceRequestd request;
  fcl::DistanceResultd result;
  // FCL reports -1 (or a negative depth) for overlapping shapes; ours reports 0.
  return std::max(fcl::distance(p.a.get(), p.X_a, p.b.get(), p.X_b, request, result), 0.0);
}

void BM_OursOverlaps(benchmark::State& state, const std::vector<Pair>& (*pairs)()) {
  const std::vector<Pair>& data = pairs();
  std::size_t i = 0;
  int overlapping = 0;
  for (const Pair& p : data) overlapping += Overlaps(p.a, p.b);
  for (auto _ : state) {
    const Pair& p = data[i++ % data.size()];
    benchmark::DoNotOptimize(Overlaps(p.a, p.b));
  }
  state.counters["pairs"] = static_cast<double>(data.size());
  state.counters["overlapping"] = overlapping;
}

// Also counts the pairs where FCL's verdict differs from ours: those we call overlapping (and
// how many of them still overlap after both shapes shrink by 0.5 um, i.e. interpenetrate by more
// than about 1 um), and those we call apart (and the largest of their distances).
void BM_FclCollide(benchmark::State& state, const std::vector<Pair>& (*pairs)()) {
  const std::vector<Pair>& data = pairs();
  const std::vector<FclPair> fcl_data = ToFcl(data);
  int fcl_apart_we_overlap = 0;
  int fcl_apart_we_overlap_deeper_1um = 0;
  int fcl_overlap_we_apart = 0;
  double fcl_overlap_we_apart_max_gap = 0.0;
  for (std::size_t k = 0; k < data.size(); ++k) {
    const Pair& p = data[k];
    const bool ours = Overlaps(p.a, p.b);
    if (FclCollide(fcl_data[k]) == ours) continue;
    if (ours) {
      ++fcl_apart_we_overlap;
      fcl_apart_we_overlap_deeper_1um += Overlaps(Shrunk(p.a, 0.5e-6), Shrunk(p.b, 0.5e-6));
    } else {
      ++fcl_overlap_we_apart;
      fcl_overlap_we_apart_max_gap = std::max(fcl_overlap_we_apart_max_gap, Distance(p.a, p.b));
    }
  }
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(FclCollide(fcl_data[i++ % fcl_data.size()]));
  }
  state.counters["pairs"] = static_cast<double>(data.size());
  state.counters["fcl_apart_we_overlap"] = fcl_apart_we_overlap;
  state.counters["..._deeper_1um"] = fcl_apart_we_overlap_deeper_1um;
  state.counters["fcl_overlap_we_apart"] = fcl_overlap_we_apart;
  state.counters["..._max_gap_m"] = fcl_overlap_we_apart_max_gap;
}

void BM_OursDistance(benchmark::State& state, const std::vector<Pair>& (*pairs)()) {
  const std::vector<Pair>& data = pairs();
  std::size_t i = 0;
  for (auto _ : state) {
    const Pair& p = data[i++ % data.size()];
    benchmark::DoNotOptimize(Distance(p.a, p.b));
  }
  state.counters["pairs"] = static_cast<double>(data.size());
}

void BM_FclDistance(benchmark::State& state, const std::vector<Pair>& (*pairs)()) {
  const std::vector<Pair>& data = pairs();
  const std::vector<FclPair> fcl_data = ToFcl(data);
  int disagree = 0;
  double worst = 0.0;
  for (std::size_t k = 0; k < data.size(); ++k) {
    const double difference = std::abs(FclDistance(fcl_data[k]) - Distance(data[k].a, data[k].b));
    worst = std::max(worst, difference);
    disagree += difference > kDistanceAgreement_m;
  }
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(FclDistance(fcl_data[i++ % fcl_data.size()]));
  }
  state.counters["pairs"] = static_cast<double>(data.size());
  state.counters["disagree>1um"] = disagree;
  state.counters["worst_difference_m"] = worst;
}

BENCHMARK_CAPTURE(BM_OursOverlaps, box_box, BoxBoxPairs);
BENCHMARK_CAPTURE(BM_FclCollide, box_box, BoxBoxPairs);
BENCHMARK_CAPTURE(BM_OursOverlaps, box_box_contact, BoxBoxContactPairs);
BENCHMARK_CAPTURE(BM_FclCollide, box_box_contact, BoxBoxContactPairs);
BENCHMARK_CAPTURE(BM_OursOverlaps, box_cylinder, BoxCylinderPairs);
BENCHMARK_CAPTURE(BM_FclCollide, box_cylinder, BoxCylinderPairs);
BENCHMARK_CAPTURE(BM_OursOverlaps, box_cylinder_contact, BoxCylinderContactPairs);
BENCHMARK_CAPTURE(BM_FclCollide, box_cylinder_contact, BoxCylinderContactPairs);
BENCHMARK_CAPTURE(BM_OursDistance, box_box, BoxBoxPairs);
BENCHMARK_CAPTURE(BM_FclDistance, box_box, BoxBoxPairs);
BENCHMARK_CAPTURE(BM_OursDistance, box_cylinder, BoxCylinderPairs);
BENCHMARK_CAPTURE(BM_FclDistance, box_cylinder, BoxCylinderPairs);
BENCHMARK_CAPTURE(BM_OursDistance, box_cylinder_contact, BoxCylinderContactPairs);
BENCHMARK_CAPTURE(BM_FclDistance, box_cylinder_contact, BoxCylinderContactPairs);

}  // namespace
}  // namespace pickplace::worldmodel

BENCHMARK_MAIN();
