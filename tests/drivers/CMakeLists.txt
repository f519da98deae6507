pickplace_test(drivers_test
  SOURCES
    pcd/pcd_io_test.cc
    pcd/recording_test.cc
    pictures/cloud_image_test.cc
    pictures/map_pictures_test.cc
    sim/execution_animation_test.cc
    sim/gif_writer_test.cc
    sim/raycaster_test.cc
    sim/simulated_pr2_test.cc
    sim/simulated_robot_test.cc
    sim/stereo_camera_test.cc
    sim/tilting_laser_test.cc
  LIBS pickplace::drivers ${OpenCV_LIBS} gif)

if(PICKPLACE_WITH_ROS)
  add_subdirectory(ros)
endif()
