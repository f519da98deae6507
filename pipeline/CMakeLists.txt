# pipeline: the perception pipeline (crop -> segmentation -> collision map), the object tracker
# (identity and permanence across frames) and the sensor-frame types they consume.
add_library(pickplace_pipeline
  perception.cc object_tracker.cc scene_comparison.cc cloud_thinning.cc)
add_library(pickplace::pipeline ALIAS pickplace_pipeline)
target_include_directories(pickplace_pipeline PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pickplace_pipeline PUBLIC pickplace::worldmodel pickplace::segmentation)
pickplace_warnings(pickplace_pipeline)
