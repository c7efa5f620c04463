#!/usr/bin/env bash
# tools/ensemble.sh end to end on real tiny runs (issue 13, item 4): 2 seeds × 1 setting of a
# 2^6 aggregate.
#   1. stopped by --max-steps: both runs "stopped", with a checkpoint, analysed, and pooled;
#   2. the same command without --max-steps: both resumed and finished, and the result is the
#      same, bit for bit, as that of an ensemble run in one go;
#   3. the same command again: both kept, their files untouched (a kept run without its analysis
#      is analysed again); a setting dustdem refuses gives FAILED lines and exit 1; other options
#      into the same setting folder are refused;
#   4. a longer ensemble sent SIGTERM while it runs: exit 143, both runs checkpointed, carried to
#      --keep and not running; the same command again resumes and finishes both;
#   5. --order seeds --keep KEEP with two settings: the runs seed by seed, each finished run's
#      record in KEEP; OUT deleted, the same command restores every run from KEEP and pools the
#      same numbers from the kept aggregates; an aggregate, a kept setting or a local unfinished
#      run that disagree with KEEP are refused;
#   6. --keep with runs stopped before phi_stop: each carried to KEEP/<setting>/seed_<S>.carry/ and
#      its carry updated as it goes on; a local copy older than the carry is refused; with OUT
#      deleted the carry is restored and resumed to the end, the same bit for bit as the run in
#      one go, and the carry is gone;
#   7. the script's own file overwritten in place while it runs (an edit, a copy over it): the
#      ensemble goes on and ends as it would have.
#   bash tests/test_ensemble.sh DUSTDEM_BINARY ENSEMBLE_SH SCRATCH_DIR
set -euo pipefail
dustdem=$1 ensemble=$2 scratch=$3
rm -rf "$scratch" && mkdir -p "$scratch" && cd "$scratch"
export DUSTDEM_BUILD_DIR
DUSTDEM_BUILD_DIR=$(dirname "$dustdem")
failures=0
fail() { echo "test_ensemble: FAIL: $*" >&2; failures=$((failures + 1)); }
# ens OUT LOG [MORE OPTIONS]: the ensemble of this test, its output in LOG; returns its exit status.
ens() {
  local out=$1 log=$2
  shift 2
  bash "$ensemble" -o "$out" --n 64 --seeds "1 2" --setting "base:--cv 1e-4 --kn 0.1 --average-window 20" \
    --phi-stop 0.03 --jobs 2 --threads 1 "$@" > "$log" 2>&1
}
expect() {  # expect LOG PATTERN WHAT
  grep -qE -- "$2" "$1" || fail "$3: no /$2/ in $1: $(cat "$1")"
}

# 1. Stopped at the step limit (a run to 0.03 is about 11 000 steps).
ens ens run1.log --max-steps 3000 || fail "run 1 exited $?: $(tail -3 run1.log)"
expect run1.log "^stopped +ens/base/seed_1 \(started; stopped at the step limit 3000, phi = 0\.[0-9]+; analysed\)$" "run 1, seed 1"
expect run1.log "^stopped +ens/base/seed_2 \(started" "run 1, seed 2"
expect run1.log "2 of 2 run\(s\) in [0-9]+ s: 0 finished \(0 kept, 0 now\), 0 resumed, 2 stopped before phi_stop, 0 failed" "run 1 summary"
for s in 1 2; do
  ls ens/base/seed_$s/checkpoints/ckpt_*.h5 > /dev/null 2>&1 || fail "run 1: seed $s has no checkpoint"
  [ -s ens/base/seed_$s/analysis/series.csv ] || fail "run 1: seed $s not analysed"
done
[ -s ens/pooled/base_pooled.csv ] || fail "run 1: not pooled"
[ -z "$(find . -name '*.carry')" ] || fail "run 1: a carry was made without --keep: $(find . -name '*.carry')"

# 2. Resumed to the end; the same as the ensemble run in one go.
ens ens run2.log || fail "run 2 exited $?: $(tail -3 run2.log)"
expect run2.log "^done +ens/base/seed_1 \(resumed, reached phi_stop = 0.03, analysed\)" "run 2, seed 1"
expect run2.log "^done +ens/base/seed_2 \(resumed" "run 2, seed 2"
expect run2.log "2 finished \(0 kept, 2 now\), 2 resumed, 0 stopped before phi_stop, 0 failed" "run 2 summary"
expect run2.log "ensemble_pool.py: base: 2 seeds" "run 2 pooling"
ens whole whole.log || fail "the run in one go exited $?: $(tail -3 whole.log)"
for s in 1 2; do
  cmp -s ens/base/seed_$s/timeseries.csv whole/base/seed_$s/timeseries.csv ||
    fail "seed $s: the resumed timeseries.csv differs from the one of a run in one go"
done
cmp -s ens/pooled/base_pooled.csv whole/pooled/base_pooled.csv || fail "the pooled CSV of the resumed ensemble differs from the one in one go"

# 3. Kept: nothing of the runs is rewritten.
sleep 1; touch marker
ens ens run3.log || fail "run 3 exited $?: $(tail -3 run3.log)"
expect run3.log "^kept +ens/base/seed_1 " "run 3, seed 1"
expect run3.log "^kept +ens/base/seed_2 " "run 3, seed 2"
expect run3.log "2 finished \(2 kept, 0 now\), 0 resumed, 0 stopped before phi_stop, 0 failed" "run 3 summary"
changed=$(find ens/base/seed_1 ens/base/seed_2 -type f -newer marker | wc -l)
[ "$changed" -eq 0 ] || fail "run 3 rewrote $changed file(s) of kept runs: $(find ens/base -type f -newer marker)"

# A kept run whose analysis is gone (a signal during it) is analysed again.
rm -r ens/base/seed_1/analysis
ens ens run3b.log || fail "run 3b exited $?: $(tail -3 run3b.log)"
expect run3b.log "^kept +ens/base/seed_1 " "run 3b, seed 1"
[ -s ens/base/seed_1/analysis/series.csv ] || fail "run 3b: the kept run was not analysed again"

# A setting dustdem refuses: every run FAILED with dustdem's line, the summary counts them, exit 1.
rc=0
bash "$ensemble" -o bad --n 64 --seeds "1 2" --setting "neg:--cv 1e-4 --kn -1" --phi-stop 0.03 > bad.log 2>&1 || rc=$?
[ $rc -eq 1 ] || fail "a refused setting: exit $rc, not 1: $(cat bad.log)"
expect bad.log "^FAILED +bad/neg/seed_1 \(started, exit [0-9]+\): .*kn" "a refused setting, seed 1"
expect bad.log "2 of 2 run\(s\) in [0-9]+ s: 0 finished .* 2 failed" "a refused setting, summary"

# Another setting's options into the same folder are refused, not mixed in.
rc=0
bash "$ensemble" -o ens --n 64 --seeds "1 2" --setting "base:--cv 2e-4 --kn 0.1" --phi-stop 0.03 > mixed.log 2>&1 || rc=$?
[ $rc -eq 2 ] && grep -q "ens/base was made with" mixed.log || fail "other options into ens/base: exit $rc: $(cat mixed.log)"

# 4. SIGTERM while running (C_v 3e-6: about 380 000 steps a run, a few seconds even on a fast idle
#    core; at C_v 1e-5 a run took 1 s on the Intel VM and finished before the signal).
bash "$ensemble" -o sig --n 64 --seeds "1 2" --setting "slow:--cv 3e-6 --kn 0.1 --average-window 200" \
  --phi-stop 0.03 --jobs 2 --threads 1 --keep sigkept > sig1.log 2>&1 &
pid=$!
# Wait until both runs are logging (dustdem has its signal handlers by then).
for _ in $(seq 100); do
  [ -s sig/slow/seed_1/run.log ] && [ -s sig/slow/seed_2/run.log ] && break
  sleep 0.2
done
sleep 0.2
kill -TERM $pid
rc=0; wait $pid || rc=$?
[ $rc -eq 143 ] || fail "the signalled ensemble exited $rc, not 143: $(cat sig1.log)"
expect sig1.log "^stopped +sig/slow/seed_1 \(started; signal, checkpoint written, carried\)" "signal, seed 1"
[ -f sigkept/slow/seed_1.carry/.carried ] && [ -f sigkept/slow/seed_2.carry/.carried ] || fail "signal: the stopped runs were not carried to sigkept/"
expect sig1.log "^stopped +sig/slow/seed_2 \(started; signal" "signal, seed 2"
expect sig1.log "stopped by a signal; run the same command again" "signal message"
expect sig1.log "2 of 2 run\(s\) in [0-9]+ s: 0 finished \(0 kept, 0 now\), 0 resumed, 2 stopped before phi_stop, 0 failed" "signal summary"
for s in 1 2; do
  ls sig/slow/seed_$s/checkpoints/ckpt_*.h5 > /dev/null 2>&1 || fail "signal: seed $s has no checkpoint"
  ! grep -q "reached phi_stop" sig/slow/seed_$s/run.log || fail "signal: seed $s finished before the signal (make it longer)"
  "$dustdem" status sig/slow/seed_$s > status_$s.log 2>&1 || true
  grep -q "^sig/slow/seed_$s: stopped" status_$s.log || fail "signal: seed $s not stopped: $(cat status_$s.log)"
done
bash "$ensemble" -o sig --n 64 --seeds "1 2" --setting "slow:--cv 3e-6 --kn 0.1 --average-window 200" \
  --phi-stop 0.03 --jobs 2 --threads 1 --keep sigkept > sig2.log 2>&1 || fail "the ensemble after the signal exited $?: $(tail -3 sig2.log)"
expect sig2.log "2 finished \(0 kept, 2 now\), 2 resumed, 0 stopped before phi_stop, 0 failed" "after the signal"
[ ! -e sigkept/slow/seed_1.carry ] && [ ! -e sigkept/slow/seed_2.carry ] && [ -f sigkept/slow/seed_1/run.log ] ||
  fail "after the signal: the carries are still there, or no finished record in sigkept/"

# 5. Seed by seed, kept in a folder that outlives the output.
pair() {  # pair OUT LOG [MORE OPTIONS]
  local o=$1 log=$2
  shift 2
  bash "$ensemble" -o "$o" --n 64 --seeds "1 2" --setting "base:--cv 1e-4 --kn 0.1 --average-window 20" \
    --setting "soft:--cv 1e-4 --kn 0.01 --average-window 20" --phi-stop 0.03 --jobs 1 --threads 1 \
    --order seeds --keep kept "$@" > "$log" 2>&1
}
pair pair pair1.log || fail "the kept ensemble exited $?: $(tail -3 pair1.log)"
order=$(sed -nE 's/^done +pair\/([a-z]*)\/seed_([0-9]) .*/\1 \2/p' pair1.log | tr '\n' ',')
[ "$order" = "base 1,soft 1,base 2,soft 2," ] || fail "--order seeds ran '$order', not base 1, soft 1, base 2, soft 2: $(cat pair1.log)"
for r in base/seed_1 soft/seed_1 base/seed_2 soft/seed_2; do
  for f in config.json run.log analysis/series.csv analysis/snapshot_stats.csv; do
    cmp -s "pair/$r/$f" "kept/$r/$f" || fail "--keep: kept/$r/$f is not the run's $f"
  done
  [ ! -e "kept/$r/checkpoints" ] || fail "--keep: kept/$r holds checkpoints (only the record is kept)"
done
[ -f kept/base/setting.txt ] && cmp -s kept/agg_ice_64_seed1.h5 pair/agg_ice_64_seed1.h5 && cmp -s kept/agg_ice_64_seed2.h5 pair/agg_ice_64_seed2.h5 ||
  fail "--keep: no setting.txt or not the aggregates in kept/: $(ls kept)"
cp -r pair/pooled pooled_before
rm -rf pair
# The aggregate is taken from KEEP, not made again: a marked kept file (seed 2's in seed 1's
# place) must arrive in OUT as it is. (The real one goes back before the runs are compared.)
cp kept/agg_ice_64_seed1.h5 agg1_saved && cp kept/agg_ice_64_seed2.h5 kept/agg_ice_64_seed1.h5
bash "$ensemble" -o pair --n 64 --seeds "1" --setting "base:--cv 1e-4 --kn 0.1 --average-window 20" \
  --phi-stop 0.03 --jobs 1 --threads 1 --order seeds --keep kept > pair_agg.log 2>&1 || true
cmp -s pair/agg_ice_64_seed1.h5 kept/agg_ice_64_seed2.h5 || fail "the aggregate in OUT was made again, not taken from kept/"
mv agg1_saved kept/agg_ice_64_seed1.h5
rm -rf pair
pair pair pair2.log || fail "the ensemble restored from kept/ exited $?: $(tail -3 pair2.log)"
[ "$(grep -c "^kept .*(restored from kept/" pair2.log)" -eq 4 ] || fail "not all 4 runs restored from kept/: $(cat pair2.log)"
expect pair2.log "4 finished \(4 kept, 0 now\)" "restored summary"
for f in base_pooled.csv soft_pooled.csv base_snapshots_pooled.csv; do
  cmp -s "pair/pooled/$f" "pooled_before/$f" || fail "the pooled $f of the restored ensemble differs from the one before"
done
# A local run that is unfinished while its kept record is finished: refused, not overwritten.
mv pair/soft/seed_2 soft2_done && mkdir -p pair/soft/seed_2/checkpoints
rc=0; pair pair pair3.log || rc=$?
[ $rc -eq 1 ] || fail "a local unfinished run beside a finished kept one: exit $rc, not 1"
expect pair3.log "^FAILED +pair/soft/seed_2 \(kept in kept/soft/seed_2 as finished, but here unfinished" "unfinished local run"
rm -rf pair/soft/seed_2 && mv soft2_done pair/soft/seed_2
cmp -s pair/agg_ice_64_seed1.h5 kept/agg_ice_64_seed1.h5 || fail "the restored ensemble did not take the kept aggregate of seed 1"
# An aggregate that is not the one the kept runs were made from.
cp pair/agg_ice_64_seed2.h5 agg2_saved && cp pair/agg_ice_64_seed1.h5 pair/agg_ice_64_seed2.h5
rc=0; pair pair pair4.log || rc=$?
[ $rc -eq 1 ] || fail "an aggregate differing from the kept one: exit $rc, not 1"
expect pair4.log "pair/agg_ice_64_seed2.h5 is not the aggregate the kept runs of seed 2 were made from \(kept/agg_ice_64_seed2.h5\)" "kept aggregate"
mv agg2_saved pair/agg_ice_64_seed2.h5
# A kept setting made with other options.
rc=0
bash "$ensemble" -o other --n 64 --seeds "1" --setting "base:--cv 2e-4 --kn 0.1" --phi-stop 0.03 --keep kept > other.log 2>&1 || rc=$?
[ $rc -eq 2 ] && grep -q "kept/base was made with" other.log || fail "other options into kept/base: exit $rc: $(cat other.log)"
[ ! -e other/base/setting.txt ] || fail "other options into kept/base: a stamp was written into other/ before the refusal"
for k in same/. same/kept; do
  rc=0
  bash "$ensemble" -o same --n 64 --seeds "1" --setting "base:--cv 1e-4" --keep "$k" > same.log 2>&1 || rc=$?
  [ $rc -eq 2 ] && grep -q "lies inside -o same" same.log || fail "--keep $k inside -o same: exit $rc: $(cat same.log)"
done
rc=0
bash "$ensemble" -o kept/runs --n 64 --seeds "1" --setting "base:--cv 1e-4" --keep kept > same.log 2>&1 || rc=$?
[ $rc -eq 2 ] && grep -q "lies inside --keep kept" same.log || fail "-o inside --keep: exit $rc: $(cat same.log)"
rc=0
bash "$ensemble" -o same --n 64 --seeds "1" --setting "base:--cv 1e-4" --order random > same.log 2>&1 || rc=$?
[ $rc -eq 2 ] && grep -q "\-\-order must be 'settings' or 'seeds', got 'random'" same.log || fail "--order random: exit $rc: $(cat same.log)"

# 6. Unfinished runs carried in KEEP, and resumed from there on "another machine".
carry() {  # carry OUT LOG [MORE OPTIONS]
  local o=$1 log=$2
  shift 2
  bash "$ensemble" -o "$o" --n 64 --seeds "1 2" --setting "base:--cv 1e-4 --kn 0.1 --average-window 20" \
    --phi-stop 0.03 --jobs 2 --threads 1 --keep ckept "$@" > "$log" 2>&1
}
carry c c1.log --max-steps 3000 || fail "the carried ensemble, part 1, exited $?: $(tail -3 c1.log)"
expect c1.log "^stopped +c/base/seed_1 \(started; stopped at the step limit 3000, phi = 0\.[0-9]+; analysed; carried\)$" "carried at 3000"
[ -f ckept/base/seed_1.carry/.carried ] && [ "$(bash "$(dirname "$ensemble")/carry_run.sh" step ckept/base/seed_1.carry)" = 3000 ] ||
  fail "no carry at step 3000 in ckept/base/seed_1.carry: $(ls -a ckept/base/seed_1.carry 2>&1)"
cp -r c/base/seed_1 seed1_at_3000
carry c c2.log --max-steps 6000 || fail "the carried ensemble, part 2, exited $?: $(tail -3 c2.log)"
expect c2.log "^stopped +c/base/seed_1 \(resumed; stopped at the step limit 6000, .*; carried\)$" "carried at 6000"
[ "$(bash "$(dirname "$ensemble")/carry_run.sh" step ckept/base/seed_1.carry)" = 6000 ] || fail "the carry was not brought to step 6000"
# A local copy older than the carry (a stale machine): refused, left as it is.
rm -rf c/base/seed_1 && cp -r seed1_at_3000 c/base/seed_1
rc=0; carry c c3.log || rc=$?
[ $rc -eq 1 ] || fail "a local run older than its carry: exit $rc, not 1"
expect c3.log "^FAILED +c/base/seed_1 \(carried in ckept/base/seed_1.carry at step 6000, here at step 3000: move" "stale local run"
# Seed 2, not stale, went on from its own state to the end.
expect c3.log "^done +c/base/seed_2 \(resumed, reached phi_stop = 0.03, analysed\)" "seed 2 beside the stale seed 1"
cmp -s c/base/seed_2/timeseries.csv whole/base/seed_2/timeseries.csv || fail "seed 2, stopped twice and carried, differs from the run in one go"
[ ! -e ckept/base/seed_2.carry ] || fail "seed 2: the carry is still there after the run finished"
# Another machine: OUT is gone; the carry is restored, resumed to the end, and removed.
rm -rf c
carry c c4.log || fail "the ensemble restored from the carry exited $?: $(tail -3 c4.log)"
expect c4.log "^done +c/base/seed_1 \(resumed, reached phi_stop = 0.03, analysed\)" "resumed from the carry"
expect c4.log "^kept +c/base/seed_2 \(restored from ckept/base/seed_2\)" "seed 2 restored as finished"
cmp -s c/base/seed_1/timeseries.csv whole/base/seed_1/timeseries.csv ||
  fail "the run resumed from its carry differs from the run in one go (timeseries.csv)"
[ ! -e ckept/base/seed_1.carry ] || fail "the carry is still there after the run finished"
cmp -s c/base/seed_1/run.log ckept/base/seed_1/run.log || fail "the finished run's record is not in ckept/base/seed_1"

# 7. An edit of the script under a running ensemble changes nothing (bash has parsed all of it).
mkdir -p inplace/tools
for f in carry_run.sh ensemble_pool.py; do ln -s "$(cd "$(dirname "$ensemble")" && pwd)/$f" inplace/tools/$f; done
cp "$ensemble" inplace/tools/ensemble.sh
bash inplace/tools/ensemble.sh -o ip --n 64 --seeds "1 2" --setting "slow:--cv 3e-6 --kn 0.1 --average-window 200" \
  --phi-stop 0.03 --jobs 2 --threads 1 > ip.log 2>&1 &
pid=$!
for _ in $(seq 100); do
  [ -s ip/slow/seed_1/run.log ] && [ -s ip/slow/seed_2/run.log ] && break
  sleep 0.2
done
# The same file, truncated and rewritten (same inode, as `>` or an editor writing in place does).
for _ in $(seq 2000); do echo 'echo CORRUPTED; exit 99'; done > inplace/tools/ensemble.sh
rc=0; wait $pid || rc=$?
[ $rc -eq 0 ] || fail "the ensemble whose script was overwritten under it exited $rc: $(tail -3 ip.log)"
expect ip.log "2 of 2 run\(s\) in [0-9]+ s: 2 finished \(0 kept, 2 now\)" "overwritten script, summary"
! grep -q CORRUPTED ip.log || fail "the overwritten script's new text ran: $(grep -m1 CORRUPTED ip.log)"

[ $failures -eq 0 ] || { echo "test_ensemble: $failures check(s) failed" >&2; exit 1; }
echo "test_ensemble: stopped, resumed (identical to a run in one go), kept, refused, signalled and resumed, restored from --keep, carried unfinished and unmoved by an edit under it as expected"
