# planning/motion: IK, collision checking against the world model, OMPL planning, straight-line
# approach and retreat, trajectory validity.
find_package(ompl REQUIRED)
add_library(pickplace_motion
  arm_planner.cc
  collision_checker.cc
  collision_robot_model.cc
  collision_world_layers.cc
  distance_grid.cc
  grasps.cc
  ik.cc
  motion_types.cc
  path_contact.cc
  pick_place.cc
  straight_line.cc
  trajectory_validity.cc
)
add_library(pickplace::motion ALIAS pickplace_motion)
target_include_directories(pickplace_motion PUBLIC ${PROJECT_SOURCE_DIR})
# OMPL stays private: only arm_planner.cc includes it.
target_include_directories(pickplace_motion SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(pickplace_motion PUBLIC pickplace::worldmodel PRIVATE ${OMPL_LIBRARIES})
pickplace_warnings(pickplace_motion)
