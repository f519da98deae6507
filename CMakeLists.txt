cmake_minimum_required(VERSION 3.20)
# C is enabled on purpose: Debian's PCL config pulls in VTK, whose MPI probe needs a C compiler.
project(pickplace VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(PICKPLACE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PICKPLACE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(PICKPLACE_BUILD_BENCH "Build the Google Benchmark programs" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

include(cmake/PickplaceWarnings.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(octomap REQUIRED)
find_package(PCL 1.12 REQUIRED COMPONENTS common io)
find_package(Threads REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

# ROS 1 is optional (docs/architecture.md, "Layers"): drivers/ros and the live/sim-node commands.
include(drivers/ros/ros1.cmake)
option(PICKPLACE_WITH_ROS "Build drivers/ros (rosbags, the live node)" ${PICKPLACE_ROS1_FOUND})
if(PICKPLACE_WITH_ROS AND NOT PICKPLACE_ROS1_FOUND)
  message(FATAL_ERROR "PICKPLACE_WITH_ROS is ON but ROS 1 is missing: ${PICKPLACE_ROS1_MISSING}")
endif()

if(PICKPLACE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# libFuzzer targets in fuzz/ (scripts/fuzz.sh). Everything in this build is instrumented for the
# fuzzer and built with ASan + UBSan; only clang has libFuzzer.
option(PICKPLACE_FUZZ "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
if(PICKPLACE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang" OR NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "PICKPLACE_FUZZ needs clang (libFuzzer); configure a separate build dir "
                        "with CC=clang CXX=clang++ (compilers now: ${CMAKE_C_COMPILER_ID}, "
                        "${CMAKE_CXX_COMPILER_ID})")
  endif()
  # -Wno-unknown-warning-option: gcc's -Wshadow=local (PickplaceWarnings.cmake) is not clang's.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined -Wno-unknown-warning-option)
  add_link_options(-fsanitize=address,undefined)
endif()

# ThreadSanitizer (scripts/test.sh --tsan): the threaded code (the live and sim nodes, the
# simulated stereo camera's workers) and its tests. TSan and ASan cannot share a process.
option(PICKPLACE_TSAN "Build with ThreadSanitizer" OFF)
if(PICKPLACE_TSAN)
  if(PICKPLACE_SANITIZE OR PICKPLACE_FUZZ)
    message(FATAL_ERROR "PICKPLACE_TSAN cannot be combined with PICKPLACE_SANITIZE or "
                        "PICKPLACE_FUZZ (ThreadSanitizer and AddressSanitizer exclude each "
                        "other): configure a separate build dir with only PICKPLACE_TSAN=ON")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# Where the shipped scenes and recordings live, for the app's defaults and for tests.
set(PICKPLACE_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

# Libraries in dependency order (docs/architecture.md, "Layers"): each folder only uses folders above it.
add_subdirectory(worldmodel)
add_subdirectory(segmentation)
add_subdirectory(pipeline)
add_subdirectory(planning)
add_subdirectory(drivers)
add_subdirectory(executive)
add_subdirectory(apps)
if(PICKPLACE_FUZZ)
  add_subdirectory(fuzz)
endif()

if(PICKPLACE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(PICKPLACE_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: bench/ is not built")
  endif()
endif()
