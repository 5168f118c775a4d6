#!/usr/bin/env bash
# posetriage setup: install the Debian packages, build Release into build/, then run a job.
#   scripts/bootstrap.sh demo   install + build + the demo: a short closed-loop grasp benchmark (Table III)
#   scripts/bootstrap.sh test   install + build + the whole test suite (ctest), and the sanitize job
#   scripts/bootstrap.sh sanitize  install + the fast tests under ASan/UBSan + every fuzz target briefly
#   scripts/bootstrap.sh build  install + build only
#   scripts/bootstrap.sh format install + apply .clang-format to every C++ file (test checks it)
# Idempotent: packages already installed are not fetched again, the build is incremental.
set -euo pipefail

readonly root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
readonly build_dir="${POSETRIAGE_BUILD_DIR:-${root}/build}"
readonly jobs="${POSETRIAGE_JOBS:-2}"

# Every system package the project needs, in one list.
readonly packages=(
  build-essential cmake g++ git pkg-config
  libeigen3-dev libpcl-dev libnanoflann-dev libassimp-dev libnlopt-cxx-dev libyaml-cpp-dev
  libgtest-dev libgmock-dev libbenchmark-dev libmujoco-dev libosmesa6-dev libtorch-dev
  libopenblas-dev libcli11-dev nlohmann-json3-dev libspdlog-dev libpng-dev libhdf5-dev libssl-dev
  libcairo2-dev libqhull-dev libzmq3-dev cppzmq-dev libprotobuf-dev protobuf-compiler
  clang libclang-rt-14-dev llvm-14 clang-format-14
)

# The sanitize job (scripts/fuzz.sh builds them with clang, ASan and UBSan in build-fuzz/): the
# fast part of the suite, then every fuzz target for a fixed budget of seconds each.
readonly sanitized_tests=(posetriage_core_tests posetriage_remote_tests posetriage_robot_config_tests)
# Left out of the sanitized core tests: the ICP basin properties (about 170 s each under the
# sanitizers, and the ordinary build runs them; built with clang, box_cracker recovers 283-285
# of 324 starts, under their 90 % bar, with no sanitizer report).
readonly core_sanitized_filter='-*IcpBasin*'
# Fuzz targets that still find a known defect, left out of the job until it is fixed (none now;
# PCL's PCD reader, which fuzz_point_cloud overflowed, was replaced in f88c0ed).
readonly fuzz_pending=()
readonly fuzz_seconds="${POSETRIAGE_FUZZ_SECONDS:-20}"

# Every C++ file of the repository (third_party holds CMake glue only), NUL-separated.
cpp_sources() {
  if ! git -C "$root" rev-parse --is-inside-work-tree >/dev/null 2>&1; then
    echo "bootstrap.sh: ${root} is not a git checkout; the format check lists files with git" >&2
    return 1
  fi
  git -C "$root" ls-files -z --full-name -- '*.cpp' '*.hpp' ':!third_party/**' |
    sed -z "s|^|${root}/|"
}

# The checked-in .clang-format must stay applied: list the files it would change and fail.
check_format() {
  local unformatted
  unformatted="$(cpp_sources | xargs -0 -n 50 clang-format-14 --style=file --dry-run 2>&1 |
    sed -n 's/^\([^:]*\):[0-9]*:[0-9]*: warning: code should be clang-formatted.*/\1/p' |
    sort -u)"
  if [[ -n "$unformatted" ]]; then
    echo "these files are not formatted by .clang-format (scripts/bootstrap.sh format fixes it):" >&2
    echo "$unformatted" | sed "s|^${root}/|  |" >&2
    return 1
  fi
}

usage() {
  echo "usage: scripts/bootstrap.sh demo|test|sanitize|build|format" >&2
  exit 2
}

install_packages() {
  local missing=()
  local p
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    echo "bootstrap: all ${#packages[@]} system packages present"
    return
  fi
  echo "bootstrap: installing ${missing[*]}"
  local sudo=()
  [ "$(id -u)" -ne 0 ] && sudo=(sudo)
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -q
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
    "${missing[@]}"
}

build() {
  cmake -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release
  cmake --build "$build_dir" -j "$jobs"
}

sanitize() {
  local start=$SECONDS fuzz_targets=() t
  for t in $("$root/scripts/fuzz.sh" --list); do
    [[ " ${fuzz_pending[*]} " == *" $t "* ]] || fuzz_targets+=("$t")
  done
  "$root/scripts/fuzz.sh" --build "${sanitized_tests[@]}" "${fuzz_targets[@]}"
  local built=$SECONDS
  for t in "${sanitized_tests[@]}"; do
    if [ "$t" = posetriage_core_tests ]; then
      "$root/scripts/fuzz.sh" --test "$t" "--gtest_filter=$core_sanitized_filter"
    else
      "$root/scripts/fuzz.sh" --test "$t"
    fi
  done
  for t in "${fuzz_targets[@]}"; do "$root/scripts/fuzz.sh" "$t" "$fuzz_seconds"; done
  echo "bootstrap: sanitize job: built in $((built - start)) s; ${#sanitized_tests[@]} test binaries and" \
    "${#fuzz_targets[@]} fuzz targets run in $((SECONDS - built)) s"
}

[ $# -eq 1 ] || usage
case "$1" in
  demo)
    install_packages
    build
    # From the repository root: the demo's configs name models/ and configs/ relative to it.
    cd "$root"
    "$build_dir/posetriage" demo --force --out "$build_dir/demo"
    ;;
  test)
    install_packages
    check_format
    build
    sanitize
    ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" --timeout 900
    ;;
  sanitize)
    install_packages
    sanitize
    ;;
  build)
    install_packages
    build
    ;;
  format)
    install_packages
    cpp_sources | xargs -0 clang-format-14 -i --style=file
    ;;
  *) usage ;;
esac
