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

# The live loop end to end (roscore, sim-node, live; planning on request, preview and --execute;
# the shipped RViz config's topics); runs the pickplace binary. One roscore per process
# (ros_test_main.cc); ctest runs each test in a process of its own.
if(PICKPLACE_ROSCORE)
  find_package(yaml-cpp REQUIRED)
  add_executable(drivers_ros_live_test live_node_test.cc live_planning_test.cc ros_test_main.cc)
  target_link_libraries(drivers_ros_live_test PRIVATE pickplace::ros GTest::gtest yaml-cpp)
  target_compile_definitions(drivers_ros_live_test PRIVATE
    PICKPLACE_BIN="$<TARGET_FILE:pickplace>" PICKPLACE_ROSCORE="${PICKPLACE_ROSCORE}"
    PICKPLACE_SCENE="${PROJECT_SOURCE_DIR}/datasets/scenes/swap.yaml"
    PICKPLACE_RVIZ="${PROJECT_SOURCE_DIR}/drivers/ros/rviz/pickplace.rviz")
  pickplace_warnings(drivers_ros_live_test)
  add_dependencies(drivers_ros_live_test pickplace)
  # Under ThreadSanitizer the nodes run many times slower (ros_test_util.h, kSlowdown).
  if(PICKPLACE_TSAN)
    set(_live_timeout 3600)
  else()
    set(_live_timeout 900)
  endif()
  gtest_discover_tests(drivers_ros_live_test DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT ${_live_timeout} RUN_SERIAL TRUE)
endif()
