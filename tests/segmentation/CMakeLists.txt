pickplace_test(segmentation_test
  SOURCES
    cabinet_builder_test.cc
    evaluation_test.cc
    geometry_2d_test.cc
    object_segmenter_test.cc
    object_shape_test.cc
    scene_segmenter_test.cc
    surface_samples_test.cc
    table_finder_test.cc
    tabletop_segmenter_test.cc
    union_find_test.cc
  LIBS pickplace::segmentation pickplace::drivers
  # Over several scenes of the learning set (tabletop_segmenter_test.cc).
  MOSD_SET_TESTS "*/MosdTest.*:TabletopSegmenterTest.PartsNestInObjectsAndMatchTheTruthsParts")
