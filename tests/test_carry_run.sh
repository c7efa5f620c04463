#!/usr/bin/env bash
# tools/carry_run.sh on real tiny runs:
#   1. save of a stopped run carries config.json, run.log, the CSVs, the snapshots (.h5, .xdmf) and
#      only the newest checkpoint (no lock, no older checkpoint), with the marker .carried;
#   2. restore into a new folder (with a trailing slash), then dustdem resume there: the same CSVs and
#      snapshot forces, bit for bit, as the original resumed in place; a second save replaces the carry;
#   3. save while dustdem writes, the run going on between every file copied (a cp that waits after
#      each copy): the carried copy resumes and ends bit for bit like the original;
#   4. bad use, each one line and exit 1 with nothing changed: restore over an existing folder, save
#      of a folder that is not a run or has no checkpoint, save with the arguments swapped, over a
#      folder that is not a carry, into the run itself or around it, and over a carry of a later step
#      (unless --force);
#   5. step: the newest checkpoint's step in numeric order (ckpt_9 before ckpt_10), empty for none;
#      later: whether a carry's newest step is later than a run's.
#   bash tests/test_carry_run.sh DUSTDEM_BINARY CARRY_SH SCRATCH_DIR
set -euo pipefail
dustdem=$(realpath "$1") carry=$(realpath "$2") scratch=$3
rm -rf "$scratch" && mkdir -p "$scratch" && cd "$scratch"
failures=0
pid=""
trap '[ -n "$pid" ] && kill -CONT "$pid" 2> /dev/null && kill "$pid" 2> /dev/null; true' EXIT
fail() { echo "test_carry_run: FAIL: $*" >&2; failures=$((failures + 1)); }
same() {  # same A B WHAT: the two files are identical
  cmp -s "$1" "$2" || fail "$3: $1 and $2 differ"
}
refused() {  # refused WHAT PATTERN COMMAND...: exit 1 and a line matching PATTERN
  local what=$1 pattern=$2 rc=0
  shift 2
  "$@" > refused.out 2>&1 || rc=$?
  [ "$rc" -eq 1 ] || fail "$what: exit $rc, not 1: $(cat refused.out)"
  grep -qE -- "$pattern" refused.out || fail "$what: no /$pattern/ in: $(cat refused.out)"
}
tree_sum() { find "$1" -type f -exec md5sum {} + | sort; }
run_opts=(--cv 1e-4 --kn 0.1 --average-window 20 --snapshot-phi 0.015,0.03 --threads 1)

"$dustdem" aggregate --n 64 --seed 3 -o agg.h5 > /dev/null 2>&1

# 1. A run stopped at a step limit: two checkpoints (the snapshot at 0.015, the stop).
"$dustdem" compress agg.h5 -o a "${run_opts[@]}" --phi-stop 0.03 --max-steps 6000 > a.out 2>&1 ||
  fail "compress exited $?: $(tail -2 a.out)"
n_ckpt=$(find a/checkpoints -name 'ckpt_*.h5' | wc -l)
[ "$n_ckpt" -ge 2 ] || fail "the original run has $n_ckpt checkpoint(s); the test needs at least 2"
bash "$carry" save a carried/a > save.out 2>&1 || fail "save exited $?: $(cat save.out)"
grep -q "checkpoint at step 6000" save.out || fail "save printed no summary: $(cat save.out)"
[ "$(ls carried/a/checkpoints)" = "ckpt_6000.h5" ] || fail "carried checkpoints: $(ls carried/a/checkpoints), not only ckpt_6000.h5"
for f in config.json run.log timeseries.csv kinetic_pressure.csv .carried snapshots/phi_0.015.h5 snapshots/phi_0.015.xdmf; do
  [ -s "carried/a/$f" ] || fail "$f not carried"
done
[ ! -e carried/a/.lock ] || fail "the lock file was carried"
[ -z "$(find carried -maxdepth 1 -name '.carry*')" ] || fail "a temporary folder was left behind: $(ls -a carried)"

# 2. Restored elsewhere and resumed: the same as the original resumed in place.
bash "$carry" restore carried/a/ b/ > restore.out 2>&1 || fail "restore exited $?: $(cat restore.out)"
[ ! -e b/.carried ] || fail "the restored run kept the marker .carried"
"$dustdem" resume a --max-steps 0 > a2.out 2>&1 || fail "resume of a exited $?: $(tail -2 a2.out)"
"$dustdem" resume b --max-steps 0 > b2.out 2>&1 || fail "resume of b exited $?: $(tail -2 b2.out)"
grep -q "reached phi_stop" a/run.log || fail "a did not reach phi_stop: $(tail -2 a/run.log)"
same a/timeseries.csv b/timeseries.csv "resumed from the carried copy"
same a/kinetic_pressure.csv b/kinetic_pressure.csv "resumed from the carried copy"
"$dustdem" analyze a > /dev/null 2>&1 || fail "analyze a exited $?"
"$dustdem" analyze b > /dev/null 2>&1 || fail "analyze b exited $?"
same a/analysis/series.csv b/analysis/series.csv "analysis of the resumed carried copy"
same a/analysis/snapshot_stats.csv b/analysis/snapshot_stats.csv "snapshot forces of the resumed carried copy"
final=$(ls a/checkpoints | sed 's/ckpt_\([0-9]*\).h5/\1/' | sort -n | tail -1)
bash "$carry" save a/ carried/a/ > save2.out 2>&1 || fail "a second save exited $?: $(cat save2.out)"
[ "$(ls carried/a/checkpoints)" = "ckpt_$final.h5" ] || fail "the second save holds $(ls carried/a/checkpoints), not ckpt_$final.h5"
[ -z "$(find carried -maxdepth 1 -name '.carry*')" ] || fail "the second save left a temporary folder: $(ls -a carried)"

# 3. Saved while dustdem writes: a cp that lets the run go on for 0.2 s after each file, so the CSVs
#    are copied well after the checkpoint was chosen (a save that copied them first would carry CSVs
#    shorter than the checkpoint records, and the resume would refuse them).
mkdir -p shim
printf '#!/bin/bash\n/bin/cp "$@"\nrc=$?\nsleep 0.2\nexit $rc\n' > shim/cp && chmod +x shim/cp
"$dustdem" aggregate --n 1024 --seed 3 -o agg1024.h5 > /dev/null 2>&1
"$dustdem" compress agg1024.h5 -o c "${run_opts[@]}" --phi-stop 0.3 --checkpoint-minutes 0.002 --progress-seconds 0.1 > c.out 2>&1 &
pid=$!
for _ in $(seq 400); do
  [ -n "$(ls c/checkpoints/ckpt_*.h5 2>/dev/null)" ] || ! kill -0 "$pid" 2> /dev/null && break
  sleep 0.05
done
PATH="$PWD/shim:$PATH" bash "$carry" save c carried/c > save_c.out 2>&1 || fail "save while running exited $?: $(cat save_c.out)"
kill -TERM "$pid" 2> /dev/null || fail "the run finished before the save did: too short for this machine"
wait "$pid" || fail "the run saved while running exited $?: $(tail -2 c.out)"
pid=""
carried_step=$(ls carried/c/checkpoints | sed 's/ckpt_\([0-9]*\).h5/\1/')
stop_step=$(ls c/checkpoints | sed 's/ckpt_\([0-9]*\).h5/\1/' | sort -n | tail -1)
[ "$carried_step" -lt "$stop_step" ] || fail "the run did not go on during the save (step $carried_step of $stop_step)"
bash "$carry" restore carried/c d > /dev/null 2>&1 || fail "restore of c exited $?"
"$dustdem" resume c --max-steps 0 > c2.out 2>&1 || fail "resume of c exited $?: $(tail -2 c2.out)"
"$dustdem" resume d --max-steps 0 > d2.out 2>&1 || fail "resume of d exited $?: $(tail -2 d2.out)"
same c/timeseries.csv d/timeseries.csv "resumed from a copy saved while running"
same c/kinetic_pressure.csv d/kinetic_pressure.csv "resumed from a copy saved while running"

# 4. Bad use: one line, exit 1, nothing changed.
before_b=$(tree_sum b) before_a=$(tree_sum carried/a)
refused "restore over an existing folder" "b exists" bash "$carry" restore carried/a b
[ "$before_b" = "$(tree_sum b)" ] || fail "restore over an existing folder changed it"
mkdir -p notarun empty
refused "save of a folder that is not a run" "config.json: missing" bash "$carry" save notarun carried/x
refused "restore of a folder that is not a carry" "not a carried copy" bash "$carry" restore notarun x
mkdir -p nockpt && cp a/config.json nockpt/
refused "save of a run without checkpoints" "no checkpoint to carry" bash "$carry" save nockpt carried/y
refused "save with the arguments swapped" "is a carried copy" bash "$carry" save carried/a b
refused "save over a folder that is not a carry" "not a carried copy" bash "$carry" save a empty
refused "save into the run" "inside" bash "$carry" save a a/carry
refused "save onto the run itself" "inside" bash "$carry" save a a/
refused "save around the run" "inside" bash "$carry" save carried/../a carried/..
# a's state one checkpoint back: the older of the two a keeps
mkdir -p old && cp -r a/. old/ && rm -f "old/checkpoints/ckpt_$final.h5"
[ -n "$(ls old/checkpoints)" ] || fail "a kept no second checkpoint"
refused "save of an older state over a later carry" "later checkpoint" bash "$carry" save old carried/a
[ "$before_a" = "$(tree_sum carried/a)" ] || fail "a refused save changed the carry"
[ ! -e carried/x ] && [ ! -e carried/y ] && [ -z "$(ls -A empty)" ] || fail "a refused save left something behind"
[ -z "$(find . -maxdepth 2 -name '.carry*' -o -maxdepth 2 -name '.restore*')" ] || fail "a refused call left a temporary folder"
bash "$carry" save --force old carried/a > /dev/null 2>&1 || fail "save --force of an older state exited $?"
rc=0; bash "$carry" copy a x > usage.out 2>&1 || rc=$?
[ "$rc" -eq 2 ] && grep -q usage usage.out || fail "an unknown mode: exit $rc: $(cat usage.out)"

# 5. step
mkdir -p steps/checkpoints && touch steps/checkpoints/ckpt_9.h5 steps/checkpoints/ckpt_10.h5 steps/checkpoints/ckpt_x.h5
[ "$(bash "$carry" step steps/)" = 10 ] || fail "step: $(bash "$carry" step steps) for ckpt_9 and ckpt_10"
[ "$(bash "$carry" step a)" = "$final" ] || fail "step of a: $(bash "$carry" step a), not $final"
[ -z "$(bash "$carry" step notarun)" ] && [ -z "$(bash "$carry" step nowhere)" ] || fail "step of a folder without checkpoints is not empty"
# later: the carry's newest step against the run's, numerically; none counts as 0.
mkdir -p older/checkpoints && touch older/checkpoints/ckpt_9.h5
out=$(bash "$carry" later steps older) && [ "$out" = "at step 10, here at step 9" ] || fail "later 10 vs 9: '$out'"
rc=0; bash "$carry" later older steps > /dev/null || rc=$?
[ "$rc" -eq 1 ] || fail "later 9 vs 10: exit $rc, not 1"
rc=0; bash "$carry" later steps steps > /dev/null || rc=$?
[ "$rc" -eq 1 ] || fail "later 10 vs 10: exit $rc, not 1"
out=$(bash "$carry" later steps nowhere) && [ "$out" = "at step 10, here at step none" ] || fail "later 10 vs none: '$out'"
rc=0; bash "$carry" later nowhere steps > /dev/null || rc=$?
[ "$rc" -eq 1 ] || fail "later none vs 10: exit $rc, not 1"
for bad in "step" "step a b" "step ''" "later a" "later a b c" "later '' a"; do
  rc=0; eval bash '"$carry"' $bad > usage.out 2>&1 || rc=$?
  [ "$rc" -eq 2 ] || fail "'$bad': exit $rc, not 2"
done

[ "$failures" -eq 0 ] && echo "test_carry_run: all checks passed"
exit $((failures > 0))
