# worldmodel: geometry, scenes, point clouds, the PR2 model. Eigen in headers; yaml-cpp private.
add_library(pickplace_worldmodel
  collision_map.cc
  colour.h
  cylinder.cc
  oriented_box.cc
  overlap.cc
  point_cloud.cc
  pose.cc
  region.cc
  robot/pr2_arm.cc
  robot/pr2_model.cc
  scene.cc
  scene_yaml.cc
  scene_yaml_text.cc
  scene_yaml_validate.cc
  scene_yaml_write.cc
  shape.cc
  world_from_scene.cc
  world_model.cc
)
add_library(pickplace::worldmodel ALIAS pickplace_worldmodel)
target_include_directories(pickplace_worldmodel PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pickplace_worldmodel PUBLIC Eigen3::Eigen PRIVATE yaml-cpp octomap octomath)
pickplace_warnings(pickplace_worldmodel)
