#include "planning/motion/collision_checker.h"

#include <cmath>
#include <map>
#include <random>
#include <set>
#include <tuple>

#include <gtest/gtest.h>

#include "tests/planning/motion/fcl_reference.h"
#include "worldmodel/overlap.h"
#include "worldmodel/robot/pr2_model.h"

namespace pickplace::planning::motion {
namespace {

using worldmodel::CollisionExceptions;
using worldmodel::CollisionHit;
using worldmodel::CollisionLayer;
using worldmodel::CollisionMap;
using worldmodel::Cylinder;
using worldmodel::KnownKind;
using worldmodel::KnownObject;
using worldmodel::OrientedBox;
using worldmodel::Shape;

Eigen::Isometry3d At(double x, double y, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

OrientedBox Box(double x, double y, double z, double sx, double sy, double sz) {
  return OrientedBox(At(x, y, z), Eigen::Vector3d(sx, sy, sz) / 2);
}

// A table scene like the swap scene: table top at 0.75, a cabinet wall, two movable objects, a
// stereo blob in free space, stereo noise 1.7 cm above the table top, a laser floor, a laser blob
// and a laser wall.
void FillMap(CollisionMap& map, std::uint64_t seed) {
  std::vector<KnownObject> known = {
      {"table", KnownKind::kTable, Box(0.95, -0.3, 0.735, 0.8, 1.2, 0.03), false},
      {"cabinet_left", KnownKind::kCabinet, Box(0.8, 0.1, 1.0, 0.33, 0.03, 0.5), false},
      {"thing1", KnownKind::kObject, Box(0.7, -0.2, 0.7875, 0.05, 0.07, 0.075), true},
      {"thing0", KnownKind::kObject, Cylinder(At(0.85, -0.4, 0.7925), 0.033, 0.085), true},
  };
  map.SetKnownObjects(known);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector3d> stereo;
  for (int i = 0; i < 2500; ++i) {
    const Eigen::Vector3d d(u(rng), u(rng), u(rng));
    if (d.norm() <= 1.0) stereo.push_back(Eigen::Vector3d(0.55, -0.65, 1.05) + 0.07 * d);
  }
  for (int i = 0; i < 400; ++i) {  // table-top noise, inside the 2 cm support band
    stereo.push_back({0.75 + 0.1 * u(rng), -0.55 + 0.1 * u(rng), 0.767 + 0.002 * u(rng)});
  }
  for (int i = 0; i < 300; ++i) {  // a thin pole, far from the known objects
    stereo.push_back({0.45 + 0.005 * u(rng), -0.05 + 0.005 * u(rng), 1.2 + 0.25 * u(rng)});
  }
  map.SetStereoPoints(stereo);
  std::vector<Eigen::Vector3d> laser;
  for (double x = -0.2; x <= 1.2; x += 0.02) {
    for (double y = -1.1; y <= 0.3; y += 0.02) laser.push_back({x, y, -0.051 + 0.004 * u(rng)});
  }
  for (int i = 0; i < 1500; ++i) {
    const Eigen::Vector3d d(u(rng), u(rng), u(rng));
    if (d.norm() <= 1.0) laser.push_back(Eigen::Vector3d(0.45, -0.95, 0.55) + 0.08 * d);
  }
  for (double y = -0.8; y <= 0.4; y += 0.02) {
    for (double z = 0.2; z <= 1.4; z += 0.02) laser.push_back({1.3, y, z});
  }
  map.SetLaserPoints(laser, Eigen::Vector3d(0.0, 0.0, 1.3));
}

/// Independent exact answers: every world part a sphere touches, by brute force over the map's
/// known objects and voxel centres (the map's own semantics: cubes, the support band by cell
/// centre).
class BruteForce {
 public:
  explicit BruteForce(const CollisionMap& map)
      : map_(map), stereo_(map.StereoVoxelCentres()), laser_(map.LaserCellCentres()) {
    for (const auto& c : stereo_) stereo_buckets_[Bucket(c)].push_back(c);
    for (const auto& c : laser_) laser_buckets_[Bucket(c)].push_back(c);
  }

  bool Ignored(const KnownObject& k, const CollisionExceptions& e) const {
    return e.ignore_objects.count(k.id) || (e.support_surface && *e.support_surface == k.id);
  }
  // The band rule: cells within the band of any known object named by the support or the noise
  // surface are excused.
  bool NearSupport(const CollisionExceptions& e, const Eigen::Vector3d& c) const {
    for (const auto* id : {&e.support_surface, &e.noise_surface}) {
      if (!*id) continue;
      for (const auto& k : map_.known_objects()) {
        if (k.id == **id && worldmodel::SignedDistance(k.shape, c) <= e.support_band_m) return true;
      }
    }
    return false;
  }
  static double CubeDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& c, double h) {
    return ((p - c).cwiseAbs().array() - h).max(0.0).matrix().norm();
  }
  /// (layer, id) of every part, with the margin by which it is touched (r - distance).
  std::set<std::pair<int, std::string>> Sphere(const Eigen::Vector3d& p, double r,
                                               const CollisionExceptions& e,
                                               double slack = 0.0) const {
    std::set<std::pair<int, std::string>> out;
    for (const auto& k : map_.known_objects()) {
      if (!Ignored(k, e) && worldmodel::SignedDistance(k.shape, p) <= r + slack) {
        out.insert({1, k.id});
      }
    }
    // Every cell centre in the buckets the sphere's bounds reach (a plain 10 cm hash of the
    // centres, only to keep the brute force fast).
    const auto any = [&](const Buckets& buckets, double edge) {
      const double reach = r + slack + edge;
      const Eigen::Vector3i a = Bucket(p - Eigen::Vector3d::Constant(reach));
      const Eigen::Vector3i b = Bucket(p + Eigen::Vector3d::Constant(reach));
      for (int x = a.x(); x <= b.x(); ++x) {
        for (int y = a.y(); y <= b.y(); ++y) {
          for (int z = a.z(); z <= b.z(); ++z) {
            const auto it = buckets.find({x, y, z});
            if (it == buckets.end()) continue;
            for (const auto& c : it->second) {
              if (CubeDistance(p, c, edge / 2) <= r + slack && !NearSupport(e, c)) return true;
            }
          }
        }
      }
      return false;
    };
    if (!e.ignore_stereo_points && any(stereo_buckets_, map_.params().stereo_voxel_m)) {
      out.insert({2, ""});
    }
    if (!e.ignore_laser_points && any(laser_buckets_, map_.params().laser_resolution_m)) {
      out.insert({3, ""});
    }
    return out;
  }
  /// Held-object parts: overlap with objects (own id ignored) and with cubes.
  std::set<std::pair<int, std::string>> Held(const Shape& s, const std::string& own,
                                             const CollisionExceptions& e) const {
    std::set<std::pair<int, std::string>> out;
    for (const auto& k : map_.known_objects()) {
      if (k.id != own && !Ignored(k, e) && worldmodel::Overlaps(s, k.shape)) out.insert({1, k.id});
    }
    const auto any = [&](const std::vector<Eigen::Vector3d>& cells, double edge) {
      for (const auto& c : cells) {
        if (worldmodel::SignedDistance(s, c) > edge) continue;
        if (worldmodel::Overlaps(s, Shape(OrientedBox(At(c.x(), c.y(), c.z()),
                                                      Eigen::Vector3d::Constant(edge / 2)))) &&
            !NearSupport(e, c)) {
          return true;
        }
      }
      return false;
    };
    if (!e.ignore_stereo_points && any(stereo_, map_.params().stereo_voxel_m)) out.insert({2, ""});
    if (!e.ignore_laser_points && any(laser_, map_.params().laser_resolution_m)) {
      out.insert({3, ""});
    }
    return out;
  }
  const std::vector<Eigen::Vector3d>& stereo() const { return stereo_; }
  const std::vector<Eigen::Vector3d>& laser() const { return laser_; }

 private:
  struct Less {
    bool operator()(const Eigen::Vector3i& a, const Eigen::Vector3i& b) const {
      return std::tie(a.x(), a.y(), a.z()) < std::tie(b.x(), b.y(), b.z());
    }
  };
  using Buckets = std::map<Eigen::Vector3i, std::vector<Eigen::Vector3d>, Less>;
  static Eigen::Vector3i Bucket(const Eigen::Vector3d& p) {
    return (p / 0.1).array().floor().cast<int>().matrix();
  }
  const CollisionMap& map_;
  std::vector<Eigen::Vector3d> stereo_, laser_;
  Buckets stereo_buckets_, laser_buckets_;
};

std::set<std::pair<int, std::string>> AsSet(const std::vector<CollisionHit>& hits) {
  std::set<std::pair<int, std::string>> out;
  for (const auto& h : hits) out.insert({static_cast<int>(h.layer), h.object_id});
  return out;
}

class CollisionCheckerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    map_ = new CollisionMap();
    FillMap(*map_, 7);
    checker_ = new CollisionChecker(*map_);
    brute_ = new BruteForce(*map_);
  }
  static void TearDownTestSuite() {
    delete brute_;
    delete checker_;
    delete map_;
  }
  static CollisionMap* map_;
  static CollisionChecker* checker_;
  static BruteForce* brute_;
};
CollisionMap* CollisionCheckerTest::map_ = nullptr;
CollisionChecker* CollisionCheckerTest::checker_ = nullptr;
BruteForce* CollisionCheckerTest::brute_ = nullptr;

TEST_F(CollisionCheckerTest, TheSceneHasAllThreeLayers) {
  EXPECT_GT(map_->stereo_voxel_count(), 500u);
  EXPECT_GT(map_->laser_cell_count(), 3000u);
  const auto s = checker_->stats();
  EXPECT_DOUBLE_EQ(s.cell_m, 0.01);
  EXPECT_TRUE(s.fast_kinematics);
  EXPECT_TRUE(s.fast_spheres);
  EXPECT_TRUE(s.fast_body);
  // The grid holds the arm's reach from the shoulder for every torso value, clipped to the
  // obstacles' bounds grown by the stored range: here from below the laser floor (z -0.05) to
  // above the stereo pole's top (z 1.45), and no farther.
  EXPECT_LT(s.grid_min_base.z(), -0.051 - 0.255);
  EXPECT_GT(s.grid_max_base.z(), 1.45 + 0.255);
  EXPECT_LT(s.grid_max_base.z(), 1.45 + 0.3);
  EXPECT_GT(s.grid_min_base.x(), -0.2 - 0.3);
}

// Every layer and every exception, one sphere at a time, against the brute force.
TEST_F(CollisionCheckerTest, OneSphereInEachLayer) {
  const CollisionExceptions none;
  // Layer 1: just above the table top, touching it.
  EXPECT_EQ(AsSet(checker_->SphereContacts({1.0, -0.9, 0.79}, 0.045, none)),
            (std::set<std::pair<int, std::string>>{{1, "table"}}));
  EXPECT_TRUE(checker_->SphereContacts({1.0, -0.9, 0.80}, 0.045, none).empty());
  // Layer 1, movable: the cylinder.
  EXPECT_EQ(AsSet(checker_->SphereContacts({0.85, -0.4, 0.86}, 0.03, none)),
            (std::set<std::pair<int, std::string>>{{1, "thing0"}}));
  // Layer 2: the stereo blob.
  EXPECT_EQ(AsSet(checker_->SphereContacts({0.55, -0.65, 1.05}, 0.02, none)),
            (std::set<std::pair<int, std::string>>{{2, ""}}));
  // Layer 3: the laser blob and the floor.
  EXPECT_EQ(AsSet(checker_->SphereContacts({0.45, -0.95, 0.55}, 0.02, none)),
            (std::set<std::pair<int, std::string>>{{3, ""}}));
  EXPECT_EQ(AsSet(checker_->SphereContacts({0.0, -0.6, 0.0}, 0.06, none)),
            (std::set<std::pair<int, std::string>>{{3, ""}}));
}

TEST_F(CollisionCheckerTest, EachExceptionRemovesExactlyItsPart) {
  const Eigen::Vector3d on_thing1(0.7, -0.2, 0.84);
  CollisionExceptions e;
  ASSERT_TRUE(checker_->SpheresInCollision({{on_thing1, 0.02, 0}}, e));
  e.ignore_objects = {"thing1"};
  EXPECT_FALSE(checker_->SpheresInCollision({{on_thing1, 0.02, 0}}, e));

  const Eigen::Vector3d in_blob(0.55, -0.65, 1.05);
  e = {};
  e.ignore_stereo_points = true;
  EXPECT_FALSE(checker_->SpheresInCollision({{in_blob, 0.03, 0}}, e));
  e = {};
  EXPECT_TRUE(checker_->SpheresInCollision({{in_blob, 0.03, 0}}, e));

  const Eigen::Vector3d in_laser(0.45, -0.95, 0.55);
  e = {};
  e.ignore_laser_points = true;
  EXPECT_FALSE(checker_->SpheresInCollision({{in_laser, 0.03, 0}}, e));
  e = {};
  EXPECT_TRUE(checker_->SpheresInCollision({{in_laser, 0.03, 0}}, e));

  // Support surface: the table and the noise in the band above it are excused, nothing else.
  // (The noise voxels' centres lie 1.5 cm above the table top.)
  const Eigen::Vector3d on_noise(0.75, -0.55, 0.78);
  const double r_noise = 0.031;
  e = {};
  EXPECT_EQ(AsSet(checker_->SphereContacts(on_noise, r_noise, e)),
            (std::set<std::pair<int, std::string>>{{1, "table"}, {2, ""}}));
  e.support_surface = "table";
  EXPECT_TRUE(checker_->SphereContacts(on_noise, r_noise, e).empty());
  // A narrower band no longer covers the noise.
  e.support_band_m = 0.005;
  EXPECT_EQ(AsSet(checker_->SphereContacts(on_noise, r_noise, e)),
            (std::set<std::pair<int, std::string>>{{2, ""}}));
  // The support rule does not excuse other objects.
  e = {};
  e.support_surface = "table";
  EXPECT_TRUE(checker_->SpheresInCollision({{on_thing1, 0.02, 0}}, e));
  // The noise surface excuses the noise in its band but still collides itself.
  e = {};
  e.noise_surface = "table";
  EXPECT_EQ(AsSet(checker_->SphereContacts(on_noise, r_noise, e)),
            (std::set<std::pair<int, std::string>>{{1, "table"}}));
  // An unknown support id excuses nothing.
  e = {};
  e.support_surface = "no_such_object";
  EXPECT_EQ(AsSet(checker_->SphereContacts(on_noise, r_noise, e)),
            (std::set<std::pair<int, std::string>>{{1, "table"}, {2, ""}}));
}

TEST_F(CollisionCheckerTest, BadSpheresThrow) {
  EXPECT_THROW(checker_->SphereContacts({NAN, 0, 0}, 0.1), std::invalid_argument);
  EXPECT_THROW(checker_->SpheresInCollision({{{0, 0, 0}, -0.1, 0}}), std::invalid_argument);
  RobotState s;
  s.q[3] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(checker_->InCollision(s), std::invalid_argument);
  EXPECT_THROW(checker_->Contacts(s), std::invalid_argument);
}

// Thousands of seeded spheres, half placed just around obstacle surfaces, some outside the grid,
// under each exception set: the contacts must equal the brute force's (no false "free", and no
// false contact farther than 1e-6 m from touching).
TEST_F(CollisionCheckerTest, RandomSpheresAgreeWithBruteForce) {
  std::vector<CollisionExceptions> rules(7);
  rules[6].noise_surface = "table";
  rules[6].support_band_m = 0.03;
  rules[1].ignore_stereo_points = true;
  rules[2].ignore_laser_points = true;
  rules[3].ignore_objects = {"thing1", "cabinet_left"};
  rules[4].support_surface = "table";
  rules[5].support_surface = "table";
  rules[5].ignore_stereo_points = true;
  rules[5].ignore_objects = {"thing0"};
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto& stereo = brute_->stereo();
  const auto& laser = brute_->laser();
  int hits = 0, total = 0;
  for (int i = 0; i < 4000; ++i) {
    const double r = 0.005 + 0.2 * u(rng);
    Eigen::Vector3d p;
    const int kind = i % 4;
    if (kind == 0) {  // anywhere, some of it outside the grid
      p = {-1.5 + 4.0 * u(rng), -2.0 + 3.5 * u(rng), -0.6 + 3.0 * u(rng)};
    } else {  // at radius r (+- 1.5 cm) from a voxel, a laser cell or a known surface
      Eigen::Vector3d anchor;
      if (kind == 1) {
        anchor = stereo[static_cast<std::size_t>(u(rng) * stereo.size()) % stereo.size()];
      } else if (kind == 2) {
        anchor = laser[static_cast<std::size_t>(u(rng) * laser.size()) % laser.size()];
      } else {
        const auto pts = worldmodel::SampleShapeSurface(
            map_->known_objects()[i % map_->known_objects().size()].shape, 0.05);
        anchor = pts[static_cast<std::size_t>(u(rng) * pts.size()) % pts.size()];
      }
      Eigen::Vector3d d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
      d.normalize();
      p = anchor + (r + 0.03 * (u(rng) - 0.5)) * d;
    }
    for (const auto& e : rules) {
      const auto expected = brute_->Sphere(p, r, e);
      const auto got = AsSet(checker_->SphereContacts(p, r, e));
      // No false free: every exact contact is reported.
      for (const auto& x : expected) {
        ASSERT_TRUE(got.count(x)) << "missed layer " << x.first << " '" << x.second
                                  << "' for sphere " << p.transpose() << " r " << r;
      }
      // Tight: nothing reported that is not within 1e-6 of touching.
      const auto loose = brute_->Sphere(p, r, e, 1e-6);
      for (const auto& x : got) {
        ASSERT_TRUE(loose.count(x)) << "extra layer " << x.first << " '" << x.second << "'";
      }
      // And the boolean query agrees with the brute force and (where it is quick enough) with the
      // map's own exact query.
      ASSERT_EQ(checker_->SpheresInCollision({{p, r, 0}}, e), !got.empty());
      if (r < 0.08 && i % 3 == 0) {
        ASSERT_EQ(map_->CheckSphere(p, r, e).has_value(), !expected.empty());
      }
      hits += !expected.empty();
      ++total;
    }
  }
  // Both outcomes are well represented.
  EXPECT_GT(hits, total / 5);
  EXPECT_LT(hits, total * 4 / 5);
}

// ---- whole robot states ----

worldmodel::ArmJoints RandomJoints(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  worldmodel::ArmJoints q{};
  const auto& joints = worldmodel::Pr2RightArmJoints();
  for (int j = 0; j < 7; ++j) {
    q[j] = joints[j].continuous ? -M_PI + 2 * M_PI * u(rng)
                                : joints[j].lower + (joints[j].upper - joints[j].lower) * u(rng);
  }
  return q;
}

using ContactKey = std::tuple<int, int, bool, int, std::string>;  // part, link, self, layer, id

std::set<ContactKey> Keys(const std::vector<CollisionContact>& contacts) {
  std::set<ContactKey> out;
  for (const auto& c : contacts) {
    out.insert(
        {static_cast<int>(c.part), c.link, c.self, static_cast<int>(c.hit.layer), c.hit.object_id});
  }
  return out;
}

/// The brute-force contacts of a state (RightArmSpheres, RobotBodyBoxes, the map), with slack.
std::set<ContactKey> BruteContacts(
    const BruteForce& brute, const RobotState& s, const CollisionQuery& query, double slack,
    double padding_m = worldmodel::RobotCollisionParams{}.padding_m) {
  worldmodel::RobotCollisionParams p;
  p.gripper_opening_m = s.gripper_opening_m;
  p.padding_m = padding_m;
  std::set<ContactKey> out;
  CollisionExceptions arm = query.arm;
  if (s.held) arm.ignore_objects.insert(s.held->id);
  const auto body = worldmodel::RobotBodyBoxes(s.torso_m, p);
  for (const auto& sph : worldmodel::RightArmSpheres(s.torso_m, s.q, p)) {
    for (const auto& [layer, id] : brute.Sphere(sph.centre, sph.radius_m, arm, slack)) {
      out.insert({0, sph.link, false, layer, id});
    }
    if (query.check_self) {
      for (const auto& b : body) {
        if (b.SignedDistance(sph.centre) <= sph.radius_m + slack) {
          out.insert({0, sph.link, true, 1, kRobotBodyId});
        }
      }
    }
  }
  if (s.held) {
    const Shape shape = worldmodel::TransformShape(s.held->shape_tool,
                                                   worldmodel::RightArmToolPose(s.torso_m, s.q));
    for (const auto& [layer, id] : brute.Held(shape, s.held->id, query.held)) {
      out.insert({1, -1, false, layer, id});
    }
    if (query.check_self) {
      for (const auto& b : body) {
        if (worldmodel::Overlaps(shape, Shape(b))) out.insert({1, -1, true, 1, kRobotBodyId});
      }
    }
  }
  return out;
}

// Random configurations (torso and joints within limits), with and without a held box, under
// several queries: InCollision equals "the brute force finds a contact", and Contacts lists
// exactly the brute-force contacts.
TEST_F(CollisionCheckerTest, RandomStatesAgreeWithBruteForce) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<CollisionQuery> queries(5);
  queries[4].arm.noise_surface = "table";
  queries[4].held.noise_surface = "cabinet_left";
  queries[1].arm.ignore_objects = {"thing1"};
  queries[1].held.support_surface = "table";
  queries[1].held.ignore_stereo_points = true;
  queries[2].check_self = false;
  queries[3].arm.ignore_laser_points = true;
  queries[3].arm.ignore_stereo_points = true;
  int colliding = 0, self = 0, held_hits = 0, total = 0;
  for (int i = 0; i < 2500; ++i) {
    RobotState s;
    s.torso_m = 0.33 * u(rng);
    s.q = RandomJoints(rng);
    s.gripper_opening_m = i % 3 == 0 ? 0.09 : 0.09 * u(rng);
    if (i % 2 == 0) {
      const Eigen::Vector3d size(0.04 + 0.06 * u(rng), 0.03 + 0.05 * u(rng), 0.05 + 0.1 * u(rng));
      s.held = HeldObject{i % 4 == 0 ? "thing1" : "carried",
                          OrientedBox(At(0.5 * size.x(), 0, 0), size / 2)};
    }
    const CollisionQuery& q = queries[i % queries.size()];
    const auto expected = BruteContacts(*brute_, s, q, 0.0);
    const auto got = Keys(checker_->Contacts(s, q));
    for (const auto& k : expected) {
      ASSERT_TRUE(got.count(k)) << "state " << i << ": missed contact part " << std::get<0>(k)
                                << " link " << std::get<1>(k) << " self " << std::get<2>(k)
                                << " layer " << std::get<3>(k) << " '" << std::get<4>(k) << "'";
    }
    const auto loose = BruteContacts(*brute_, s, q, 1e-6);
    for (const auto& k : got) {
      // Held-object contacts have no slack in the brute force; only arm ones may be within 1e-6.
      ASSERT_TRUE(loose.count(k) || expected.count(k)) << "state " << i << ": extra contact";
    }
    ASSERT_EQ(checker_->InCollision(s, q), !expected.empty()) << "state " << i;
    colliding += !expected.empty();
    for (const auto& k : expected) {
      self += std::get<2>(k);
      held_hits += std::get<0>(k) == 1;
    }
    ++total;
  }
  EXPECT_GT(colliding, total / 10);
  EXPECT_LT(colliding, total * 9 / 10);
  EXPECT_GT(self, 20);
  EXPECT_GT(held_hits, 20);
}

// FCL 0.7 on the same shapes (tests/planning/motion/fcl_reference.h) as the independent reference:
// 2,000 seeded configurations, 60 % with the tool over the table; no configuration FCL finds in
// collision may be reported free, and the two must agree (both are exact).
TEST_F(CollisionCheckerTest, AgreesWithFcl) {
  const double torso = 0.12;
  testing::FclReference fcl(*map_, torso, worldmodel::RobotCollisionParams{});
  std::mt19937_64 rng(99);
  int fcl_hits = 0, missed = 0, extra = 0;
  for (int i = 0; i < 2000; ++i) {
    RobotState s;
    s.torso_m = torso;
    for (;;) {
      s.q = RandomJoints(rng);
      if (i % 5 < 2) break;
      const Eigen::Vector3d p = worldmodel::RightArmToolPose(torso, s.q).translation();
      if (p.x() > 0.5 && p.x() < 1.2 && p.y() > -0.9 && p.y() < 0.3 && p.z() > 0.7 && p.z() < 1.3) {
        break;
      }
    }
    const bool theirs = fcl.InCollision(s.q);
    const bool ours = checker_->InCollision(s);
    fcl_hits += theirs;
    missed += theirs && !ours;
    extra += ours && !theirs;
  }
  EXPECT_EQ(missed, 0);
  EXPECT_EQ(extra, 0);
  EXPECT_GT(fcl_hits, 200);
  EXPECT_LT(fcl_hits, 1800);
}

// ---- states built to touch one thing ----

// A checker for a map whose only content is put exactly where the arm's fingertips are.
struct AtTheFingers {
  RobotState state;
  Eigen::Vector3d tip;  ///< centre of a fingertip sphere
  double tip_r = 0.0;
  Eigen::Isometry3d X_base_tool;
};

AtTheFingers Reach() {
  AtTheFingers a;
  a.state.torso_m = 0.1;
  a.state.q = {-0.3, 0.2, -1.0, -1.0, 0.5, -0.8, 0.3};
  const auto spheres = worldmodel::RightArmSpheres(a.state.torso_m, a.state.q);
  for (const auto& s : spheres) {
    if (s.link == worldmodel::kGripperFingerLink) {
      a.tip = s.centre;
      a.tip_r = s.radius_m;
    }
  }
  a.X_base_tool = worldmodel::RightArmToolPose(a.state.torso_m, a.state.q);
  return a;
}

TEST(CollisionCheckerStates, EachLayerAtTheFingertip) {
  const AtTheFingers a = Reach();
  const Eigen::Vector3d p = a.tip + Eigen::Vector3d(0, 0, a.tip_r * 0.5);
  for (const int layer : {1, 2, 3}) {
    CollisionMap map;
    if (layer == 1) {
      map.SetKnownObjects(
          {{"thing", KnownKind::kObject, Box(p.x(), p.y(), p.z(), .01, .01, .01), true}});
    } else if (layer == 2) {
      map.SetStereoPoints({p});
    } else {
      map.SetLaserPoints({p}, Eigen::Vector3d(0, 0, 1.3));
    }
    const CollisionChecker checker(map);
    const auto contacts = checker.Contacts(a.state);
    ASSERT_FALSE(contacts.empty()) << "layer " << layer;
    for (const auto& c : contacts) {
      EXPECT_EQ(c.part, CollisionContact::Part::kArm);
      EXPECT_EQ(c.link, worldmodel::kGripperFingerLink);
      EXPECT_FALSE(c.self);
      EXPECT_EQ(static_cast<int>(c.hit.layer), layer);
      EXPECT_EQ(c.hit.object_id, layer == 1 ? "thing" : "");
    }
    EXPECT_TRUE(checker.InCollision(a.state));
    CollisionQuery q;
    if (layer == 1) q.arm.ignore_objects = {"thing"};
    if (layer == 2) q.arm.ignore_stereo_points = true;
    if (layer == 3) q.arm.ignore_laser_points = true;
    EXPECT_FALSE(checker.InCollision(a.state, q)) << "layer " << layer;
    EXPECT_TRUE(checker.Contacts(a.state, q).empty());
    // The exceptions of the held object do not apply to the arm.
    CollisionQuery held_only;
    held_only.held = q.arm;
    EXPECT_TRUE(checker.InCollision(a.state, held_only));
  }
}

TEST(CollisionCheckerStates, HeldObjectRules) {
  const AtTheFingers a = Reach();
  // A box held 10 cm ahead of the tool frame.
  const OrientedBox held_tool(At(0.10, 0, 0), Eigen::Vector3d(0.03, 0.03, 0.03));
  const OrientedBox held_base = held_tool.TransformedBy(a.X_base_tool);
  const Eigen::Vector3d c = held_base.center();
  RobotState s = a.state;
  s.held = HeldObject{"thing1", held_tool};

  // The map knows the held object at the held place: it is never its own obstacle.
  {
    CollisionMap map;
    map.SetKnownObjects({{"thing1", KnownKind::kObject, Shape(held_base), true}});
    const CollisionChecker checker(map);
    EXPECT_FALSE(checker.InCollision(s));
    EXPECT_TRUE(checker.Contacts(s).empty());
    RobotState other = s;
    other.held->id = "something_else";
    const auto contacts = checker.Contacts(other);
    ASSERT_FALSE(contacts.empty());
    bool held_contact = false;
    for (const auto& k : contacts) {
      held_contact = held_contact || (k.part == CollisionContact::Part::kHeldObject &&
                                      k.hit.object_id == "thing1" && k.link == -1);
    }
    EXPECT_TRUE(held_contact);
  }
  // A support surface touching the bottom of a held box, and stereo noise in the band above it.
  {
    // The held box axis-aligned in base_link, its bottom placed so that a stereo voxel centre
    // lies 1.75 cm above the shelf top (inside the 2 cm band, outside the map's 1.5 cm margin).
    const double m = std::round(c.z() / 0.01);
    const double low = m * 0.01 - 0.0126;
    const Eigen::Vector3d centre(c.x(), c.y(), low + 0.03);
    const OrientedBox aligned(At(centre.x(), centre.y(), centre.z()),
                              Eigen::Vector3d::Constant(0.03));
    RobotState placing = a.state;
    placing.held = HeldObject{"thing1", aligned.TransformedBy(a.X_base_tool.inverse())};
    const double top = low + 1e-4;
    CollisionMap map;
    map.SetKnownObjects(
        {{"shelf", KnownKind::kCabinet, Box(c.x(), c.y(), top - 0.01, 0.4, 0.4, 0.02), false}});
    map.SetStereoPoints({Eigen::Vector3d(c.x(), c.y(), m * 0.01 + 0.005)});
    ASSERT_EQ(map.stereo_voxel_count(), 1u);
    const CollisionChecker checker(map);
    const auto held_parts = [&](const CollisionQuery& q) {
      std::set<std::pair<int, std::string>> out;
      for (const auto& k : checker.Contacts(placing, q)) {
        if (k.part == CollisionContact::Part::kHeldObject) {
          EXPECT_EQ(k.link, -1);
          out.insert({static_cast<int>(k.hit.layer), k.hit.object_id});
        }
      }
      return out;
    };
    EXPECT_EQ(held_parts({}), (std::set<std::pair<int, std::string>>{{1, "shelf"}, {2, ""}}));
    CollisionQuery place;
    place.held.support_surface = "shelf";
    EXPECT_TRUE(held_parts(place).empty());
    CollisionQuery stereo_only;
    stereo_only.held.ignore_stereo_points = true;
    EXPECT_EQ(held_parts(stereo_only), (std::set<std::pair<int, std::string>>{{1, "shelf"}}));
    CollisionQuery narrow;
    narrow.held.support_surface = "shelf";
    narrow.held.support_band_m = 0.01;
    EXPECT_EQ(held_parts(narrow), (std::set<std::pair<int, std::string>>{{2, ""}}));
    // The arm's rules do not apply to the held object.
    CollisionQuery arm_only;
    arm_only.arm.support_surface = "shelf";
    arm_only.arm.ignore_stereo_points = true;
    EXPECT_EQ(held_parts(arm_only), (std::set<std::pair<int, std::string>>{{1, "shelf"}, {2, ""}}));
  }
  // A cylinder held object against a laser cell.
  {
    RobotState cyl = a.state;
    cyl.held = HeldObject{"can", Cylinder(At(0.10, 0, 0), 0.033, 0.085)};
    CollisionMap map;
    map.SetLaserPoints({c + Eigen::Vector3d(0, 0, 0.03)}, Eigen::Vector3d(0, 0, 1.3));
    ASSERT_EQ(map.laser_cell_count(), 1u);
    const CollisionChecker checker(map);
    const auto held_hit = [&](const CollisionQuery& q) {
      for (const auto& k : checker.Contacts(cyl, q)) {
        if (k.part == CollisionContact::Part::kHeldObject) {
          EXPECT_EQ(k.hit.layer, CollisionLayer::kLaserPoints);
          return true;
        }
      }
      return false;
    };
    EXPECT_TRUE(held_hit({}));
    EXPECT_TRUE(checker.InCollision(cyl));
    CollisionQuery q;
    q.held.ignore_laser_points = true;
    EXPECT_FALSE(held_hit(q));
  }
}

TEST(CollisionCheckerStates, SelfCollisionAgainstTheBody) {
  const CollisionMap empty;
  const CollisionChecker checker(empty);
  std::mt19937_64 rng(5);
  int found = 0;
  for (int i = 0; i < 4000 && found < 30; ++i) {
    RobotState s;
    s.torso_m = 0.2;
    s.q = RandomJoints(rng);
    const auto brute = BruteContacts(BruteForce(empty), s, {}, 0.0);
    ASSERT_EQ(checker.InCollision(s), !brute.empty());
    if (brute.empty()) continue;
    ++found;
    for (const auto& c : checker.Contacts(s)) {
      EXPECT_TRUE(c.self);
      EXPECT_EQ(c.hit.object_id, kRobotBodyId);
    }
    CollisionQuery no_self;
    no_self.check_self = false;
    EXPECT_FALSE(checker.InCollision(s, no_self));
  }
  EXPECT_GE(found, 30);
  // The tucked arm clears the body (the model is built so), the untucked too.
  RobotState tucked;
  tucked.q = worldmodel::kRightArmTucked;
  EXPECT_EQ(checker.InCollision(tucked), !BruteContacts(BruteForce(empty), tucked, {}, 0).empty());
}

TEST(CollisionCheckerStates, TorsoOutsideTheGridRangeStaysExact) {
  CollisionMap map;
  FillMap(map, 3);
  CollisionCheckerParams p;
  p.torso_min_m = 0.0;
  p.torso_max_m = 0.05;  // a small grid; higher torso values leave it
  p.grid_margin_m = 0.0;
  const CollisionChecker checker(map, p);
  const BruteForce brute(map);
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 300; ++i) {
    RobotState s;
    s.torso_m = 0.33 * u(rng);
    s.q = RandomJoints(rng);
    ASSERT_EQ(checker.InCollision(s), !BruteContacts(brute, s, {}, 0.0).empty()) << i;
  }
  CollisionCheckerParams bad;
  bad.torso_min_m = 0.3;
  bad.torso_max_m = 0.1;
  EXPECT_THROW(CollisionChecker(map, bad), std::invalid_argument);
}

// Checkers built one after the other with different robot padding (the arm and body models are
// shared between checkers of the same parameters) each answer for their own padding.
TEST(CollisionCheckerStates, EachCheckerHasTheRobotModelOfItsOwnParameters) {
  CollisionMap map;
  FillMap(map, 3);
  const BruteForce brute(map);
  CollisionCheckerParams thick;
  thick.robot.padding_m = 0.04;
  std::vector<std::pair<double, CollisionChecker>> checkers;
  checkers.emplace_back(0.01, CollisionChecker(map));
  checkers.emplace_back(0.04, CollisionChecker(map, thick));
  checkers.emplace_back(0.01, CollisionChecker(map));
  checkers.emplace_back(0.04, CollisionChecker(map, thick));
  std::mt19937_64 rng(31);
  int differ = 0;
  for (int i = 0; i < 400; ++i) {
    RobotState s;
    s.torso_m = 0.2;
    s.q = RandomJoints(rng);
    const bool thin_hit = !BruteContacts(brute, s, {}, 0.0, 0.01).empty();
    const bool thick_hit = !BruteContacts(brute, s, {}, 0.0, 0.04).empty();
    differ += thin_hit != thick_hit;
    for (const auto& [padding, checker] : checkers) {
      ASSERT_EQ(checker.InCollision(s), padding == 0.04 ? thick_hit : thin_hit)
          << "state " << i << ", padding " << padding;
    }
  }
  EXPECT_GE(differ, 10) << "the paddings must matter for some states";
}

TEST(CollisionCheckerStates, MovableAndCopiesNothingByReference) {
  auto map = std::make_unique<CollisionMap>();
  const AtTheFingers a = Reach();
  map->SetStereoPoints({a.tip});
  CollisionChecker first(*map);
  map.reset();  // the checker holds no reference to the map
  CollisionChecker moved(std::move(first));
  EXPECT_TRUE(moved.InCollision(a.state));
}

}  // namespace
}  // namespace pickplace::planning::motion
