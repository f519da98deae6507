#include "pipeline/scene_comparison.h"

#include <gtest/gtest.h>

#include "worldmodel/scene_yaml.h"

namespace pickplace::pipeline {
namespace {

// A world model made from the scene's own truth (in base_link), optionally shifted.
worldmodel::WorldModel FromTruth(const worldmodel::Scene& scene, const Eigen::Vector3d& shift) {
  const Eigen::Isometry3d X_base_world =
      Eigen::Translation3d(shift) * worldmodel::BaseLinkPose(scene.robot).inverse();
  worldmodel::WorldModel w;
  worldmodel::TableModel t;
  t.top = std::get<worldmodel::OrientedBox>(
      worldmodel::TransformShape(worldmodel::TableSolids(scene.table)[0].shape, X_base_world));
  t.height_m = t.top.Support(Eigen::Vector3d::UnitZ()).z();
  const double front = t.top.Support(-Eigen::Vector3d::UnitX()).x();
  t.front_edge = {Eigen::Vector3d(front, -0.5, t.height_m),
                  Eigen::Vector3d(front, 0.5, t.height_m)};
  w.table = t;
  worldmodel::CabinetModel cab;
  for (const auto& s : worldmodel::CabinetSolids(*scene.cabinet)) {
    cab.parts.push_back(
        {s.id, std::get<worldmodel::OrientedBox>(worldmodel::TransformShape(s.shape, X_base_world)),
         true, 100});
  }
  w.cabinet = cab;
  for (const auto& o : scene.objects) {
    if (!o.movable) continue;
    worldmodel::ObjectModel m;
    m.id = o.id;
    const worldmodel::Shape s = worldmodel::TransformShape(o.shape, X_base_world);
    m.box = worldmodel::BoundingBox(s);
    if (std::holds_alternative<worldmodel::Cylinder>(s))
      m.cylinder = std::get<worldmodel::Cylinder>(s);
    w.objects.push_back(m);
  }
  return w;
}

TEST(SceneComparisonTest, TruthComparesToZeroAndAShiftToItsSize) {
  const auto scene =
      worldmodel::LoadScene(std::string(PICKPLACE_DATASETS_DIR) + "/scenes/swap.yaml");
  const auto exact = CompareWithScene(FromTruth(scene, Eigen::Vector3d::Zero()), scene);
  EXPECT_NEAR(*exact.table_height_error, 0.0, 1e-9);
  EXPECT_NEAR(*exact.front_edge_error, 0.0, 1e-9);
  ASSERT_EQ(exact.cabinet_parts.size(), 4u);
  for (const auto& p : exact.cabinet_parts) EXPECT_NEAR(p.error, 0.0, 1e-9);
  ASSERT_EQ(exact.objects.size(), 2u);
  for (const auto& o : exact.objects) {
    EXPECT_EQ(o.found_id, o.true_id);
    EXPECT_NEAR(o.centre_error, 0.0, 1e-9);
    EXPECT_TRUE(o.same_shape);
  }
  const auto shifted =
      CompareWithScene(FromTruth(scene, Eigen::Vector3d(0.004, 0.0, 0.003)), scene);
  EXPECT_NEAR(*shifted.table_height_error, 0.003, 1e-9);
  EXPECT_NEAR(*shifted.front_edge_error, 0.004, 1e-9);
  for (const auto& p : shifted.cabinet_parts) EXPECT_NEAR(p.error, 0.004, 1e-9);
  for (const auto& o : shifted.objects) EXPECT_NEAR(o.centre_error, 0.005, 1e-9);
  // Objects 20 cm to the side of where they are are not found.
  const auto far = CompareWithScene(FromTruth(scene, Eigen::Vector3d(0, 0.2, 0)), scene);
  for (const auto& o : far.objects) EXPECT_TRUE(o.found_id.empty());
}

}  // namespace
}  // namespace pickplace::pipeline
