#!/usr/bin/env bash
# The main job: installs what is missing, builds, makes a BCCA aggregate, compresses it,
# analyses the run and draws the paper's figures.
#   bash tools/main_job.sh [--preset quick|paper-ice|paper-glass] [--threads N]
# quick (default): 2^10 ice monomers, C_v = 1e-5, k_n = 0.1, to phi = 0.3 (minutes).
# paper-ice:   2^14 ice,   C_v = 1e-7, k_n = 0.01, to phi = 0.5 (the paper's run: days).
# paper-glass: 2^14 glass, C_v = 3e-7, k_n = 0.1,  to phi = 0.5.
# A paper run that was interrupted is resumed from its newest checkpoint by the same command.
set -euo pipefail
cd "$(dirname "$0")/.."

preset=quick
threads=$(nproc)
while [ $# -gt 0 ]; do
  case "$1" in
    --preset) preset=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    *) echo "main_job.sh: unknown option '$1' (use --preset quick|paper-ice|paper-glass, --threads N)" >&2; exit 2 ;;
  esac
done
case "$preset" in
  quick)       n=1024;  material=ice;   cv=1e-5; kn=0.1;  phi_stop=0.3 ;;
  paper-ice)   n=16384; material=ice;   cv=1e-7; kn=0.01; phi_stop=0.5 ;;
  paper-glass) n=16384; material=glass; cv=3e-7; kn=0.1;  phi_stop=0.5 ;;
  *) echo "main_job.sh: unknown preset '$preset' (quick, paper-ice, paper-glass)" >&2; exit 2 ;;
esac

bash tools/setup.sh
build=${DUSTDEM_BUILD_DIR:-build}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$build" -j"$(nproc)"
dustdem="$build/dustdem"

run_dir=runs/$preset
mkdir -p runs
agg=runs/${preset}_aggregate.h5
if [ -d "$run_dir/checkpoints" ] && [ -n "$(ls "$run_dir"/checkpoints/ckpt_*.h5 2>/dev/null)" ] && [ "$preset" != quick ]; then
  echo "== resuming $run_dir from its newest checkpoint"
  "$dustdem" resume "$run_dir" --threads "$threads"
else
  "$dustdem" aggregate --n "$n" --seed 1 --material "$material" -o "$agg" --force
  # Estimated run time from the measured speed on this machine (MODEL §5: steps = ln(phi_stop/phi0) / (6 C_v dt/t_c)).
  "$dustdem" bench "$agg" --steps 300 --threads "$threads" --json > runs/${preset}_bench.json
  /usr/bin/python3 - "$phi_stop" "$cv" runs/${preset}_bench.json <<'PY'
import json, math, sys
phi_stop, cv = float(sys.argv[1]), float(sys.argv[2])
b = json.load(open(sys.argv[3]))
steps = math.log(phi_stop / b["phi"]) / (6 * cv * 0.1)
# Contacts grow from <Z> = 2 to about 2 + 9.38 phi^1.62; the cost per step grows with them.
growth = (2 + 9.38 * phi_stop ** 1.62 + 2) / 4
seconds = steps * b["n"] * growth / b["particle_steps_per_s"]
print("== estimated run time: %.0f steps at %.3g particle-steps/s (%d threads): %.1f min (%.2f days)"
      % (steps, b["particle_steps_per_s"], b["threads"], seconds / 60, seconds / 86400))
PY
  "$dustdem" compress "$agg" -o "$run_dir" --material "$material" --cv "$cv" --kn "$kn" --phi-stop "$phi_stop" \
    --threads "$threads" --force
fi
"$dustdem" analyze "$run_dir"
/usr/bin/python3 tools/figures.py "$run_dir" -o "$run_dir/figures"
echo "== figures (PNG, PDF, and the CSV behind each): $run_dir/figures"
