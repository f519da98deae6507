# One GoogleTest binary per library, mirroring the source tree.
set(PICKPLACE_TEST_DATA_DIR ${PROJECT_SOURCE_DIR}/datasets)
get_filename_component(PICKPLACE_SHARED_DATASETS ${PROJECT_SOURCE_DIR}/../shared/datasets ABSOLUTE)

function(pickplace_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    PICKPLACE_DATASETS_DIR="${PICKPLACE_TEST_DATA_DIR}"
    PICKPLACE_SHARED_DATASETS="${PICKPLACE_SHARED_DATASETS}")
  pickplace_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(worldmodel)
add_subdirectory(segmentation)
add_subdirectory(pipeline)
add_subdirectory(planning)
add_subdirectory(drivers)
add_subdirectory(executive)
add_subdirectory(apps)

# The structure check's own scanner tests (the check itself runs in scripts/test.sh and CI).
add_test(NAME check_structure_self_test
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_structure.py --self-test)
