# drivers: where clouds come from. PCL stays private to this library (our headers expose only
# worldmodel::PointCloud).
add_library(pickplace_drivers
  pcd/pcd_io.cc
  pcd/recording.cc
  pictures/cloud_image.cc
  pictures/map_pictures.cc
  robot.cc
  sim/execution_animation.cc
  sim/gif_writer.cc
  sim/raycaster.cc
  sim/simulated_pr2.cc
  sim/simulated_robot.cc
  sim/stereo_camera.cc
  sim/tilting_laser.cc
)
add_library(pickplace::drivers ALIAS pickplace_drivers)
target_include_directories(pickplace_drivers PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(pickplace_drivers SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(pickplace_drivers
  PUBLIC pickplace::worldmodel pickplace::pipeline pickplace::motion
  PRIVATE ${PCL_LIBRARIES} ${OpenCV_LIBS} yaml-cpp Threads::Threads)
pickplace_warnings(pickplace_drivers)

if(PICKPLACE_WITH_ROS)
  add_subdirectory(ros)
endif()
