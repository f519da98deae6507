pickplace_test(pipeline_test
  SOURCES
    object_tracker_test.cc
    perception_test.cc
    scene_comparison_test.cc
  LIBS pickplace::pipeline pickplace::drivers)

# The extreme inputs of issue 7 through the pickplace command (runs the binary).
pickplace_test(pipeline_cli_test
  SOURCES
    extreme_inputs_test.cc
  LIBS pickplace::pipeline pickplace::drivers)
target_compile_definitions(pipeline_cli_test PRIVATE PICKPLACE_BIN="$<TARGET_FILE:pickplace>")
add_dependencies(pipeline_cli_test pickplace)
