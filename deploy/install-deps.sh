#!/usr/bin/env bash
# Installs ERCS's build and test dependencies from Debian 12's archive.
# Idempotent: does nothing when everything is already installed.
#
#   deploy/install-deps.sh               build, run and every test's tools
#   deploy/install-deps.sh --build-only  build and run only (the demo, an image)
#
# Tests never install packages themselves: a test whose tool is missing fails
# saying to run this script (the headless-browser test is skipped instead).
set -euo pipefail
build_only=0
case "${1:-}" in
  "") ;;
  --build-only) build_only=1 ;;
  *) echo "usage: $0 [--build-only]" >&2; exit 2 ;;
esac
packages=(
  cmake ninja-build g++ pkg-config git
  libbullet-dev libeigen3-dev libzmq3-dev cppzmq-dev libprotobuf-dev protobuf-compiler
  libsqlite3-dev sqlite3 libspdlog-dev libfmt-dev libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev libtomlplusplus-dev nlohmann-json3-dev libsodium-dev libboost-math-dev  # SHA-256; the statistics' distributions
  libcpp-httplib-dev libssl-dev zlib1g-dev libbrotli-dev  # ercs-query serve (httplib.h includes their headers)
  gnuplot-nox  # ercs-query report's plots
  libtinygltf-dev
)
# The replay viewer is bundled with npm at build time (viewer/, ERCS_BUILD_VIEWER):
# Debian's nodejs + npm, unless an npm (e.g. NodeSource's) is already on PATH.
if ! command -v npm >/dev/null 2>&1; then
  packages+=(nodejs npm)
fi
if ((!build_only)); then
  packages+=(
    python3 python3-yaml  # shell tests' helpers; tests/deploy's manifest checks
    python3-pandas        # python/ercs (the ledger as DataFrames) and examples/
    curl                  # tests/e2e/dashboard_test.sh: requests to ercs-query serve
    iproute2              # ss (tests/lib.sh free_port), ip netns (multihost, faults partition)
    iptables              # tests/faults: the network-partition case
    slurm-wlm munge       # tests/slurm: a private single-node Slurm cluster
    chromium              # tests/replay: the viewer in a headless browser
    clang libclang-rt-14-dev  # fuzzing (tests/fuzz/run-fuzzers.sh): libFuzzer and sanitizer runtimes
  )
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
# python/ercs on the path of Debian's interpreter (`import ercs` from
# anywhere; python3-pandas is built for it): a .pth file naming this
# checkout's python/ folder in its first site-packages folder, when that is
# writable (root); otherwise the line to use instead. Another python3 first
# on PATH (pyenv, a venv) does not see Debian's pandas: use /usr/bin/python3.
py=/usr/bin/python3
[ -x "$py" ] || py=$(command -v python3 || true)
if [ -n "$py" ]; then
  here=$(cd "$(dirname "$0")/.." && pwd)
  site=$("$py" -c 'import site; print(site.getsitepackages()[0])' 2>/dev/null || true)
  if [ -n "$site" ] && { mkdir -p "$site" 2>/dev/null && [ -w "$site" ]; }; then
    echo "$here/python" >"$site/ercs.pth"
  else
    echo "python/ercs: add $here/python to PYTHONPATH to import ercs" >&2
  fi
fi
