#!/usr/bin/env bash
# A short fuzz run for CI (issue 14): builds the libFuzzer targets with clang++-14 in
# build-fuzz/ (DUSTDEM_FUZZ=ON) and runs each for 8 s from its committed corpus (40 s of
# fuzzing in all; new inputs go to a scratch folder, the committed corpus is not changed).
# The unsealed HDF5 seeds are left out here: from them the fuzzer reaches bugs inside HDF5
# 1.10.8 itself (tests/fuzz/README.md, known_hdf5/) at random, which would make CI flaky;
# the long runs of the README use them.
# A crash stops with its input saved under build-fuzz/crashes/<target>/; add it to
# tests/fuzz/regressions/<target>/ once fixed.  Usage: bash tests/fuzz/run_short.sh [SECONDS_EACH]
set -euo pipefail
cd "$(dirname "$0")/../.."
if ! command -v clang++-14 > /dev/null; then echo "fuzz: skipped, clang++-14 not installed"; exit 0; fi
each=${1:-8}
build=${DUSTDEM_FUZZ_BUILD_DIR:-build-fuzz}
targets="aggregate checkpoint snapshot timeseries_csv config"
CC=clang-14 CXX=clang++-14 cmake -S . -B "$build" -DDUSTDEM_FUZZ=ON -DBUILD_TESTING=OFF -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$build" -j"$(nproc)" $(for t in $targets; do printf -- '--target fuzz_%s ' "$t"; done) > /dev/null
for t in $targets; do
  scratch="$build/fuzz_scratch/$t" crashes="$build/crashes/$t"
  seeds="$build/fuzz_seeds/$t"
  rm -rf "$scratch" "$seeds" && mkdir -p "$scratch" "$crashes" "$seeds"
  find "tests/fuzz/corpus/$t" -type f ! -name '*_unsealed*' -exec cp {} "$seeds/" \;
  echo "fuzz: $t for ${each} s"
  LSAN_OPTIONS="suppressions=$PWD/tests/fuzz/lsan.supp" "$build/tests/fuzz/fuzz_$t" -max_total_time="$each" -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=10 \
    -artifact_prefix="$crashes/" -print_final_stats=1 "$scratch" "$seeds" 2>&1 |
    grep -E '^(stat::number_of_executed_units|stat::new_units_added|#[0-9]+ *DONE)|ERROR|SUMMARY' || true
  if compgen -G "$crashes/*" > /dev/null; then echo "fuzz: $t found a crash: $(ls "$crashes")" >&2; exit 1; fi
done
echo "fuzz: no crashes"
