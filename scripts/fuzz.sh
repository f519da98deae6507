#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan, in build-fuzz/) and runs each one for a
# bounded time on a copy of its seed corpus (fuzz/corpus/<target>/; the repo's corpus is not
# grown), with its dictionary (fuzz/dict/<target>.dict).
#   scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]   default 12 s each; targets: pcd manifest
#                                                      scene goal bag (bag only with ROS)
# Exits non-zero on any finding (crash, sanitizer report, uncaught exception, leak, timeout,
# out-of-memory) and prints the path of the input that caused it (kept in build-fuzz/findings/).
# Reproduce one with: build-fuzz/fuzz/<target>_fuzz <input>
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=${1:-12}
shift || true
dir=build-fuzz
mkdir -p "$dir"
if ! CC=clang CXX=clang++ cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DPICKPLACE_FUZZ=ON -DPICKPLACE_BUILD_TESTS=OFF -DPICKPLACE_BUILD_BENCH=OFF \
  >"$dir/fuzz-configure.log" 2>&1; then
  cat "$dir/fuzz-configure.log"
  exit 1
fi

targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(pcd manifest scene goal)
  if grep -q '^PICKPLACE_WITH_ROS:BOOL=ON' "$dir/CMakeCache.txt"; then targets+=(bag); fi
fi
build=()
for t in "${targets[@]}"; do build+=("${t}_fuzz"); done
cmake --build "$dir" -j 2 --target "${build[@]}"

# Longest input per target: a little above its largest seed.
max_len() {
  case "$1" in
    goal) echo 512 ;;
    pcd | manifest) echo 4096 ;;
    scene) echo 8192 ;;
    bag) echo 32768 ;;
  esac
}

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
failed=0
for t in "${targets[@]}"; do
  cp -r "fuzz/corpus/$t" "$work/$t"
  findings="$dir/findings/$t"
  mkdir -p "$findings"
  log="$work/$t.log"
  rc=0
  "$dir/fuzz/${t}_fuzz" "$work/$t" -max_total_time="$seconds" -max_len="$(max_len "$t")" \
    -timeout=10 -rss_limit_mb=2048 -dict="fuzz/dict/$t.dict" -artifact_prefix="$findings/" \
    -print_final_stats=1 >"$log" 2>&1 || rc=$?
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  if [ "$rc" -eq 0 ]; then
    echo "fuzz: $t: no findings in ${seconds} s (${runs:-?} inputs)"
  else
    failed=1
    echo "fuzz: $t: FINDING (exit status $rc)"
    grep -E '^(==[0-9]+==ERROR|SUMMARY|.*runtime error|.*terminate called|.*what\(\))' "$log" |
      head -5 || true
    sed -n 's/.*Test unit written to \(.*\)$/fuzz: input: \1/p' "$log"
    echo "fuzz: full log: $findings/$t.log"
    cp "$log" "$findings/$t.log"
  fi
done
exit "$failed"
