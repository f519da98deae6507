# apps: the pickplace command line: argument parsing, wiring, reports.
add_library(pickplace_cli cli.cc json_writer.cc)
target_include_directories(pickplace_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pickplace_cli PUBLIC Eigen3::Eigen)
pickplace_warnings(pickplace_cli)

# The executor side of `pickplace run` (a drivers::Robot followed by Perception), a library of
# its own so that tests/apps can exercise it.
add_library(pickplace_run_lib primitive_runner.cc robot_executor.cc)
target_include_directories(pickplace_run_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pickplace_run_lib PUBLIC pickplace::drivers pickplace::pipeline
                                               pickplace::motion pickplace::hpn pickplace::domain)
pickplace_warnings(pickplace_run_lib)

add_executable(pickplace main.cc plan_motion_command.cc process_command.cc run_command.cc
                         segment_command.cc simulate_command.cc task_run.cc trials_command.cc
                         world_outputs.cc)
target_link_libraries(pickplace PRIVATE pickplace_cli pickplace::pipeline pickplace::drivers
                                        pickplace::motion pickplace::worldmodel pickplace_run_lib)
target_compile_definitions(pickplace PRIVATE PICKPLACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
pickplace_warnings(pickplace)

# ROS 1 commands (live, sim-node) and rosbag recordings in simulate/process; see drivers/ros.
if(PICKPLACE_WITH_ROS)
  target_sources(pickplace PRIVATE live_command.cc live_planning.cc sim_node_command.cc)
  target_link_libraries(pickplace PRIVATE pickplace::ros)
  target_compile_definitions(pickplace PRIVATE PICKPLACE_WITH_ROS=1)
endif()
