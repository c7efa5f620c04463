#!/usr/bin/env bash
# How to spend the machine's cores on two jobs: two 1-thread runs side by side against one
# 2-thread run, alternated round by round (the VMs drift by 30 % from minute to minute). Prints
# each round and the median throughput of each arrangement. Pause other jobs first.
#   bash bench/compare_side_by_side.sh DUSTDEM AGG_OR_CKPT.h5 [ROUNDS] [STEPS] [SKIN]
# A checkpoint (ckpt_*.h5) is timed as a compressed state; the 2-thread run makes 2 x STEPS.
set -euo pipefail
dustdem=$1 input=$2 rounds=${3:-3} steps=${4:-3000} skin=${5:-0.6}
extra=()
case "$(basename "$input")" in ckpt_*) extra=(--checkpoint) ;; esac
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
# One run's particle-steps/s into FILE; a failed run leaves dustdem's message in FILE.err.
run() {  # FILE STEPS THREADS
  if "$dustdem" bench "$input" "${extra[@]}" --skin "$skin" --steps "$2" --threads "$3" --json > "$1.json" 2> "$1.err"; then
    /usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['particle_steps_per_s'])" "$1.json" > "$1"
  else
    cat "$1.json" >> "$1.err"  # dustdem logs its errors to stdout
  fi
}
fail() {
  echo "compare_side_by_side.sh: dustdem bench $input failed:" >&2
  cat "$1.err" >&2
  exit 1
}
rows=""
for r in $(seq "$rounds"); do
  run "$dir/a$r" "$steps" 1 &
  run "$dir/b$r" "$steps" 1 &
  wait
  run "$dir/c$r" $((2 * steps)) 2
  for f in a b c; do [ -s "$dir/$f$r" ] || fail "$dir/$f$r"; done
  rows+="$(cat "$dir/a$r") $(cat "$dir/b$r") $(cat "$dir/c$r")"$'\n'
done
printf '%s' "$rows" | /usr/bin/python3 -c "
import statistics as st, sys
rows = [tuple(map(float, l.split())) for l in sys.stdin if l.strip()]
for a, b, c in rows: print('two 1-thread runs %.4g + %.4g = %.4g   one 2-thread run %.4g particle-steps/s' % (a, b, a + b, c))
print('median: two 1-thread runs %.4g, one 2-thread run %.4g particle-steps/s (%d rounds)'
      % (st.median(a + b for a, b, _ in rows), st.median(c for _, _, c in rows), len(rows)))"
