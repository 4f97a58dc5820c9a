#!/usr/bin/env bash
# Configures and builds ERCS into ./build (Release with debug info).
# Extra arguments go to cmake, e.g. -DERCS_SANITIZE=ON.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@" >/dev/null
ninja -C build -j"$(nproc)"
