pickplace_test(executive_test
  SOURCES
    json_writer_test.cc
    profile_test.cc
    primitive_runner_test.cc
    task_session_test.cc
    trials_test.cc
    truth_check_test.cc
  LIBS pickplace::executive yaml-cpp)
