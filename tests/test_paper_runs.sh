#!/usr/bin/env bash
# tools/paper_runs.sh end to end on a tiny stand-in (N = 64 to phi = 0.03, in a scratch folder):
#   1. run: starts, finishes, carries the state and its binary, analyses, draws, copies the figures
#      and CSVs (pressure.csv among them) into the docs folder;
#   2. on a "fresh machine" (the runs folder deleted): run restores the carried run and binary, sees
#      it finished and does not resume it again (no new stint in run.log);
#   3. a local run older than the carried one is refused, not resumed; list shows every run;
#      an unknown run or option is exit 2;
#   4. figures: refused (exit 1) while no run has finished, and for a local run older than its
#      carry; on a machine with only the carry, restores the finished run, analyses it and draws
#      the paper's figures from it into docs/figures;
#   5. several runs in one command: a finished one is left as it is and the next one is started
#      and finished; a run stopped by SIGTERM ends the list (the runs after it are not started);
#      so does a SIGTERM to the script itself, though the run under way then goes on to its end;
#   6. each run keeps the binary it started with: a run started later takes the binary of its day
#      while a finished one keeps its own (restored from the carry), a run whose binary is lost is
#      refused, not resumed or drawn with another, and a run restored from the carry does not take
#      a different local binary.
#   bash tests/test_paper_runs.sh DUSTDEM_BINARY PAPER_RUNS_SH SCRATCH_DIR
set -euo pipefail
dustdem=$(realpath "$1") tool=$(realpath "$2") scratch=$3
rm -rf "$scratch" && mkdir -p "$scratch"
export PAPER_RUNS_TEST_DIR PAPER_RUNS_TEST_BINARY=$dustdem
PAPER_RUNS_TEST_DIR=$(realpath "$scratch")
failures=0
fail() { echo "test_paper_runs: FAIL: $*" >&2; failures=$((failures + 1)); }
cd "$scratch"

# 4a. No run finished yet: no figures.
rc=0; bash "$tool" figures > fig0.out 2>&1 || rc=$?
[ "$rc" -eq 1 ] && grep -q "no run has reached phi_stop" fig0.out || fail "figures before any finished run: exit $rc: $(tail -2 fig0.out)"

# 1. The whole run.
bash "$tool" run glass --threads 1 > run1.out 2>&1 || fail "run 1 exited $?: $(tail -3 run1.out)"
grep -q "glass finished" run1.out || fail "run 1 did not finish: $(tail -3 run1.out)"
for f in docs/glass/pressure.csv docs/glass/pressure.png docs/glass/fig4_g.png docs/glass/analysis/series.csv docs/glass/timeseries.csv \
         docs/carry/glass/.carried docs/carry/glass/config.json docs/carry/bin/glass/dustdem docs/carry/bin/glass/COMMIT; do
  [ -s "$f" ] || fail "run 1: $f missing"
done
grep -q '"cv": 2.9999999999999999e-07' runs/glass/config.json || fail "run 1: glass is not at C_v = 3e-7: $(grep cv runs/glass/config.json)"
stints=$(grep -c "machine:" runs/glass/run.log)

# 4b. The paper's figures from the finished run, on a machine with only the carry.
rm -rf runs
bash "$tool" figures > fig1.out 2>&1 || fail "figures exited $?: $(tail -3 fig1.out)"
[ -s runs/glass/analysis/series.csv ] || fail "figures did not restore and analyse the carried glass"
for f in docs/figures/fig4_g.png docs/figures/fig4_g.csv docs/figures/pressure.csv; do [ -s "$f" ] || fail "figures: $f missing"; done
head -1 docs/figures/fig4_g.csv | grep -q glass || fail "figures: fig4_g.csv is not of glass: $(head -1 docs/figures/fig4_g.csv)"

# 2. A fresh machine: only docs/ is left.
rm -rf runs
bash "$tool" run glass --threads 1 > run2.out 2>&1 || fail "run 2 exited $?: $(tail -3 run2.out)"
grep -q "carry_run.sh: .* -> glass" run2.out || fail "run 2 did not restore: $(head -3 run2.out)"
cmp -s docs/carry/bin/glass/dustdem runs/bin/glass/dustdem || fail "run 2 did not take the carried binary"
[ "$(grep -c "machine:" runs/glass/run.log)" -eq "$stints" ] || fail "run 2 resumed a finished run again"

# 3. A stale local copy (an older checkpoint, or none); list; bad use.
rm -rf runs/glass && cp -r docs/carry/glass runs/glass && rm runs/glass/.carried
older=$(ls runs/glass/checkpoints)
"$dustdem" aggregate --n 64 --seed 1 --material glass -o agg.h5 > /dev/null 2>&1
"$dustdem" compress agg.h5 -o stale --material glass --cv 3e-7 --kn 0.1 --phi-stop 0.03 --max-steps 100 --threads 1 > /dev/null 2>&1
rm -rf runs/glass && mv stale runs/glass
rc=0; bash "$tool" run glass --threads 1 > run3.out 2>&1 || rc=$?
[ "$rc" -eq 1 ] && grep -q "later than" run3.out || fail "a stale local run: exit $rc: $(tail -2 run3.out)"
[ "$(ls runs/glass/checkpoints)" = "ckpt_100.h5" ] || fail "the stale local run was changed: $(ls runs/glass/checkpoints) (carried: $older)"
rc=0; bash "$tool" figures > fig2.out 2>&1 || rc=$?
[ "$rc" -eq 1 ] && grep -q "later than" fig2.out || fail "figures with a stale local run: exit $rc: $(tail -2 fig2.out)"
# ... also one with no checkpoint at all (an empty checkpoints/, or none)
mv runs/glass/checkpoints/ckpt_100.h5 .
for shape in empty none; do
  [ $shape = none ] && rmdir runs/glass/checkpoints
  rc=0; bash "$tool" run glass --threads 1 > run4.out 2>&1 || rc=$?
  [ "$rc" -eq 1 ] && grep -q "later than .*step none" run4.out || fail "a local run with $shape checkpoints/: exit $rc: $(tail -2 run4.out)"
done
mkdir -p runs/glass/checkpoints && mv ckpt_100.h5 runs/glass/checkpoints/
bash "$tool" list > list.out 2>&1 || fail "list exited $?: $(cat list.out)"
[ "$(grep -c "C_v" list.out)" -eq 4 ] || fail "list: $(cat list.out)"
grep -q "^ice-fiducial .*not started" list.out || fail "list, ice-fiducial: $(cat list.out)"
for bad in "run" "run glass nope" "run glass glass" "run glass --threads x" "run glass --threads 0" "run nope" "run glass --threads" "run glass --bad" "save nope" "figures glass" "frobnicate"; do
  rc=0; bash "$tool" $bad > bad.out 2>&1 || rc=$?
  [ "$rc" -eq 2 ] || fail "'$bad': exit $rc, not 2: $(cat bad.out)"
done
for bad in run save; do  # an empty name matches no run (nor the blank lines of the table)
  rc=0; bash "$tool" $bad "" > bad.out 2>&1 || rc=$?
  [ "$rc" -eq 2 ] || fail "'$bad \"\"': exit $rc, not 2: $(cat bad.out)"
done

# 5a. Several runs in one command: glass (finished; restored from the carry, not resumed), then
# ice-cv3e-7 from the start to its end. 6a: with a newer binary about (the same one with bytes
# appended: it runs alike), ice-cv3e-7 takes it and glass keeps its own.
rm -rf runs/glass runs/bin/glass  # glass comes back from the carry, its binary too
cp "$dustdem" dustdem-newer && echo "a newer build" >> dustdem-newer
PAPER_RUNS_TEST_BINARY=$PWD/dustdem-newer
bash "$tool" run glass ice-cv3e-7 --threads 1 > run5.out 2>&1 || fail "run 5 exited $?: $(tail -3 run5.out)"
cmp -s runs/bin/glass/dustdem "$dustdem" && cmp -s docs/carry/bin/glass/dustdem "$dustdem" || fail "run 5: glass did not keep its binary"
cmp -s runs/bin/ice-cv3e-7/dustdem dustdem-newer && cmp -s docs/carry/bin/ice-cv3e-7/dustdem dustdem-newer ||
  fail "run 5: ice-cv3e-7 did not start with the binary of its day"
grep -q "dustdem-newer" docs/carry/bin/ice-cv3e-7/COMMIT || fail "run 5: ice-cv3e-7's COMMIT: $(cat docs/carry/bin/ice-cv3e-7/COMMIT)"
# 6b. A run whose binary is gone, here and in the carry, is refused by run and by figures, both
# with the run here and with only its carry (a fresh machine).
mv runs/bin/glass glass-bin && mv docs/carry/bin/glass glass-carried-bin
for where in here carry; do
  [ $where = carry ] && mv runs/glass glass-run
  for cmd in "run glass" figures; do
    rc=0; bash "$tool" $cmd > lost.out 2>&1 || rc=$?
    [ "$rc" -eq 1 ] && grep -q "glass has no binary .* only with the binary it started with" lost.out ||
      fail "$cmd without glass's binary ($where): exit $rc: $(tail -2 lost.out)"
  done
  [ ! -e runs/glass ] || [ $where = here ] || fail "glass was restored from the carry without its binary"
done
mv glass-run runs/glass && mv glass-bin runs/bin/glass && mv glass-carried-bin docs/carry/bin/glass
[ "$(grep -c "machine:" runs/glass/run.log)" -eq "$stints" ] || fail "glass was resumed without its binary"
# 6c. A run that comes from the carry does not take another local binary than the carried one.
mv runs/glass glass-run && mv runs/bin/glass glass-bin && mkdir -p runs/bin/glass && cp -p dustdem-newer runs/bin/glass/dustdem
rc=0; bash "$tool" run glass --threads 1 > other.out 2>&1 || rc=$?
[ "$rc" -eq 1 ] && grep -q "differs from the carried" other.out || fail "a restored run with another local binary: exit $rc: $(tail -2 other.out)"
[ ! -e runs/glass ] || fail "glass was restored to run with another binary than its carried one"
rm -rf runs/bin/glass && mv glass-run runs/glass && mv glass-bin runs/bin/glass
[ "$(grep -c "machine:" runs/glass/run.log)" -eq "$stints" ] || fail "run 5 resumed the finished glass again"
grep -q "ice-cv3e-7 finished" run5.out && [ -s docs/ice-cv3e-7/pressure.csv ] || fail "run 5 did not finish ice-cv3e-7: $(tail -3 run5.out)"
# 5b. A run stopped by SIGTERM (dustdem checkpoints and exits 0) ends the list there.
# compress_pid RUN: the pid of this test's dustdem compress of RUN once it has its SIGTERM handler
# (bit 15 of SigCgt), waiting up to 2 minutes; empty if there is none.
compress_pid() {
  local pid caught
  for _ in $(seq 1200); do
    pid=$(pgrep -f "^$PAPER_RUNS_TEST_DIR/runs/bin/$1/dustdem compress .*-o $1" || true)
    caught=$(awk '/^SigCgt/ {print $2}' "/proc/${pid:-none}/status" 2>/dev/null || true)
    [ -n "$caught" ] && [ $((0x$caught & 0x4000)) -ne 0 ] && { echo "$pid"; return; }
    sleep 0.1
  done
}
bash "$tool" run ice-fiducial ice-cv1e-7 --threads 1 > run6.out 2>&1 &
wrapper=$!
pid=$(compress_pid ice-fiducial)
[ -n "$pid" ] && kill -TERM "$pid" || { fail "run 6: no dustdem compress of ice-fiducial to stop"; kill -TERM "$wrapper"; pkill -TERM -f "^$PAPER_RUNS_TEST_DIR/runs/bin/.*/dustdem" || true; }
rc=0; wait "$wrapper" || rc=$?
[ "$rc" -eq 0 ] || fail "run 6 exited $rc: $(tail -3 run6.out)"
grep -q "ice-fiducial stopped before phi = 0.03: not started: ice-cv1e-7" run6.out || fail "run 6: $(tail -3 run6.out)"
[ ! -e runs/ice-cv1e-7 ] || fail "run 6 started ice-cv1e-7 after ice-fiducial was stopped"
ls runs/ice-fiducial/checkpoints/ckpt_*.h5 > /dev/null 2>&1 || fail "run 6: the stopped ice-fiducial left no checkpoint"

# 5c. A SIGTERM to the script alone: ice-cv3e-7 (started afresh) runs on to its end, ice-cv1e-7 is
# not started.
rm -rf runs/ice-cv3e-7 docs/carry/ice-cv3e-7 docs/ice-cv3e-7
bash "$tool" run ice-cv3e-7 ice-cv1e-7 --threads 1 > run7.out 2>&1 &
wrapper=$!
[ -n "$(compress_pid ice-cv3e-7)" ] && kill -TERM "$wrapper" || fail "run 7: no dustdem compress of ice-cv3e-7"
rc=0; wait "$wrapper" || rc=$?
[ "$rc" -eq 0 ] || fail "run 7 exited $rc: $(tail -3 run7.out)"
grep -q "ice-cv3e-7 finished" run7.out || fail "run 7: ice-cv3e-7 did not run on to its end: $(tail -3 run7.out)"
grep -q "signalled during ice-cv3e-7: not started: ice-cv1e-7" run7.out || fail "run 7: $(tail -3 run7.out)"
[ ! -e runs/ice-cv1e-7 ] || fail "run 7 started ice-cv1e-7 after the script was signalled"

[ "$failures" -eq 0 ] && echo "test_paper_runs: all checks passed"
exit $((failures > 0))
