#pragma once

// The FCL reference of the collision checker, shared by its test and bench/collision_bench.cc:
// the same world and robot shapes as FCL 0.7 geometry, as a user of FCL would set them up. The arm
// spheres (worldmodel::RightArmSpheres) are fcl::Sphere objects; the known objects fcl::Box /
// fcl::Cylinder; the stereo voxels one fcl::Box each; the laser cells an fcl::OcTree over an
// octomap::OcTree of the same cells; the body boxes (worldmodel::RobotBodyBoxes) fcl::Box. World
// and body share one DynamicAABBTreeCollisionManager, the spheres another; a query is the
// manager-vs- manager collide with FCL's default callback, stopping at the first contact.
// Header-only; links against fcl and octomap (tests and bench only, never the library).

#include <memory>
#include <vector>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/broadphase/default_broadphase_callbacks.h>
#include <fcl/geometry/octree/octree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <octomap/OcTree.h>

#include "worldmodel/collision_map.h"
#include "worldmodel/robot/pr2_arm.h"

namespace pickplace::planning::motion::testing {

class FclReference {
 public:
  /// The world of `map` plus the body at `torso_m`; arm spheres for `robot` (padding, opening).
  FclReference(const worldmodel::CollisionMap& map, double torso_m,
               const worldmodel::RobotCollisionParams& robot)
      : torso_m_(torso_m), robot_params_(robot) {
    for (const auto& k : map.known_objects()) Add(k.shape);
    const double s = map.params().stereo_voxel_m;
    auto voxel = std::make_shared<fcl::Boxd>(s, s, s);
    for (const auto& c : map.StereoVoxelCentres()) {
      fcl::Transform3d X = fcl::Transform3d::Identity();
      X.translation() = c;
      AddObject(voxel, X);
      ++stereo_boxes_;
    }
    const auto cells = map.LaserCellCentres();
    if (!cells.empty()) {
      auto tree = std::make_shared<octomap::OcTree>(map.params().laser_resolution_m);
      for (const auto& c : cells) {
        octomap::OcTreeKey key;
        if (tree->coordToKeyChecked(c.x(), c.y(), c.z(), key)) {
          tree->updateNode(key, true, true);
          tree->setNodeValue(key, tree->getClampingThresMaxLog(), true);
        }
      }
      tree->updateInnerOccupancy();
      tree->prune();
      octree_cells_ = cells.size();
      AddObject(std::make_shared<fcl::OcTreed>(tree), fcl::Transform3d::Identity());
    }
    for (const auto& b : worldmodel::RobotBodyBoxes(torso_m, robot)) Add(b);
    std::vector<fcl::CollisionObjectd*> raw;
    for (auto& o : world_objects_) raw.push_back(o.get());
    world_.registerObjects(raw);
    world_.setup();
    // One sphere object per arm sphere (radii fixed for the opening).
    raw.clear();
    for (const auto& sph : worldmodel::RightArmSpheres(torso_m, worldmodel::ArmJoints{}, robot)) {
      auto obj =
          std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Sphered>(sph.radius_m));
      raw.push_back(obj.get());
      spheres_.push_back(std::move(obj));
    }
    arm_.registerObjects(raw);
    arm_.setup();
  }

  /// True when an arm sphere touches the world or the body (FCL's answer).
  bool InCollision(const worldmodel::ArmJoints& q) {
    const auto spheres = worldmodel::RightArmSpheres(torso_m_, q, robot_params_);
    for (std::size_t i = 0; i < spheres.size() && i < spheres_.size(); ++i) {
      spheres_[i]->setTranslation(spheres[i].centre);
      spheres_[i]->computeAABB();
    }
    arm_.update();
    fcl::DefaultCollisionData<double> data;
    world_.collide(&arm_, &data, fcl::DefaultCollisionFunction<double>);
    return data.result.isCollision();
  }

  std::size_t object_count() const { return world_objects_.size(); }
  std::size_t stereo_boxes() const { return stereo_boxes_; }
  std::size_t octree_cells() const { return octree_cells_; }

 private:
  void Add(const worldmodel::Shape& shape) {
    const fcl::Transform3d X(worldmodel::PoseOf(shape).matrix());
    if (const auto* b = std::get_if<worldmodel::OrientedBox>(&shape)) {
      AddObject(std::make_shared<fcl::Boxd>(b->size()), X);
    } else {
      const auto& c = std::get<worldmodel::Cylinder>(shape);
      AddObject(std::make_shared<fcl::Cylinderd>(c.radius(), c.height()), X);
    }
  }
  void AddObject(const std::shared_ptr<fcl::CollisionGeometryd>& g, const fcl::Transform3d& X) {
    world_objects_.push_back(std::make_unique<fcl::CollisionObjectd>(g, X));
  }

  double torso_m_;
  worldmodel::RobotCollisionParams robot_params_;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> world_objects_, spheres_;
  fcl::DynamicAABBTreeCollisionManagerd world_, arm_;
  std::size_t stereo_boxes_ = 0, octree_cells_ = 0;
};

}  // namespace pickplace::planning::motion::testing
