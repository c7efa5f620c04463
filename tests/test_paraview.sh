#!/usr/bin/env bash
# run.xdmf end to end with ParaView's own readers: a tiny compression writes run.xdmf after each
# snapshot, `dustdem export RUN_DIR --xdmf` rebuilds the same file, an unreadable snapshot is
# refused in one line, and pvbatch (tests/paraview_check.py) reads every time step, the
# particles, the contact lines with their image points and F_jkr as a cell array, the box.
#   bash tests/test_paraview.sh DUSTDEM_BINARY PARAVIEW_CHECK_PY SCRATCH_DIR
# Exit 77 (ctest SKIP_RETURN_CODE) when pvbatch, ParaView's Python modules or h5py are missing
# (Debian: apt-get install paraview python3-paraview python3-h5py).
set -euo pipefail
dustdem=$1 check=$2 scratch=$3
fail() { echo "test_paraview: FAIL: $*" >&2; exit 1; }
skip() { echo "test_paraview: SKIP: $*"; exit 77; }

command -v pvbatch > /dev/null || skip "pvbatch not installed (apt-get install paraview python3-paraview)"
rm -rf "$scratch" && mkdir -p "$scratch" && cd "$scratch"
# Reading needs no display; only rendering does (tools/render_network.py runs under xvfb-run).
echo 'import h5py, numpy; from paraview import simple' > probe.py
pvbatch probe.py > probe.log 2>&1 || skip "pvbatch cannot import paraview.simple, h5py and numpy: $(grep -m1 Error probe.log || tail -1 probe.log)"

"$dustdem" --log-level warn aggregate --n 256 --seed 3 -o agg.h5
"$dustdem" --log-level warn compress agg.h5 -o run --cv 1e-4 --kn 0.1 --phi-stop 0.1 --snapshot-phi 0.02,0.04,0.1 --threads 1
n_snap=$(ls run/snapshots/phi_*.h5 | wc -l)
[ "$n_snap" -eq 3 ] || fail "expected 3 snapshots, found $n_snap"
[ -s run/run.xdmf ] || fail "compress wrote no run/run.xdmf"
for s in 0.020 0.040 0.100; do [ -s "run/snapshots/network/phi_$s.network.h5" ] || fail "no network file for phi_$s"; done
[ -s run/snapshots/phi_0.100.xdmf ] || fail "the per-snapshot .xdmf files are no longer written"

# export --xdmf rebuilds exactly what the compression wrote.
cp run/run.xdmf hook.xdmf
rm -rf run/run.xdmf run/snapshots/network
"$dustdem" --log-level warn export run --xdmf
cmp -s hook.xdmf run/run.xdmf || fail "export --xdmf differs from the run.xdmf written during the compression"

# An unreadable snapshot: one line naming it, exit 1, run.xdmf left as it was.
cp -r run bad
printf 'truncated' > bad/snapshots/phi_0.200.h5
set +e
"$dustdem" export bad --xdmf > bad.log 2>&1
rc=$?
set -e
[ $rc -ne 0 ] || fail "export --xdmf accepted an unreadable snapshot"
[ "$(wc -l < bad.log)" -eq 1 ] || fail "expected one line, got: $(cat bad.log)"
grep -q "phi_0.200.h5" bad.log || fail "the message does not name the file: $(cat bad.log)"
cmp -s run/run.xdmf bad/run.xdmf || fail "a failed export changed run.xdmf"

pvbatch "$check" run > check.log 2>&1 || { cat check.log; fail "paraview_check.py failed"; }
grep "^paraview_check" check.log
echo "test_paraview: run.xdmf read by ParaView and checked"
