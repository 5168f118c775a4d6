#!/usr/bin/env bash
# libFuzzer runs of the targets in tests/fuzz (issue 19), built with clang, AddressSanitizer and
# UndefinedBehaviorSanitizer in build-fuzz/ (the same build dir holds the sanitized tests that
# scripts/bootstrap.sh test runs).
#   scripts/fuzz.sh TARGET SECONDS        build TARGET and fuzz it for SECONDS from its seed corpus
#   scripts/fuzz.sh --build [TARGET...]   configure build-fuzz/ and build TARGETs (default: every
#                                         fuzz target); any target of the project may be named
#   scripts/fuzz.sh --list                the fuzz targets, one a line
#   scripts/fuzz.sh --test TARGET [ARG...]  run the GoogleTest binary TARGET of build-fuzz/ (built
#                                         with --build) under the same sanitizer settings
# The checked-in seeds (tests/fuzz/corpus/TARGET) are copied into build-fuzz/fuzz-corpus/TARGET,
# where libFuzzer adds what it finds, so the checked-in corpus stays as it is. Prints the number
# of executions; exits 1 on a crash, sanitizer report, leak, timeout (10 s per input) or an input
# that needs more than 2 GB, leaving the input in build-fuzz/fuzz-crashes/TARGET/ and the log in
# build-fuzz/fuzz-logs/TARGET.log. With POSETRIAGE_FUZZ_KEEP_GOING=1 the run goes on after a
# crash (libFuzzer's fork mode), keeping every crashing input, and prints how many it found.
set -euo pipefail

readonly root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
readonly build_dir="${POSETRIAGE_FUZZ_BUILD_DIR:-${root}/build-fuzz}"
readonly jobs="${POSETRIAGE_JOBS:-2}"
readonly fuzz_targets=(fuzz_robot_server fuzz_robot_client fuzz_pose_file fuzz_config fuzz_catalog fuzz_point_cloud fuzz_mesh
  fuzz_model_points)

usage() {
  echo "usage: scripts/fuzz.sh TARGET SECONDS | --build [TARGET...] | --list | --test TARGET [ARG...]" >&2
  exit 2
}

# Sanitizer settings for every run from this build: stop at the first report, readable stacks.
sanitizer_env() {
  export ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:strict_string_checks=1}"
  export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
  export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$root/tests/fuzz/lsan.supp:print_suppressions=0}"
  local symbolizer=/usr/lib/llvm-14/bin/llvm-symbolizer
  [ -x "$symbolizer" ] && export ASAN_SYMBOLIZER_PATH="${ASAN_SYMBOLIZER_PATH:-$symbolizer}"
  return 0
}

build() {
  # -O2 with line tables and the asserts on (no NDEBUG): sanitizers find more with them.
  mkdir -p "$build_dir"
  cmake -S "$root" -B "$build_dir" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only" \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only" -DPOSETRIAGE_SANITIZE=address,undefined \
    -DPOSETRIAGE_FUZZ=ON -DPOSETRIAGE_BUILD_BENCHMARKS=OFF >"$build_dir/configure.log" 2>&1 ||
    { cat "$build_dir/configure.log" >&2; exit 1; }
  cmake --build "$build_dir" -j "$jobs" --target "$@"
}

fuzz() {
  local target="$1" seconds="$2"
  local seeds="$root/tests/fuzz/corpus/$target"
  [ -d "$seeds" ] || { echo "fuzz: no seed corpus $seeds" >&2; exit 2; }
  build "$target"
  local corpus="$build_dir/fuzz-corpus/$target" crashes="$build_dir/fuzz-crashes/$target"
  local log="$build_dir/fuzz-logs/$target.log"
  mkdir -p "$corpus" "$crashes" "$(dirname "$log")"
  cp -n "$seeds"/* "$corpus"/ 2>/dev/null || true
  sanitizer_env
  local status=0 keep_going=()
  [ "${POSETRIAGE_FUZZ_KEEP_GOING:-0}" = 1 ] &&
    keep_going=(-fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1)
  "$build_dir/tests/fuzz/$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    "${keep_going[@]}" -artifact_prefix="$crashes/" "$corpus" >"$log" 2>&1 || status=$?
  local runs
  runs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)"
  if [ ${#keep_going[@]} -gt 0 ]; then
    # Fork mode's progress lines: "#RUNS: cov: ... oom/timeout/crash: O/T/C time: ...".
    local last
    last="$(grep -E '^#[0-9]+: cov:' "$log" | tail -1)"
    runs="$(sed -E 's/^#([0-9]+):.*/\1/' <<<"$last")"
    echo "fuzz: $target: ${runs:-?} executions in $seconds s, oom/timeout/crash" \
      "$(sed -E 's#.*oom/timeout/crash: ([0-9/]+).*#\1#' <<<"$last") (inputs in $crashes/)"
    return
  fi
  if [ "$status" -ne 0 ]; then
    tail -n 60 "$log" >&2
    echo "fuzz: $target FAILED after ${runs:-?} executions (exit $status); input in $crashes/, log $log" >&2
    exit 1
  fi
  echo "fuzz: $target: ${runs:-?} executions in $seconds s, 0 crashes ($(ls "$corpus" | wc -l) corpus inputs)"
}

[ $# -ge 1 ] || usage
case "$1" in
  --list)
    printf '%s\n' "${fuzz_targets[@]}"
    ;;
  --build)
    shift
    if [ $# -eq 0 ]; then build "${fuzz_targets[@]}"; else build "$@"; fi
    ;;
  --test)
    [ $# -ge 2 ] || usage
    sanitizer_env
    echo "fuzz: $2 under address,undefined"
    "$build_dir/tests/$2" --gtest_brief=1 "${@:3}"
    ;;
  -*) usage ;;
  *)
    [ $# -eq 2 ] || usage
    [[ "$2" =~ ^[1-9][0-9]*$ ]] || { echo "fuzz: SECONDS must be a positive whole number, got '$2'" >&2; exit 2; }
    fuzz "$1" "$2"
    ;;
esac
