#!/usr/bin/env bash
# Installs what is missing, builds (Release, -O3) and runs the whole test suite with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
build=${DUSTDEM_BUILD_DIR:-build}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DDUSTDEM_WERROR="${DUSTDEM_WERROR:-OFF}" -DDUSTDEM_NATIVE=ON
cmake --build "$build" -j"$(nproc)"
ctest --test-dir "$build" --output-on-failure -j"$(nproc)"
# A short fuzz run of every reader (under 60 s of fuzzing) where clang++-14 is installed.
bash tests/fuzz/run_short.sh
