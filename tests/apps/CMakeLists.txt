pickplace_test(apps_test
  SOURCES
    cli_test.cc
    pickplace_command_test.cc
    run_command_test.cc
    trials_command_test.cc
  LIBS pickplace_cli pickplace::executive yaml-cpp)
target_compile_definitions(apps_test PRIVATE PICKPLACE_BIN="$<TARGET_FILE:pickplace>")
add_dependencies(apps_test pickplace)
