#!/usr/bin/env bash
# posetriage setup: install the Debian packages, build Release into build/, then run a job.
#   scripts/bootstrap.sh demo   install + build + the demo: a short closed-loop grasp benchmark (Table III)
#   scripts/bootstrap.sh test   install + build + the whole test suite (ctest)
#   scripts/bootstrap.sh build  install + build only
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
  libopenblas-dev libcli11-dev nlohmann-json3-dev libspdlog-dev libpng-dev libhdf5-dev
  libzmq3-dev cppzmq-dev libprotobuf-dev protobuf-compiler
)

usage() {
  echo "usage: scripts/bootstrap.sh demo|test|build" >&2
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

[ $# -eq 1 ] || usage
case "$1" in
  demo)
    install_packages
    build
    # From the repository root: the demo's configs name models/ and configs/ relative to it.
    cd "$root"
    "$build_dir/posetriage" demo --out "$build_dir/demo"
    ;;
  test)
    install_packages
    build
    ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" --timeout 900
    ;;
  build)
    install_packages
    build
    ;;
  *) usage ;;
esac
