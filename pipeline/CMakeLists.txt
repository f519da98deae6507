# pipeline: the perception pipeline. For now the sensor-frame types it consumes (header only);
# segmentation and fusion arrive with the perception issue.
add_library(pickplace_pipeline INTERFACE)
add_library(pickplace::pipeline ALIAS pickplace_pipeline)
target_include_directories(pickplace_pipeline INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(pickplace_pipeline INTERFACE pickplace::worldmodel)
