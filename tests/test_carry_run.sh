#!/usr/bin/env bash
# tools/carry_run.sh on real tiny runs (2^6 aggregate):
#   1. save of a stopped run carries config.json, run.log, the CSVs, the snapshots and only the
#      newest checkpoint (no lock file, no older checkpoint);
#   2. restore into a new folder, then dustdem resume there: the same CSVs and snapshot forces, bit
#      for bit, as the original resumed in place;
#   3. save while dustdem is still writing (CSVs longer than the checkpoint recorded): the carried
#      copy resumes and ends bit for bit like the original;
#   4. bad use: restore over an existing folder, save of a folder that is not a run, a run with no
#      checkpoint: exit 1 with one line, nothing changed.
#   bash tests/test_carry_run.sh DUSTDEM_BINARY CARRY_SH SCRATCH_DIR
set -euo pipefail
dustdem=$1 carry=$2 scratch=$3
rm -rf "$scratch" && mkdir -p "$scratch" && cd "$scratch"
failures=0
fail() { echo "test_carry_run: FAIL: $*" >&2; failures=$((failures + 1)); }
same() {  # same A B WHAT: the two files are identical
  cmp -s "$1" "$2" || fail "$3: $1 and $2 differ"
}
run_opts=(--cv 1e-4 --kn 0.1 --average-window 20 --snapshot-phi 0.015,0.03 --threads 1)

"$dustdem" aggregate --n 64 --seed 3 -o agg.h5 > /dev/null 2>&1

# 1. A run stopped at a step limit, with two checkpoints (one in the run, one as it stops).
"$dustdem" compress agg.h5 -o a "${run_opts[@]}" --phi-stop 0.03 --max-steps 6000 --checkpoint-minutes 1e-6 > a.out 2>&1 ||
  fail "compress exited $?: $(tail -2 a.out)"
n_ckpt=$(find a/checkpoints -name 'ckpt_*.h5' | wc -l)
[ "$n_ckpt" -ge 2 ] || fail "the original run has $n_ckpt checkpoint(s); the test needs at least 2"
newest=$(find a/checkpoints -name 'ckpt_*.h5' -printf '%f\n' | sort -t_ -k2 -n | tail -1)
bash "$carry" save a carried/a > save.out 2>&1 || fail "save exited $?: $(cat save.out)"
grep -q "checkpoint at step" save.out || fail "save printed no summary: $(cat save.out)"
[ "$(ls carried/a/checkpoints)" = "$newest" ] || fail "carried checkpoints: $(ls carried/a/checkpoints), not only $newest"
for f in config.json run.log timeseries.csv kinetic_pressure.csv; do
  [ -s "carried/a/$f" ] || fail "$f not carried"
done
[ -n "$(ls carried/a/snapshots/phi_*.h5 2>/dev/null)" ] || fail "no snapshot carried"
[ ! -e carried/a/.lock ] || fail "the lock file was carried"
[ ! -e carried/a.partial ] || fail "the partial folder was left behind"

# 2. Restored elsewhere and resumed: the same as the original resumed in place.
bash "$carry" restore carried/a b > restore.out 2>&1 || fail "restore exited $?: $(cat restore.out)"
"$dustdem" resume a --max-steps 0 > a2.out 2>&1 || fail "resume of a exited $?: $(tail -2 a2.out)"
"$dustdem" resume b --max-steps 0 > b2.out 2>&1 || fail "resume of b exited $?: $(tail -2 b2.out)"
grep -q "reached phi_stop" a/run.log || fail "a did not reach phi_stop: $(tail -2 a/run.log)"
same a/timeseries.csv b/timeseries.csv "resumed from the carried copy"
same a/kinetic_pressure.csv b/kinetic_pressure.csv "resumed from the carried copy"
"$dustdem" analyze a > /dev/null 2>&1 || fail "analyze a exited $?"
"$dustdem" analyze b > /dev/null 2>&1 || fail "analyze b exited $?"
same a/analysis/series.csv b/analysis/series.csv "analysis of the resumed carried copy"
same a/analysis/snapshot_stats.csv b/analysis/snapshot_stats.csv "snapshot forces of the resumed carried copy"

# 3. Saved while dustdem writes: a longer run (2^8, to phi = 0.1), held still (SIGSTOP) a moment
#    after its first checkpoint so that the copy surely comes before its end, then let go on.
"$dustdem" aggregate --n 256 --seed 3 -o agg256.h5 > /dev/null 2>&1
"$dustdem" compress agg256.h5 -o c "${run_opts[@]}" --phi-stop 0.1 --checkpoint-minutes 0.002 --progress-seconds 0.1 > c.out 2>&1 &
pid=$!
for _ in $(seq 400); do
  [ -n "$(ls c/checkpoints/ckpt_*.h5 2>/dev/null)" ] || ! kill -0 "$pid" 2> /dev/null && break
  sleep 0.05
done
sleep 0.3
kill -STOP "$pid" 2> /dev/null || true
bash "$carry" save c carried/c > save_c.out 2>&1 || fail "save while running exited $?: $(cat save_c.out)"
kill -CONT "$pid" 2> /dev/null || true
wait "$pid" || fail "the run saved while running exited $?: $(tail -2 c.out)"
carried_step=$(ls carried/c/checkpoints | sed 's/ckpt_\([0-9]*\).h5/\1/')
final_step=$(ls c/checkpoints | sed 's/ckpt_\([0-9]*\).h5/\1/' | sort -n | tail -1)
[ "$carried_step" -lt "$final_step" ] || fail "the copy was taken at the end (step $carried_step of $final_step): not a copy of a running run"
[ "$(wc -c < carried/c/timeseries.csv)" -gt 0 ] || fail "no timeseries carried from the running run"
bash "$carry" restore carried/c d > /dev/null 2>&1 || fail "restore of c exited $?"
"$dustdem" resume d --max-steps 0 > d2.out 2>&1 || fail "resume of d exited $?: $(tail -2 d2.out)"
same c/timeseries.csv d/timeseries.csv "resumed from a copy saved while running"
same c/kinetic_pressure.csv d/kinetic_pressure.csv "resumed from a copy saved while running"

# 4. Bad use: one line, exit 1, nothing changed.
before=$(find b -type f -exec md5sum {} + | sort)
if bash "$carry" restore carried/a b > bad1.out 2>&1; then fail "restore over an existing folder succeeded"; fi
grep -q "b exists" bad1.out || fail "restore over an existing folder: $(cat bad1.out)"
[ "$before" = "$(find b -type f -exec md5sum {} + | sort)" ] || fail "restore over an existing folder changed it"
mkdir -p notarun
if bash "$carry" save notarun carried/x > bad2.out 2>&1; then fail "save of a folder that is not a run succeeded"; fi
grep -q "config.json: missing" bad2.out || fail "save of a non-run: $(cat bad2.out)"
mkdir -p nockpt/checkpoints && cp a/config.json nockpt/
if bash "$carry" save nockpt carried/y > bad3.out 2>&1; then fail "save of a run without checkpoint succeeded"; fi
grep -q "no checkpoint to carry" bad3.out || fail "save without checkpoint: $(cat bad3.out)"
[ ! -e carried/x ] && [ ! -e carried/y ] || fail "a refused save left a folder behind"
if bash "$carry" copy a x > bad4.out 2>&1; then fail "an unknown mode succeeded"; fi

[ "$failures" -eq 0 ] && echo "test_carry_run: all checks passed"
exit $((failures > 0))
