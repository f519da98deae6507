# Google Benchmark programs, each comparing our code side by side with the tool a user would pick
# instead (README.md, "Benchmarks"). More programs join this file as their libraries land.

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

# segmentation_bench: the camera-frame tabletop segmentation on the labelled mOSD clouds against the
# classic ROS tabletop pipeline built from PCL; a plain program that prints the accuracy table.
find_package(PCL 1.12 REQUIRED
  COMPONENTS common io features filters kdtree sample_consensus search segmentation surface)
get_filename_component(PICKPLACE_BENCH_SHARED_DATASETS ${PROJECT_SOURCE_DIR}/../shared/datasets
                       ABSOLUTE)
add_executable(segmentation_bench segmentation_bench.cc)
target_include_directories(segmentation_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(segmentation_bench
  PRIVATE pickplace::segmentation pickplace::drivers ${PCL_LIBRARIES})
target_compile_definitions(segmentation_bench
  PRIVATE PICKPLACE_SHARED_DATASETS="${PICKPLACE_BENCH_SHARED_DATASETS}")
pickplace_warnings(segmentation_bench)

# perception_bench: Perception::Update on the shipped swap recording, and peak memory.
add_executable(perception_bench perception_bench.cc)
target_link_libraries(perception_bench PRIVATE pickplace::pipeline pickplace::drivers benchmark::benchmark)
target_compile_definitions(perception_bench PRIVATE PICKPLACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
pickplace_warnings(perception_bench)

# ik_bench: the PR2 right arm's analytic IK against KDL's joint-limited Newton-Raphson solver on
# the same 10,000 random reachable poses; a plain program that prints the table.
find_package(orocos_kdl REQUIRED)
add_executable(ik_bench ik_bench.cc)
target_link_libraries(ik_bench PRIVATE pickplace::motion ${orocos_kdl_LIBRARIES})
pickplace_warnings(ik_bench)

# collision_bench: the motion collision checker against FCL 0.7 (spheres vs boxes, cylinders, stereo
# voxel boxes and an fcl::OcTree) on the swap scene's perceived collision map; prints the table.
add_executable(collision_bench collision_bench.cc)
target_link_libraries(collision_bench
  PRIVATE pickplace::motion pickplace::pipeline pickplace::drivers fcl octomap octomath)
target_compile_definitions(collision_bench PRIVATE PICKPLACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
pickplace_warnings(collision_bench)

# live_bench: `pickplace live` against `pickplace sim-node` at the PR2's sensor rates, live pinned
# to one core: latency cloud -> collision map and whether it keeps up. Only with ROS.
if(PICKPLACE_WITH_ROS AND PICKPLACE_ROSCORE)
  add_executable(live_bench live_bench.cc)
  target_compile_definitions(live_bench PRIVATE
    PICKPLACE_BIN="$<TARGET_FILE:pickplace>" PICKPLACE_ROSCORE="${PICKPLACE_ROSCORE}")
  add_dependencies(live_bench pickplace)
  pickplace_warnings(live_bench)
endif()

# motion_bench: 200 seeded pick and place queries on the perceived swap scene, ours
# (PickPlacePlanner) against OMPL RRT-Connect with default settings and FCL as its checker, every
# returned path re-checked densely with FCL; prints the table.
find_package(ompl REQUIRED)
add_executable(motion_bench motion_bench.cc)
target_include_directories(motion_bench SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(motion_bench
  PRIVATE pickplace::motion pickplace::pipeline pickplace::drivers ${OMPL_LIBRARIES} fcl octomap
          octomath)
target_compile_definitions(motion_bench PRIVATE PICKPLACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
pickplace_warnings(motion_bench)

# extreme_cloud_bench: Perception::Update on a 5-million-point stereo cloud (the swap frame
# resampled to 2592 x 1944) with the swap laser sweep: time per update and peak RSS, with and
# without the thinning on input (issue 7).
add_executable(extreme_cloud_bench extreme_cloud_bench.cc)
target_link_libraries(extreme_cloud_bench PRIVATE pickplace::pipeline pickplace::drivers)
target_compile_definitions(extreme_cloud_bench PRIVATE PICKPLACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
pickplace_warnings(extreme_cloud_bench)
