pickplace_test(pipeline_test
  SOURCES
    perception_test.cc
    scene_comparison_test.cc
  LIBS pickplace::pipeline pickplace::drivers)
