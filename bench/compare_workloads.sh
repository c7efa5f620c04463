#!/usr/bin/env bash
# The cost of a particle-step in a compressed state against the start of compression, one
# binary, the two workloads alternated (the VMs drift by 30 % from minute to minute, so the
# ratio is taken within each round). Prints each round and the median ratio (issue 12's
# "at most 1.6x at phi = 0.3").
#   bash bench/compare_workloads.sh DUSTDEM START_AGG.h5 CKPT.h5 [THREADS] [ROUNDS] [STEPS] [SKIN]
# SKIN (default 0.6, the default of a new run) is given to both, so a checkpoint made with
# another skin is timed like a production run.
set -euo pipefail
dustdem=$1 start=$2 ckpt=$3 threads=${4:-2} rounds=${5:-5} steps=${6:-800} skin=${7:-0.6}
log=$(mktemp)
trap 'rm -f "$log"' EXIT
# One run's particle-steps/s; a failed run stops the script with dustdem's own message.
rate() {
  local json
  if ! json=$("$dustdem" bench "$@" --skin "$skin" --steps "$steps" --threads "$threads" --json 2> "$log"); then
    echo "compare_workloads.sh: dustdem bench $* failed:" >&2
    printf '%s\n' "$json" >&2  # dustdem logs its errors to stdout
    cat "$log" >&2
    exit 1
  fi
  /usr/bin/python3 -c "import json,sys; print(json.load(sys.stdin)['particle_steps_per_s'])" <<< "$json"
}
rows=""
for _ in $(seq "$rounds"); do
  a=$(rate "$start")
  b=$(rate --checkpoint "$ckpt")
  rows+="$a $b"$'\n'
done
printf '%s' "$rows" | /usr/bin/python3 -c "
import statistics as st, sys
rows = [tuple(map(float, l.split())) for l in sys.stdin if l.strip()]
for a, b in rows: print('start %.4g  state %.4g particle-steps/s  cost ratio %.3f' % (a, b, a / b))
print('threads $threads, $steps steps a run, %d rounds: median cost ratio %.3f' % (len(rows), st.median(a / b for a, b in rows)))"
