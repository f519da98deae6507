# drivers/ros: ROS 1 conversions, rosbag recordings, the live node and the simulator node.
# Built only with PICKPLACE_WITH_ROS; ros1.cmake (included by the top level) finds ROS 1.
add_library(pickplace_ros
  bag_check.cc
  bag_reader.cc
  bag_writer.cc
  cloud_conversions.cc
  laser_assembly.cc
  live_node.cc
  markers.cc
  pr2_tf.cc
  ros_init.cc
  sim_node.cc
  sim_scans.cc
)
add_library(pickplace::ros ALIAS pickplace_ros)
find_package(BZip2 REQUIRED)  # bag_check.cc decompresses bz2 chunks, as rosbag_storage does
target_include_directories(pickplace_ros PUBLIC ${PROJECT_SOURCE_DIR})
# ROS types appear in the headers that only drivers/ros and its tests include; the headers apps/
# includes (bag_recording.h, live_node.h, sim_node.h, ros_init.h) are ROS-free.
target_link_libraries(pickplace_ros
  PUBLIC pickplace::drivers pickplace::pipeline pickplace::worldmodel pickplace_ros1_deps
  PRIVATE BZip2::BZip2)
pickplace_warnings(pickplace_ros)
