#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the default example.
# (Today: the material constants and the kernel self-check; the compression comes with the engine.)
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
build=${DUSTDEM_BUILD_DIR:-build}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j"$(nproc)"
"$build/dustdem" material ice
"$build/dustdem" check-kernels
