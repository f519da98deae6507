# drivers/ros tests (built with PICKPLACE_WITH_ROS). The PCL side of the conversion tests reads
# our messages with pcl_conversions, an independent reader.
find_package(PCL 1.12 REQUIRED COMPONENTS common io)
pickplace_test(drivers_ros_test
  SOURCES
    bag_check_test.cc
    bag_recording_test.cc
    cloud_conversions_test.cc
    laser_assembly_test.cc
    markers_test.cc
    pr2_tf_test.cc
    sim_scans_test.cc
  LIBS pickplace::ros ${PCL_LIBRARIES})
target_include_directories(drivers_ros_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
if(PICKPLACE_ROSBAG)
  target_compile_definitions(drivers_ros_test PRIVATE PICKPLACE_ROSBAG="${PICKPLACE_ROSBAG}")
endif()

# The live loop end to end (roscore, sim-node, live); runs the pickplace binary.
if(PICKPLACE_ROSCORE)
  add_executable(drivers_ros_live_test live_node_test.cc)
  target_link_libraries(drivers_ros_live_test PRIVATE pickplace::ros GTest::gtest GTest::gtest_main)
  target_compile_definitions(drivers_ros_live_test PRIVATE
    PICKPLACE_BIN="$<TARGET_FILE:pickplace>" PICKPLACE_ROSCORE="${PICKPLACE_ROSCORE}")
  pickplace_warnings(drivers_ros_live_test)
  add_dependencies(drivers_ros_live_test pickplace)
  gtest_discover_tests(drivers_ros_live_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
endif()
