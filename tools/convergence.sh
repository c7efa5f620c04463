#!/usr/bin/env bash
# Convergence of P(phi) in the numerical parameters (MODEL §10.9 ◆): for each seed, a base
# compression and three variants that change one parameter each (C_v halved, the other k_n,
# dt halved), then the table of P(variant)/P(base) per phi (tools/convergence_table.py).
#   bash tools/convergence.sh [--n 1024] [--seeds "1 2 3"] [--material ice] [--cv 1e-5] [--kn 0.1]
#                             [--dt 0.1] [--phi-stop 0.3] [-o runs/convergence] [--jobs 2]
# Every run is one thread; --jobs runs go at once. Finished runs are kept and not redone, an
# interrupted one is resumed from its checkpoint.
set -euo pipefail
cd "$(dirname "$0")/.."
n=1024 seeds="1 2 3" material=ice cv=1e-5 kn=0.1 dt=0.1 phi_stop=0.3 out=runs/convergence jobs=2
while [ $# -gt 0 ]; do
  case "$1" in
    --n) n=$2 ;; --seeds) seeds=$2 ;; --material) material=$2 ;; --cv) cv=$2 ;; --kn) kn=$2 ;;
    --dt) dt=$2 ;; --phi-stop) phi_stop=$2 ;; -o|--output) out=$2 ;; --jobs) jobs=$2 ;;
    *) echo "convergence.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
  shift 2
done
build=${DUSTDEM_BUILD_DIR:-build}
dustdem=$build/dustdem
[ -x "$dustdem" ] || { echo "convergence.sh: $dustdem not built (run bash tools/test.sh or tools/main_job.sh first)" >&2; exit 1; }
half_cv=$(/usr/bin/python3 -c "print($cv / 2)")
half_dt=$(/usr/bin/python3 -c "print($dt / 2)")
other_kn=$(/usr/bin/python3 -c "print(0.01 if abs($kn - 0.1) < 1e-12 else 0.1)")
mkdir -p "$out"

jobs_file=$out/jobs.txt
: > "$jobs_file"
for seed in $seeds; do
  agg=$out/agg_${n}_seed$seed.h5
  [ -f "$agg" ] || "$dustdem" --log-level warn aggregate --n "$n" --seed "$seed" --material "$material" -o "$agg"
  for variant in "base $cv $kn $dt" "half_cv $half_cv $kn $dt" "kn_$other_kn $cv $other_kn $dt" "half_dt $cv $kn $half_dt"; do
    set -- $variant
    echo "$agg $out/seed${seed}_$1 $2 $3 $4" >> "$jobs_file"
  done
done

run_one() {  # AGG RUN_DIR CV KN DT
  local agg=$1 dir=$2 cv=$3 kn=$4 dt=$5
  if [ -f "$dir/run.log" ] && grep -q "reached phi_stop" "$dir/run.log"; then echo "kept   $dir"; return; fi
  if [ -n "$(ls "$dir"/checkpoints/ckpt_*.h5 2>/dev/null)" ]; then
    "$dustdem" resume "$dir" --threads 1 --max-steps 0 > "$dir.out" 2>&1  # lift a step limit of the first start
  else
    "$dustdem" compress "$agg" -o "$dir" --material "$material" --cv "$cv" --kn "$kn" --dt "$dt" \
      --phi-stop "$phi_stop" --threads 1 --force > "$dir.out" 2>&1
  fi
  if grep -q "reached phi_stop" "$dir/run.log"; then echo "done   $dir (C_v = $cv, k_n = $kn, dt = $dt t_c)"
  else echo "NOT FINISHED $dir: $(tail -n 1 "$dir.out")"; fi
}
export -f run_one
export dustdem material phi_stop
start=$(date +%s)
xargs -P "$jobs" -L 1 bash -c 'run_one "$@"' _ < "$jobs_file"
echo "== all runs in $(( $(date +%s) - start )) s"
/usr/bin/python3 tools/convergence_table.py "$out" --seeds "$seeds" --other-kn "$other_kn"
