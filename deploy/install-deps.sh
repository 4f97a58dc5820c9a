#!/usr/bin/env bash
# Installs ERCS's build and test dependencies from Debian 12's archive.
# Idempotent: does nothing when everything is already installed.
set -euo pipefail
packages=(
  cmake ninja-build g++ pkg-config git
  libbullet-dev libeigen3-dev libzmq3-dev cppzmq-dev libprotobuf-dev protobuf-compiler
  libsqlite3-dev sqlite3 libspdlog-dev libfmt-dev libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev libtomlplusplus-dev nlohmann-json3-dev
  gnuplot-nox
  # fuzzing (tests/fuzz/run-fuzzers.sh): clang and its libFuzzer/sanitizer runtimes
  clang libclang-rt-14-dev
  iptables  # tests/faults: the network-partition case
  libtinygltf-dev chromium
)
# The replay viewer is bundled with npm at build time (viewer/, ERCS_BUILD_VIEWER):
# Debian's nodejs + npm, unless an npm (e.g. NodeSource's) is already on PATH.
if ! command -v npm >/dev/null 2>&1; then
  packages+=(nodejs npm)
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
