# One GoogleTest binary per library, mirroring the source tree.
set(PICKPLACE_TEST_DATA_DIR ${PROJECT_SOURCE_DIR}/datasets)

# The whole mOSD learning set (learn0.pcd .. learn44.pcd) is not shipped; the tests that need it
# carry the ctest label `mosd`, read it from here (or from the environment variable of the same
# name, which wins), and are skipped when it is missing, or fail when CI=true.
if(DEFINED ENV{PICKPLACE_MOSD_DIR})
  set(_mosd_default "$ENV{PICKPLACE_MOSD_DIR}")
else()
  get_filename_component(_mosd_default ${PROJECT_SOURCE_DIR}/../shared/datasets/mosd-learn ABSOLUTE)
endif()
set(PICKPLACE_MOSD_DIR "${_mosd_default}" CACHE PATH
    "Folder of the mOSD learning set (learn0.pcd .. learn44.pcd) for the tests labelled mosd")

# MOSD_SET_TESTS: a GoogleTest filter of the tests that need the whole mOSD set; they get the
# label `mosd`.
function(pickplace_test name)
  cmake_parse_arguments(ARG "" "MOSD_SET_TESTS" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    PICKPLACE_DATASETS_DIR="${PICKPLACE_TEST_DATA_DIR}"
    PICKPLACE_MOSD_DIR="${PICKPLACE_MOSD_DIR}")
  pickplace_warnings(${name})
  if(ARG_MOSD_SET_TESTS)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${ARG_MOSD_SET_TESTS}")
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${ARG_MOSD_SET_TESTS}"
                         PROPERTIES LABELS mosd)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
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
