# Google Benchmark programs, each comparing our code side by side with the tool a user would pick
# instead (DESIGN.md section 8). More programs join this file as their libraries land.

# geometry_bench: worldmodel's overlap and distance tests against FCL's.
find_package(fcl REQUIRED)
add_executable(geometry_bench geometry_bench.cc)
target_link_libraries(geometry_bench PRIVATE pickplace::worldmodel benchmark::benchmark fcl)
pickplace_warnings(geometry_bench)

# sensor_bench: the simulated PR2's stereo frame and laser sweep, and PCD reading/writing.
add_executable(sensor_bench sensor_bench.cc)
target_link_libraries(sensor_bench PRIVATE pickplace::drivers benchmark::benchmark)
target_compile_definitions(sensor_bench PRIVATE PICKPLACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
pickplace_warnings(sensor_bench)
