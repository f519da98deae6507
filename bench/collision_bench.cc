// The collision checker (planning/motion/collision_checker.h) against FCL 0.7 on the swap scene
// (issue 4, "Collision checking"): the world model comes from the simulated PR2's stereo frame and
// laser sweep through pipeline::Perception (all three layers of the collision map), the robot is
// the sphere model of worldmodel::RightArmSpheres plus worldmodel::RobotBodyBoxes. FCL gets the
// same shapes (tests/planning/motion/fcl_reference.h: fcl::Sphere per arm sphere, fcl::Box /
// fcl::Cylinder per known object, fcl::Box per stereo voxel, an fcl::OcTree of the laser cells, the
// body boxes; DynamicAABBTreeCollisionManager). Seeded configurations around the cabinet: joints
// uniform within limits, 60 % of them kept only when the tool frame lies in the cabinet / table
// region. Prints disagreements in both directions and the checks per second of each.
//
//   collision_bench [--configs N] [--seed S]
//
// Target: no configuration that FCL finds in collision reported free, and >= 50x FCL's checks/s.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "drivers/sim/simulated_pr2.h"
#include "pipeline/perception.h"
#include "planning/motion/collision_checker.h"
#include "tests/planning/motion/fcl_reference.h"
#include "worldmodel/overlap.h"
#include "worldmodel/robot/pr2_model.h"
#include "worldmodel/scene_yaml.h"

namespace {

using pickplace::planning::motion::CollisionChecker;
using pickplace::planning::motion::RobotState;
namespace wm = pickplace::worldmodel;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

wm::ArmJoints RandomJoints(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  wm::ArmJoints q{};
  const auto& joints = wm::Pr2RightArmJoints();
  for (int j = 0; j < 7; ++j) {
    q[j] = joints[j].continuous ? -M_PI + 2 * M_PI * u(rng)
                                : joints[j].lower + (joints[j].upper - joints[j].lower) * u(rng);
  }
  return q;
}

/// Exact answer from the map's own queries and the body boxes (for explaining disagreements):
/// the smallest clearance (distance minus radius) of any sphere, negative when in contact.
bool ExactInCollision(const wm::CollisionMap& map, double torso, const wm::ArmJoints& q,
                      const wm::RobotCollisionParams& robot, std::string* what) {
  const auto body = wm::RobotBodyBoxes(torso, robot);
  for (const auto& s : wm::RightArmSpheres(torso, q, robot)) {
    if (const auto hit = map.CheckSphere(s.centre, s.radius_m)) {
      *what = std::string("link ") + std::to_string(s.link) + " " +
              wm::CollisionLayerName(hit->layer) + " " + hit->object_id;
      return true;
    }
    for (const auto& b : body) {
      if (b.SignedDistance(s.centre) <= s.radius_m) {
        *what = "link " + std::to_string(s.link) + " self";
        return true;
      }
    }
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t n = 100000;
  std::uint64_t seed = 1;
  int repeat = 5;  // --repeat R: passes of ours over all configurations (best and median reported)
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--repeat")) repeat = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--configs")) n = std::strtoull(argv[i + 1], nullptr, 10);
    if (!std::strcmp(argv[i], "--seed")) seed = std::strtoull(argv[i + 1], nullptr, 10);
  }

  // The world model, as the running system builds it.
  const auto t0 = Clock::now();
  const wm::Scene scene =
      wm::LoadScene(std::string(PICKPLACE_SOURCE_DIR) + "/datasets/scenes/swap.yaml");
  pickplace::drivers::sim::SimulatedPr2 robot(scene, pickplace::drivers::sim::SensorSimParams{}, 1);
  const auto frame = robot.Sense();
  pickplace::pipeline::Perception perception;
  const auto perceived = perception.Update(frame);
  const wm::CollisionMap& map = perceived.world.collision_map;
  const auto t1 = Clock::now();
  std::printf(
      "swap scene: %zu known objects, %zu stereo voxels (%.0f cm), %zu laser cells (%.0f "
      "cm); simulation + perception %.2f s\n",
      map.known_objects().size(), map.stereo_voxel_count(), 100 * map.params().stereo_voxel_m,
      map.laser_cell_count(), 100 * map.params().laser_resolution_m, Seconds(t0, t1));

  const double torso = scene.robot.torso_m;
  const wm::RobotCollisionParams robot_params;  // the default padding and opening
  const auto t2 = Clock::now();
  const CollisionChecker checker(map);
  const auto t3 = Clock::now();
  pickplace::planning::motion::testing::FclReference fcl(map, torso, robot_params);
  const auto t4 = Clock::now();
  const auto stats = checker.stats();
  std::printf(
      "ours: built in %.0f ms, grid %zu cells of %.0f cm over [%.2f %.2f %.2f]..[%.2f %.2f %.2f], "
      "%.1f MB\n",
      1e3 * Seconds(t2, t3), stats.grid_cells, 100 * stats.cell_m, stats.grid_min_base.x(),
      stats.grid_min_base.y(), stats.grid_min_base.z(), stats.grid_max_base.x(),
      stats.grid_max_base.y(), stats.grid_max_base.z(), stats.bytes / 1e6);
  std::printf("FCL:  built in %.0f ms, %zu objects (%zu stereo boxes, an OcTree of %zu cells)\n",
              1e3 * Seconds(t3, t4), fcl.object_count(), fcl.stereo_boxes(), fcl.octree_cells());

  // Configurations: torso from the scene; 60 % with the tool frame around the cabinet and table.
  std::mt19937_64 rng(seed);
  std::vector<RobotState> states(n);
  std::size_t near = 0;
  for (std::size_t i = 0; i < n; ++i) {
    states[i].torso_m = torso;
    states[i].gripper_opening_m = robot_params.gripper_opening_m;
    const bool want_near = i % 5 >= 2;
    for (;;) {
      states[i].q = RandomJoints(rng);
      if (!want_near) break;
      const Eigen::Vector3d p = wm::RightArmToolPose(torso, states[i].q).translation();
      if (p.x() > 0.45 && p.x() < 1.0 && p.y() > -0.7 && p.y() < 0.35 && p.z() > 0.68 &&
          p.z() < 1.25) {
        ++near;
        break;
      }
    }
  }

  // Ours: a warm-up pass, then the timed one.
  std::vector<char> ours(n), theirs(n);
  for (std::size_t i = 0; i < std::min<std::size_t>(n, 2000); ++i) {
    ours[i] = checker.InCollision(states[i]);
  }
  // The machine is shared: ours runs `repeat` passes (best and median reported); FCL, 200 times
  // slower, one pass.
  std::vector<double> pass_s;
  for (int r = 0; r < std::max(1, repeat); ++r) {
    const auto a0 = Clock::now();
    for (std::size_t i = 0; i < n; ++i) ours[i] = checker.InCollision(states[i]);
    pass_s.push_back(Seconds(a0, Clock::now()));
  }
  std::sort(pass_s.begin(), pass_s.end());
  const auto a1 = Clock::now();
  for (std::size_t i = 0; i < n; ++i) theirs[i] = fcl.InCollision(states[i].q);
  const auto a2 = Clock::now();
  // Contacts (every contact of every part) for reference.
  const std::size_t nc = std::min<std::size_t>(n, 20000);
  std::size_t contacts = 0;
  const auto c0 = Clock::now();
  for (std::size_t i = 0; i < nc; ++i) contacts += checker.Contacts(states[i]).size();
  const auto c1 = Clock::now();

  std::size_t fcl_hits = 0, our_hits = 0, missed = 0, extra = 0;
  std::vector<std::size_t> missed_ids, extra_ids;
  for (std::size_t i = 0; i < n; ++i) {
    fcl_hits += theirs[i];
    our_hits += ours[i];
    if (theirs[i] && !ours[i]) {
      ++missed;
      missed_ids.push_back(i);
    }
    if (ours[i] && !theirs[i]) {
      ++extra;
      extra_ids.push_back(i);
    }
  }
  const double ours_rate = n / pass_s[pass_s.size() / 2];
  const double ours_best = n / pass_s.front();
  const double fcl_rate = n / Seconds(a1, a2);
  std::printf(
      "\n%zu configurations (seed %llu), torso %.3f m, %zu with the tool near the cabinet\n", n,
      static_cast<unsigned long long>(seed), torso, near);
  std::printf("+----------------------------------------------+--------------+\n");
  std::printf("| in collision, FCL                            | %12zu |\n", fcl_hits);
  std::printf("| in collision, ours                           | %12zu |\n", our_hits);
  std::printf("| FCL collision, ours free (must be 0)         | %12zu |\n", missed);
  std::printf("| ours collision, FCL free (conservativeness)  | %12zu |\n", extra);
  std::printf("+----------------------------------------------+--------------+\n");
  std::printf("| FCL 0.7 checks/s (DynamicAABBTree, OcTree)   | %12.0f |\n", fcl_rate);
  std::printf("| ours checks/s (InCollision), median of %2zu    | %12.0f |\n", pass_s.size(),
              ours_rate);
  std::printf("| ours checks/s (InCollision), best            | %12.0f |\n", ours_best);
  std::printf("| ratio ours (median) / FCL (target >= 50)     | %12.1f |\n", ours_rate / fcl_rate);
  std::printf("| ours Contacts()/s (all contacts, %5zu)      | %12.0f |\n", nc,
              nc / Seconds(c0, c1));
  std::printf("+----------------------------------------------+--------------+\n");
  std::printf("mean time per check: ours %.3f us, FCL %.2f us; %zu contacts listed\n",
              1e6 / ours_rate, 1e6 / fcl_rate, contacts);

  // Explain disagreements with the exact map queries.
  const auto explain = [&](const std::vector<std::size_t>& ids, const char* what) {
    for (std::size_t k = 0; k < ids.size() && k < 5; ++k) {
      std::string part;
      const bool exact = ExactInCollision(map, torso, states[ids[k]].q, robot_params, &part);
      std::printf("  %s #%zu: exact map query says %s %s\n", what, ids[k],
                  exact ? "collision:" : "free", part.c_str());
    }
  };
  explain(missed_ids, "FCL collision, ours free");
  explain(extra_ids, "ours collision, FCL free");
  return missed == 0 ? 0 : 1;
}
