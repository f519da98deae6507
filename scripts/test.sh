#!/usr/bin/env bash
# Checks the source structure (scripts/check_structure.py), then builds pickplace and runs the
# whole test suite.
#   scripts/test.sh             release build in build/
#   scripts/test.sh --sanitize  AddressSanitizer + UndefinedBehaviorSanitizer build in build-asan/
#   scripts/test.sh --tsan      ThreadSanitizer build in build-tsan/ of what runs threads only:
#                               the pickplace binary, drivers_test (the simulated stereo
#                               camera's workers) and drivers_ros_live_test (the live and sim
#                               nodes, run as child processes from this build); their tests only
# Exits non-zero when the structure check, the build or any test fails (under TSan: any report,
# in a test or in a node it started; suppressions only for uninstrumented libraries,
# scripts/tsan.supp).
set -euo pipefail
cd "$(dirname "$0")/.."
/usr/bin/python3 scripts/check_structure.py

jobs=$(nproc 2>/dev/null || echo 2)
targets=()
tests=()
if [ "${1:-}" = "--sanitize" ]; then
  dir=build-asan
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPICKPLACE_SANITIZE=ON \
        -DPICKPLACE_BUILD_BENCH=OFF
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
elif [ "${1:-}" = "--tsan" ]; then
  dir=build-tsan
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPICKPLACE_TSAN=ON \
        -DPICKPLACE_BUILD_BENCH=OFF
  targets=(--target pickplace drivers_test)
  if grep -q '^PICKPLACE_WITH_ROS:BOOL=ON' "$dir/CMakeCache.txt" &&
     grep -q '^PICKPLACE_ROSCORE:FILEPATH=/' "$dir/CMakeCache.txt"; then
    targets+=(drivers_ros_live_test)
  fi
  # The tests of the targets above; the others' placeholders (<target>_NOT_BUILT) are skipped.
  tests=(-E '_NOT_BUILT$')
  # Also read by the test discovery during the build, and inherited by the nodes the ROS tests
  # start. A report stops the process with exit code 66, which fails the test (the ROS tests
  # also look for reports in the nodes' logs).
  export TSAN_OPTIONS="halt_on_error=1 exitcode=66 second_deadlock_stack=1 \
suppressions=$PWD/scripts/tsan.supp"
else
  dir=build
  cmake -S . -B "$dir" -G Ninja
fi
cmake --build "$dir" -j "$jobs" "${targets[@]}"
ctest --test-dir "$dir" --output-on-failure -j "$jobs" "${tests[@]}"
