#!/usr/bin/env bash
# Runs every benchmark and prints the figures recorded in bench/RESULTS.md (never asserts).
#   bash bench/run_benchmarks.sh [BUILD_DIR]
# Compressed workloads (phi ~ 0.1 and 0.3) are made once by a fast compression (C_v = 1e-5)
# of a 2^12 aggregate and cached under bench/cache/ (a faster C_v, e.g. 1e-4, shock-compresses
# the aggregate to <Z> = 2.5 by phi = 0.01: not a representative state).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
dustdem=$build/dustdem
cache=bench/cache
mkdir -p "$cache"
echo "== $(date -u +%Y-%m-%dT%H:%MZ) $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2) x $(nproc)"

echo "== JKR kernel"
"$build/bench/bench_kernels"

echo "== aggregate generation"
for n in 16384 1048576; do
  "$dustdem" aggregate --n $n --seed 1 -o "$cache/agg_$n.h5" --force 2>&1 | grep -E "built in"
done
for t in 1 2; do
  OMP_NUM_THREADS=$t "$dustdem" aggregate --n 16384 --seed 1 -o "$cache/agg_16384_t$t.h5" --force 2>&1 | grep -E "built in" | sed "s/^/threads=$t /"
done

echo "== engine, 2^14 BCCA at the start of compression"
for t in 1 2; do "$dustdem" bench "$cache/agg_16384.h5" --steps 3000 --threads $t; done

echo "== side by side with LAMMPS (pair_style granular, bench/lammps/in.bench), the 2^14 BCCA of seed 11, alternating"
if command -v lmp > /dev/null; then
  [ -f "$cache/agg_16384_s11.h5" ] || "$dustdem" aggregate --n 16384 --seed 11 -o "$cache/agg_16384_s11.h5" --force > /dev/null 2>&1
  /usr/bin/python3 bench/lammps/export_data.py "$cache/agg_16384_s11.h5" "$cache/agg_16384_s11.data"
  rates=$(mktemp)
  for _ in 1 2 3 4 5; do
    # "Loop time of S on 1 procs for N steps with A atoms": the last one is the timed run.
    (cd "$cache" && lmp -in "$OLDPWD/bench/lammps/in.bench" -var data agg_16384_s11.data -var steps 1000 -log none) |
      awk '/^Loop time/ {r = $9 * $12 / $4} END {print "lammps_1rank", r}' >> "$rates"
    for t in 1 2; do
      "$dustdem" bench "$cache/agg_16384_s11.h5" --steps 1000 --threads $t --json |
        /usr/bin/python3 -c "import json,sys; print('dustdem_%sthreads' % sys.argv[1], json.load(sys.stdin)['particle_steps_per_s'])" $t >> "$rates"
    done
  done
  /usr/bin/python3 - "$rates" <<'PY'
import statistics as st, sys
rows = [l.split() for l in open(sys.argv[1])]
med = {k: st.median(float(v) for kk, v in rows if kk == k) for k in dict.fromkeys(k for k, _ in rows)}
for k, v in med.items(): print("%-18s median %.4g particle-steps/s" % (k, v))
print("dustdem / LAMMPS 1 rank: 1 thread %.2fx, 2 threads %.2fx" % (med["dustdem_1threads"] / med["lammps_1rank"], med["dustdem_2threads"] / med["lammps_1rank"]))
PY
  rm -f "$rates"
else
  echo "lmp not installed (apt-get install lammps): skipped"
fi

echo "== size sweep (1 thread)"
for k in 10 12 14 16 18 20; do
  n=$((1 << k))
  [ -f "$cache/agg_$n.h5" ] || "$dustdem" aggregate --n $n --seed 1 -o "$cache/agg_$n.h5" --force > /dev/null 2>&1
  steps=$(( 50000000 / n + 200 ))
  "$dustdem" bench "$cache/agg_$n.h5" --steps $steps --threads 1 --json
done

echo "== compressed workloads (cached compression of the 2^14 BCCA, seed 11, C_v = 1e-5: phi = 0.1 and 0.3)"
# Made once (about 10 min on 2 threads): stopped at step 789801 (phi = 0.100, a checkpoint),
# then resumed to phi = 0.3 (step 972903). The two checkpoints are copied out of the run, since
# the run keeps only its last two (those the resume writes at the snapshots displace the first).
# A cache another checkpoint schema wrote is remade.
comp=$cache/compressed_2p14
phi01=$cache/ckpt_789801_phi0.1.h5 phi03=$cache/ckpt_972903_phi0.3.h5  # ckpt_*: compare_builds.sh benches it as a checkpoint
for ckpt in "$phi01" "$phi03"; do
  if [ -f "$ckpt" ] && ! "$dustdem" bench --checkpoint "$ckpt" --steps 1 --threads 1 > /dev/null 2>&1; then
    echo "cached $ckpt is not readable by this dustdem: remaking the compressed workloads"
    rm -rf "$comp" "$phi01" "$phi03"
    break
  fi
done
if [ ! -f "$phi01" ] || [ ! -f "$phi03" ]; then
  rm -rf "$comp"
  t0=$(date +%s.%N)
  "$dustdem" aggregate --n 16384 --seed 11 -o "$cache/agg_16384_s11.h5" --force > /dev/null 2>&1
  "$dustdem" compress "$cache/agg_16384_s11.h5" -o "$comp" --cv 1e-5 --kn 0.1 --phi-stop 0.3 --max-steps 789801 \
    --checkpoint-minutes 600 --progress-seconds 60 --force > "$cache/compressed_2p14.log" 2>&1
  cp "$comp/checkpoints/ckpt_789801.h5" "$phi01"
  "$dustdem" resume "$comp" --max-steps 0 >> "$cache/compressed_2p14.log" 2>&1
  cp "$comp/checkpoints/ckpt_972903.h5" "$phi03"
  # The issue's "whole run": this compression from the start to phi = 0.3, OpenMP's default threads.
  echo "whole run (2^14 seed 11, C_v = 1e-5, start to phi = 0.3, 972903 steps): $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN {printf "%.1f", b - a}') s"
fi
for ckpt in "$phi01" "$phi03"; do
  for t in 1 2; do "$dustdem" bench --checkpoint "$ckpt" --steps 1000 --threads $t; done
done

echo "== cost per particle-step at phi = 0.3 against the start (alternated, 2 threads)"
[ -f "$cache/agg_16384_s11.h5" ] || "$dustdem" aggregate --n 16384 --seed 11 -o "$cache/agg_16384_s11.h5" --force > /dev/null 2>&1
bash bench/compare_workloads.sh "$dustdem" "$cache/agg_16384_s11.h5" "$phi03" 2 5 800
