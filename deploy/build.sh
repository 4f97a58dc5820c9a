#!/usr/bin/env bash
# Configures and builds ERCS into ./build (Release with debug info).
#
#   deploy/build.sh [--targets "T1 T2 ..."] [CMAKE_ARGS...]
#
# Without --targets every target is built, tests and benchmarks included
# (what deploy/run-tests.sh needs). --targets LIST (or --targets=LIST) builds
# only the named Ninja targets, separated by spaces or commas, e.g.
#   deploy/build.sh --targets "ercs-master ercs-worker ercs-query"
# (what deploy/run-demo.sh needs). Every other argument goes to cmake, e.g.
#   deploy/build.sh -DERCS_SANITIZE=ON
# CMake options stick in build/CMakeCache.txt, so the configuration is the
# same whichever targets a later call builds.
set -euo pipefail
cd "$(dirname "$0")/.."
targets=""
cmake_args=()
while (($#)); do
  case $1 in
    --targets)
      (($# >= 2)) || { echo "build.sh: --targets needs a list of targets" >&2; exit 2; }
      targets=$2
      shift 2
      ;;
    --targets=*)
      targets=${1#--targets=}
      shift
      ;;
    *)
      cmake_args+=("$1")
      shift
      ;;
  esac
done
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo ${cmake_args[@]+"${cmake_args[@]}"} >/dev/null
# ${targets//,/ } unquoted on purpose: one word per target
# shellcheck disable=SC2086
ninja -C build -j"$(nproc)" ${targets//,/ }
