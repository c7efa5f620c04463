#!/usr/bin/env bash
# tools/figures.py end to end on a tiny run: every figure of issue 6 as PNG + PDF with its CSV,
# two runs on the overlay plots, and one clear line (exit 1) for a directory that is not a run.
#   bash tests/test_figures.sh DUSTDEM_BINARY FIGURES_PY SCRATCH_DIR
set -euo pipefail
dustdem=$1 figures=$2 scratch=$3
rm -rf "$scratch" && mkdir -p "$scratch" && cd "$scratch"
fail() { echo "test_figures: FAIL: $*" >&2; exit 1; }

"$dustdem" --log-level warn aggregate --n 256 --seed 3 -o agg.h5
for m in ice glass; do
  "$dustdem" --log-level warn compress agg.h5 -o "$m" --material "$m" --cv 1e-4 --kn 0.1 --phi-stop 0.26 \
    --snapshot-phi 0.04,0.1,0.25 --threads 1
  "$dustdem" --log-level warn analyze "$m"
done
/usr/bin/python3 "$figures" ice glass -o figs > figures.log 2>&1 || { cat figures.log; fail "figures.py exited $?"; }
for f in fig1_box_phi0.04 fig1_box_phi0.10 fig2_fcum fig3_mean_force fig4_g fig5_Z fig6_pdiff fig7_fcum_runs pressure dissipation fabric_shape; do
  for ext in png pdf csv; do [ -s "figs/$f.$ext" ] || fail "figs/$f.$ext missing or empty"; done
done
# The overlay figures carry both runs, in the plot data and the CSV behind it.
for f in fig3_mean_force fig4_g fig5_Z fig7_fcum_runs fabric_shape; do
  for m in ice glass; do head -1 figs/$f.csv | grep -q "$m" || fail "$f.csv has no $m column: $(head -1 figs/$f.csv)"; done
done
# Not a run directory: one line naming it, exit 1, no traceback.
set +e
/usr/bin/python3 "$figures" no_such_run -o figs2 > bad.log 2>&1
rc=$?
set -e
[ $rc -eq 1 ] || fail "figures.py on a missing run exited $rc"
grep -q "no_such_run has no config.json" bad.log || fail "unexpected message: $(cat bad.log)"
! grep -q Traceback bad.log || fail "traceback: $(cat bad.log)"
echo "test_figures: all figures written and checked"
