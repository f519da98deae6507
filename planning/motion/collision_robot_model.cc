#include <algorithm>
#include <cmath>
#include <mutex>
#include <random>
#include <vector>

#include "planning/motion/collision_checker_impl.h"

// The robot's model: the arm's link frames and collision spheres, the gripper's fingers at any
// opening, the body boxes (each checked against worldmodel at construction), and the self tests
// of spheres and the held object against the body.

namespace pickplace::planning::motion {
namespace {

double SphereBoxDistance(const Eigen::Matrix3d& R, const Eigen::Vector3d& c,
                         const Eigen::Vector3d& h, const Eigen::Vector3d& p) {
  return ((R.transpose() * (p - c)).cwiseAbs() - h).cwiseMax(0.0).norm();
}

// Elementary post-rotations R <- R * R_axis(a): two columns change.
inline void PostRotateZ(Eigen::Matrix3d& R, double c, double s) {
  const Eigen::Vector3d c0 = R.col(0);
  R.col(0) = c * c0 + s * R.col(1);
  R.col(1) = c * R.col(1) - s * c0;
}
inline void PostRotateY(Eigen::Matrix3d& R, double c, double s) {
  const Eigen::Vector3d c0 = R.col(0);
  R.col(0) = c * c0 - s * R.col(2);
  R.col(2) = s * c0 + c * R.col(2);
}
inline void PostRotateX(Eigen::Matrix3d& R, double c, double s) {
  const Eigen::Vector3d c1 = R.col(1);
  R.col(1) = c * c1 + s * R.col(2);
  R.col(2) = c * R.col(2) - s * c1;
}

}  // namespace

void internal::FastArmFrames(const Eigen::Vector3d& pan_at_zero_torso, double torso_m,
                             const worldmodel::ArmJoints& q, LinkFrames* f) {
  double c[7], s[7];
  for (int i = 0; i < 7; ++i) internal::SinCos(q[i], &s[i], &c[i]);
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = pan_at_zero_torso + Eigen::Vector3d(0, 0, torso_m);
  PostRotateZ(R, c[0], s[0]);
  f->R[0] = R;
  f->p[0] = p;
  p += worldmodel::kShoulderLiftX * R.col(0);
  PostRotateY(R, c[1], s[1]);
  f->R[1] = R;
  f->p[1] = p;
  PostRotateX(R, c[2], s[2]);
  f->R[2] = R;
  f->p[2] = p;
  p += worldmodel::kUpperArmLength * R.col(0);
  PostRotateY(R, c[3], s[3]);
  f->R[3] = R;
  f->p[3] = p;
  PostRotateX(R, c[4], s[4]);
  f->R[4] = R;
  f->p[4] = p;
  p += worldmodel::kForearmLength * R.col(0);
  PostRotateY(R, c[5], s[5]);
  f->R[5] = R;
  f->p[5] = p;
  PostRotateX(R, c[6], s[6]);
  f->R[6] = R;
  f->p[6] = p;
}

void CollisionChecker::Impl::BuildArm() {
  // The fast kinematics must reproduce worldmodel's to 1e-12 on a spread of configurations.
  pan_at_zero_torso =
      worldmodel::TorsoLiftPose(0.0) * Eigen::Vector3d(0, worldmodel::kRightShoulderY, 0);
  {
    std::mt19937_64 rng(12345);
    std::uniform_real_distribution<double> u(-3.5, 3.5), torso(0.0, 0.4);
    fast_fk = true;
    for (int i = 0; i < 50 && fast_fk; ++i) {
      worldmodel::ArmJoints q;
      for (auto& v : q) v = u(rng);
      const double t = torso(rng);
      LinkFrames f;
      FastArmFrames(pan_at_zero_torso, t, q, &f);
      const auto truth = worldmodel::RightArmForwardKinematics(t, q);
      for (int k = 0; k < worldmodel::kArmLinkCount; ++k) {
        if ((f.R[k] - truth.X_base_link[k].linear()).norm() > 1e-12 ||
            (f.p[k] - truth.X_base_link[k].translation()).norm() > 1e-12) {
          fast_fk = false;
        }
      }
      if ((f.Tool().matrix() - truth.X_base_tool.matrix()).norm() > 1e-12) fast_fk = false;
    }
  }
  // The sphere model is worldmodel's (RightArmSpheres). For speed, each sphere is expressed once
  // in the frame of the link that carries it and placed per query with that link's pose; the
  // template is verified against RightArmSpheres on several configurations and dropped (every
  // query then calls RightArmSpheres) if any sphere does not match.
  template_opening = params.robot.gripper_opening_m;
  const worldmodel::ArmJoints q_ref = {-0.3, 0.4, -1.1, -1.2, 0.7, -0.9, 0.5};
  const auto ref = worldmodel::RightArmSpheres(0.0, q_ref, params.robot);
  const auto poses = worldmodel::RightArmForwardKinematics(0.0, q_ref);
  std::vector<TemplateSphere> list;
  for (const auto& s : ref) {
    TemplateSphere t;
    t.link = s.link;
    t.frame = s.link == worldmodel::kGripperFingerLink ? worldmodel::kWristRollLink : s.link;
    if (t.frame < 0 || t.frame >= worldmodel::kArmLinkCount) return;
    t.local = poses.X_base_link[t.frame].inverse() * s.centre;
    t.radius = s.radius_m;
    list.push_back(t);
  }
  const worldmodel::ArmJoints checks[] = {{0.5, -0.3, -2.9, -0.2, 2.1, -1.9, -2.5},
                                          {-2.0, 1.2, 0.3, -2.0, -3.0, -0.2, 3.0},
                                          {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0}};
  const double torsos[] = {0.0, 0.17, 0.33};
  for (int i = 0; i < 3; ++i) {
    const auto truth = worldmodel::RightArmSpheres(torsos[i], checks[i], params.robot);
    const auto p = worldmodel::RightArmForwardKinematics(torsos[i], checks[i]);
    if (truth.size() != list.size()) return;
    for (std::size_t k = 0; k < list.size(); ++k) {
      const Eigen::Vector3d c = p.X_base_link[list[k].frame] * list[k].local;
      if ((c - truth[k].centre).norm() > 1e-12 || truth[k].link != list[k].link ||
          std::abs(truth[k].radius_m - list[k].radius) > 1e-12) {
        return;
      }
    }
  }
  // Group by frame, distal frames first (they meet obstacles first).
  for (int frame = worldmodel::kArmLinkCount - 1; frame >= 0; --frame) {
    SphereGroup g;
    g.frame = frame;
    g.begin = spheres.size();
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
    for (const auto& s : list) {
      if (s.frame != frame) continue;
      spheres.push_back(s);
      lo = lo.cwiseMin(s.local);
      hi = hi.cwiseMax(s.local);
    }
    g.end = spheres.size();
    if (g.end == g.begin) continue;
    g.centre = 0.5 * (lo + hi);
    for (std::size_t k = g.begin; k < g.end; ++k) {
      g.radius = std::max(g.radius, (spheres[k].local - g.centre).norm() + spheres[k].radius);
    }
    groups.push_back(g);
  }
  fast_spheres = true;
}

namespace {

// What BuildArm and BuildBody make.
struct RobotPart {
  double padding_m, gripper_opening_m, torso_min_m, torso_max_m;  // the key
  bool fast_fk, fast_spheres, fast_body;
  Eigen::Vector3d pan_at_zero_torso;
  std::vector<TemplateSphere> spheres;
  std::vector<SphereGroup> groups;
  double template_opening;
  std::vector<BodyBox> body;
  internal::ShapeDistanceGrid body_torso_grid, body_base_grid;
};

}  // namespace

void CollisionChecker::Impl::BuildRobot() {
  static std::mutex mutex;
  static std::vector<RobotPart> cache;  // a few entries: planners share their parameters
  const auto matches = [this](const RobotPart& r) {
    return r.padding_m == params.robot.padding_m &&
           r.gripper_opening_m == params.robot.gripper_opening_m &&
           r.torso_min_m == params.torso_min_m && r.torso_max_m == params.torso_max_m;
  };
  {
    std::lock_guard<std::mutex> lock(mutex);
    for (const RobotPart& r : cache) {
      if (!matches(r)) continue;
      fast_fk = r.fast_fk;
      fast_spheres = r.fast_spheres;
      fast_body = r.fast_body;
      pan_at_zero_torso = r.pan_at_zero_torso;
      spheres = r.spheres;
      groups = r.groups;
      template_opening = r.template_opening;
      body = r.body;
      body_torso_grid = r.body_torso_grid;
      body_base_grid = r.body_base_grid;
      return;
    }
  }
  BuildArm();
  BuildBody();
  RobotPart r{params.robot.padding_m,
              params.robot.gripper_opening_m,
              params.torso_min_m,
              params.torso_max_m,
              fast_fk,
              fast_spheres,
              fast_body,
              pan_at_zero_torso,
              spheres,
              groups,
              template_opening,
              body,
              body_torso_grid,
              body_base_grid};
  std::lock_guard<std::mutex> lock(mutex);
  if (cache.size() >= 8) cache.erase(cache.begin());
  cache.push_back(std::move(r));
}

void CollisionChecker::Impl::BuildBody() {
  // RobotBodyBoxes at several torso values: each box must keep its rotation and have an affine
  // centre and size in the torso value (checked); then the body is placed per query without
  // calling RobotBodyBoxes.
  const double t0 = worldmodel::kTorsoMin, t1 = worldmodel::kTorsoMax;
  const auto b0 = worldmodel::RobotBodyBoxes(t0, params.robot);
  const auto b1 = worldmodel::RobotBodyBoxes(t1, params.robot);
  if (b0.size() != b1.size()) return;
  std::vector<BodyBox> boxes;
  for (std::size_t i = 0; i < b0.size(); ++i) {
    BodyBox b;
    b.R = b0[i].pose().linear();
    if ((b1[i].pose().linear() - b.R).norm() > 1e-12) return;
    b.dc = (b1[i].center() - b0[i].center()) / (t1 - t0);
    b.c0 = b0[i].center() - t0 * b.dc;
    b.dh = (b1[i].half_extents() - b0[i].half_extents()) / (t1 - t0);
    b.h0 = b0[i].half_extents() - t0 * b.dh;
    b.torso_rigid = (b.dc - Eigen::Vector3d::UnitZ()).norm() < 1e-12 && b.dh.norm() < 1e-12;
    boxes.push_back(b);
  }
  for (const double t : {0.05, 0.1234, 0.2, 0.29, params.torso_min_m, params.torso_max_m}) {
    const auto truth = worldmodel::RobotBodyBoxes(t, params.robot);
    if (truth.size() != boxes.size()) return;
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      const auto b = boxes[i].At(t);
      if ((b.center() - truth[i].center()).norm() > 1e-12 ||
          (b.half_extents() - truth[i].half_extents()).norm() > 1e-12 ||
          (truth[i].pose().linear() - boxes[i].R).norm() > 1e-12) {
        return;
      }
    }
  }
  body = boxes;
  // Torso-rigid boxes in torso_lift_link (independent of the torso value); the others in
  // base_link, each as the box spanning its extent over the checker's torso range (a superset of
  // the box at every torso value in the range, so the grid stays a lower bound there).
  std::vector<Shape> torso_shapes, base_shapes;
  const Eigen::Vector3d torso_at_zero = worldmodel::TorsoLiftPose(0.0).translation();
  for (const auto& b : body) {
    if (b.torso_rigid) {
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.linear() = b.R;
      X.translation() = b.c0 - torso_at_zero;
      torso_shapes.push_back(worldmodel::OrientedBox(X, b.h0));
    } else {
      const auto a = b.At(params.torso_min_m), c = b.At(params.torso_max_m);
      // Extents of both boxes along the shared axes.
      const Eigen::Vector3d ca = b.R.transpose() * a.center(), cc = b.R.transpose() * c.center();
      const Eigen::Vector3d lo = (ca - a.half_extents()).cwiseMin(cc - c.half_extents());
      const Eigen::Vector3d hi = (ca + a.half_extents()).cwiseMax(cc + c.half_extents());
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.linear() = b.R;
      X.translation() = b.R * (0.5 * (lo + hi));
      base_shapes.push_back(worldmodel::OrientedBox(X, 0.5 * (hi - lo)));
    }
  }
  // 2 cm cells: the two grids stay small enough (about 0.5 MB) to live in cache.
  body_torso_grid = internal::ShapeDistanceGrid(torso_shapes, 0.02);
  body_base_grid = internal::ShapeDistanceGrid(base_shapes, 0.02);
  fast_body = true;
}

bool CollisionChecker::Impl::SphereSelf(
    const Eigen::Vector3d& p, double r, double t,
    const std::vector<worldmodel::OrientedBox>* slow_body) const {
  const double rr = r + kEpsM;
  if (slow_body) {
    for (const auto& b : *slow_body) {
      if (SphereBoxDistance(b.pose().linear(), b.center(), b.half_extents(), p) <= rr) return true;
    }
    return false;
  }
  const Eigen::Vector3d torso = worldmodel::TorsoLiftPose(t).translation();
  const bool torso_near = !body_torso_grid.ProvesClear(p - torso, r);
  const bool base_in_range = t >= params.torso_min_m && t <= params.torso_max_m;
  const bool base_near = !base_in_range || !body_base_grid.ProvesClear(p, r);
  if (!torso_near && !base_near) return false;
  for (const auto& b : body) {
    if (!(b.torso_rigid ? torso_near : base_near)) continue;
    if (SphereBoxDistance(b.R, b.c0 + t * b.dc, (b.h0 + t * b.dh).cwiseMax(0.0), p) <= rr) {
      return true;
    }
  }
  return false;
}

bool CollisionChecker::Impl::HeldSelf(const Shape& shape, double t,
                                      const std::vector<worldmodel::OrientedBox>* slow_body) const {
  const Eigen::Vector3d centre = worldmodel::PoseOf(shape).translation();
  const double R = BoundingRadius(shape);
  std::vector<worldmodel::OrientedBox> boxes;
  if (slow_body) {
    boxes = *slow_body;
  } else {
    const Eigen::Vector3d torso = worldmodel::TorsoLiftPose(t).translation();
    const bool base_in_range = t >= params.torso_min_m && t <= params.torso_max_m;
    if (body_torso_grid.ProvesClear(centre - torso, R) && base_in_range &&
        body_base_grid.ProvesClear(centre, R)) {
      return false;
    }
    for (const auto& b : body) boxes.push_back(b.At(t));
  }
  for (const auto& b : boxes) {
    if (b.SignedDistance(centre) <= R + 1e-7 && worldmodel::Overlaps(shape, Shape(b))) return true;
  }
  return false;
}

const std::vector<Eigen::Vector3d>* CollisionChecker::Impl::FingerLocals(
    double opening, std::vector<Eigen::Vector3d>* storage) const {
  std::lock_guard<std::mutex> lock(finger_mutex);
  auto it = finger_cache.find(opening);
  if (it == finger_cache.end()) {
    worldmodel::RobotCollisionParams p = params.robot;
    p.gripper_opening_m = opening;
    const worldmodel::ArmJoints q0{};
    const auto all = worldmodel::RightArmSpheres(0.0, q0, p);
    const auto poses = worldmodel::RightArmForwardKinematics(0.0, q0);
    std::vector<Eigen::Vector3d> locals;
    for (const auto& s : all) {
      if (s.link == worldmodel::kGripperFingerLink) {
        locals.push_back(poses.X_base_link[worldmodel::kWristRollLink].inverse() * s.centre);
      }
    }
    if (finger_cache.size() > 64) finger_cache.clear();
    it = finger_cache.emplace(opening, std::move(locals)).first;
  }
  *storage = it->second;
  return storage;
}

}  // namespace pickplace::planning::motion
