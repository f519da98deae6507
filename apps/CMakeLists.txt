# apps: the pickplace command line. Each command parses its options, calls the libraries
# (executive/ for tasks and trials) and writes its outputs; nothing else lives here.
add_library(pickplace_cli cli.cc)
target_include_directories(pickplace_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pickplace_cli PUBLIC Eigen3::Eigen)
pickplace_warnings(pickplace_cli)

add_executable(pickplace main.cc params_command.cc plan_motion_command.cc process_command.cc
                         profile_option.cc run_command.cc segment_command.cc simulate_command.cc
                         trials_command.cc)
target_link_libraries(pickplace PRIVATE pickplace_cli pickplace::executive)
target_compile_definitions(pickplace PRIVATE PICKPLACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
pickplace_warnings(pickplace)

# ROS 1 commands (live, sim-node) and rosbag recordings in simulate/process; see drivers/ros.
if(PICKPLACE_WITH_ROS)
  target_sources(pickplace PRIVATE live_command.cc sim_node_command.cc)
  target_link_libraries(pickplace PRIVATE pickplace::ros)
  target_compile_definitions(pickplace PRIVATE PICKPLACE_WITH_ROS=1)
endif()
