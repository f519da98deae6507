# segmentation: table finding, object segmentation and per-point labelling of real clouds
# (docs/architecture.md, "Perception"). PCL stays private: our headers expose only worldmodel types.
find_package(PCL 1.12 REQUIRED COMPONENTS common kdtree)
add_library(pickplace_segmentation
  cabinet_builder.cc
  evaluation.cc
  geometry_2d.cc
  object_segmenter.cc
  object_shape.cc
  scene_segmenter.cc
  surface_samples.cc
  table_finder.cc
  tabletop_segmenter.cc
)
add_library(pickplace::segmentation ALIAS pickplace_segmentation)
target_include_directories(pickplace_segmentation PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(pickplace_segmentation SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(pickplace_segmentation
  PUBLIC pickplace::worldmodel
  PRIVATE ${PCL_LIBRARIES})
pickplace_warnings(pickplace_segmentation)
