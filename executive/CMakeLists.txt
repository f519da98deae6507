# executive: running tasks on a robot. The executor HPN drives (a drivers::Robot followed by
# perception), the primitive runner and its safety gate, one task session (domain, HPN and
# executor built together), the simulated task run and the trials series, and the reports they
# write. It wires drivers/ and pipeline/ to planning/; apps/ holds only the commands.
add_library(pickplace_executive
  fault_events.cc
  json_writer.cc
  primitive_runner.cc
  profile.cc
  reports.cc
  robot_executor.cc
  task_outcome.cc
  task_run.cc
  trials.cc
  task_session.cc
  truth_check.cc
  world_outputs.cc
)
add_library(pickplace::executive ALIAS pickplace_executive)
target_include_directories(pickplace_executive PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pickplace_executive
  PUBLIC pickplace::drivers pickplace::pipeline pickplace::motion pickplace::hpn pickplace::domain
         pickplace::worldmodel
  PRIVATE yaml-cpp)
pickplace_warnings(pickplace_executive)

# Planning on request for the live ROS node (pickplace live).
if(PICKPLACE_WITH_ROS)
  target_sources(pickplace_executive PRIVATE live_planning.cc)
  target_link_libraries(pickplace_executive PUBLIC pickplace::ros)
endif()
