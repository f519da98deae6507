# KDL (orocos_kdl) is an independent reference for the PR2 arm's forward kinematics; tests only.
find_package(orocos_kdl REQUIRED)
pickplace_test(worldmodel_test
  SOURCES
    collision_map_test.cc
    cylinder_test.cc
    oriented_box_test.cc
    overlap_test.cc
    point_cloud_test.cc
    pose_test.cc
    robot/pr2_arm_test.cc
    robot/pr2_model_test.cc
    scene_test.cc
    scene_yaml_test.cc
    shape_test.cc
  LIBS pickplace::worldmodel octomap octomath ${orocos_kdl_LIBRARIES})
