# fuzz: libFuzzer targets for every parser we own or wrap (issue 7, "Bad input"). Built only with
# PICKPLACE_FUZZ (clang; the top level instruments every library for the fuzzer and ASan/UBSan).
# Run them with scripts/fuzz.sh; the seed corpora and dictionaries are in corpus/ and dict/.
function(pickplace_fuzz_target name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  pickplace_warnings(${name})
endfunction()

pickplace_fuzz_target(pcd_fuzz pickplace::drivers)
pickplace_fuzz_target(manifest_fuzz pickplace::drivers)
pickplace_fuzz_target(scene_fuzz pickplace::worldmodel)
pickplace_fuzz_target(goal_fuzz pickplace::domain)
if(PICKPLACE_WITH_ROS)
  pickplace_fuzz_target(bag_fuzz pickplace::ros)
endif()
