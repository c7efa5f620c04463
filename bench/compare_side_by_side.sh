#!/usr/bin/env bash
# How to spend the machine's cores on two jobs: two 1-thread runs side by side against one
# 2-thread run, alternated round by round (the VMs drift by 30 % from minute to minute). Each
# arrangement is timed by the wall clock around it (both 1-thread runs together, from the start
# of the first to the end of the last), so that neither run's timing window includes a stretch
# where it ran alone. Prints each round and the median throughput of each. Pause other jobs first.
#   bash bench/compare_side_by_side.sh DUSTDEM AGG_OR_CKPT.h5 [ROUNDS] [STEPS] [SKIN]
# A checkpoint (ckpt_*.h5) is timed as a compressed state. Each 1-thread run makes STEPS steps,
# the 2-thread run 2 x STEPS: the same work in both arrangements.
set -euo pipefail
dustdem=${1:?usage: compare_side_by_side.sh DUSTDEM AGG_OR_CKPT.h5 [ROUNDS] [STEPS] [SKIN]}
input=${2:?usage: compare_side_by_side.sh DUSTDEM AGG_OR_CKPT.h5 [ROUNDS] [STEPS] [SKIN]}
rounds=${3:-3} steps=${4:-3000} skin=${5:-0.6}
extra=()
case "$(basename "$input")" in ckpt_*) extra=(--checkpoint) ;; esac
dir=$(mktemp -d)
# An interrupted script must not leave benchmarks running on the cores.
trap 'kill $(jobs -p) 2> /dev/null; wait; rm -rf "$dir"' EXIT
trap 'exit 130' INT TERM
run() {  # FILE STEPS THREADS: dustdem's JSON into FILE; its messages into FILE.err
  "$dustdem" bench "$input" ${extra[@]+"${extra[@]}"} --skin "$skin" --steps "$2" --threads "$3" --json > "$1" 2> "$1.err" ||
    { cat "$1" >> "$1.err"; rm -f "$1"; }  # dustdem logs its errors to stdout
}
check() {  # FILE...: stop with dustdem's message if a run failed
  for f in "$@"; do
    if [ ! -s "$f" ]; then
      echo "compare_side_by_side.sh: dustdem bench $input failed:" >&2
      cat "$f.err" >&2
      exit 1
    fi
  done
}
now() { date +%s.%N; }
rows=""
for r in $(seq "$rounds"); do
  t0=$(now)
  run "$dir/a$r" "$steps" 1 &
  run "$dir/b$r" "$steps" 1 &
  wait
  t1=$(now)
  check "$dir/a$r" "$dir/b$r"
  run "$dir/c$r" $((2 * steps)) 2
  t2=$(now)
  check "$dir/c$r"
  rows+="$dir/a$r $dir/b$r $dir/c$r $t0 $t1 $t2"$'\n'
done
printf '%s' "$rows" | /usr/bin/python3 -c "
import json, statistics as st, sys
pair, single = [], []
for line in sys.stdin:
    if not line.strip(): continue
    fa, fb, fc, t0, t1, t2 = line.split()
    a, b, c = (json.load(open(f)) for f in (fa, fb, fc))
    work = 2 * $steps * a['n']  # particle-steps of each arrangement
    p, s = work / (float(t1) - float(t0)), work / (float(t2) - float(t1))
    pair.append(p); single.append(s)
    print('two 1-thread runs %.4g particle-steps/s by the wall clock (each run: %.3g, %.3g)   one 2-thread run %.4g (run: %.3g)'
          % (p, a['particle_steps_per_s'], b['particle_steps_per_s'], s, c['particle_steps_per_s']))
print('median by the wall clock, load and warm-up included: two 1-thread runs %.4g, one 2-thread run %.4g particle-steps/s (%d rounds)'
      % (st.median(pair), st.median(single), len(pair)))"
