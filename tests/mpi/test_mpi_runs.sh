#!/usr/bin/env bash
# Production runs on several ranks give the single process's run (2^10 BCCA, C_v = 2e-4,
# k_n = 0.01, 2×10⁴ steps): (0) compress on 4 ranks; (1) compress on 3 ranks to step 10⁴,
# resume on 2 ranks to 2×10⁴ with every transfer in 4 KiB pieces;
# (2) compress on 2 ranks, SIGTERM to mpirun (as a batch system sends it) → exit 0 with one
# checkpoint, then resume as one process to 4×10⁴ (the one-process run is resumed there too). Each must end in bitwise the state of the
# uninterrupted one-process run (particles by id, contacts by id pair, every field) with time
# series within 1e-12 (tests/mpi/compare_runs.py).
#   test_mpi_runs.sh MPIRUN DUSTDEM
set -uo pipefail
mpirun=$1 dustdem=$2
here=$(cd "$(dirname "$0")" && pwd)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
opts=(--cv 2e-4 --kn 0.01 --threads 1)
"$dustdem" aggregate --n 1024 --seed 21 -o agg.h5 > /dev/null 2>&1 || { echo "cannot make the aggregate"; exit 1; }
"$dustdem" compress agg.h5 -o one "${opts[@]}" --max-steps 20000 > one.out 2>&1 || { echo "one-process run failed: $(tail -3 one.out)"; exit 1; }

# (0) 4 ranks straight through.
timeout 600 "$mpirun" --oversubscribe -np 4 "$dustdem" compress agg.h5 -o four "${opts[@]}" --max-steps 20000 > four.out 2>&1 ||
  fail "compress on 4 ranks: $(tail -3 four.out)"
if /usr/bin/python3 "$here/compare_runs.py" one/checkpoints/ckpt_20000.h5 four/checkpoints/ckpt_20000.h5 one/timeseries.csv \
   four/timeseries.csv > cmp0.out; then echo "ok 4 ranks: $(head -3 cmp0.out | tr '\n' ' ')"
else fail "4 ranks: $(cat cmp0.out)"; fi

# (0b) Killed (every process, SIGKILL) before its first checkpoint, then resumed on 2 ranks:
# the run starts again from step 0 as config.json says (rank 0 reads it and sends it) and
# ends in the one-process state.
"$mpirun" --oversubscribe -np 2 "$dustdem" compress agg.h5 -o killed "${opts[@]}" --max-steps 20000 --checkpoint-minutes 1000 \
  > killed.out 2>&1 &
runner=$!
for _ in $(seq 300); do sleep 0.1; grep -q "material" killed/run.log 2> /dev/null && break; done
pkill -KILL -f "dustdem compress agg.h5 -o killed"
kill -KILL $runner 2> /dev/null
wait $runner 2> /dev/null
if [ -n "$(ls killed/checkpoints 2> /dev/null)" ]; then fail "the kill came after a checkpoint: $(ls killed/checkpoints)"; fi
timeout 600 "$mpirun" --oversubscribe -np 2 "$dustdem" resume killed --max-steps 20000 --threads 1 > killed_resume.out 2>&1 ||
  fail "resume on 2 ranks of a run killed before its first checkpoint: $(tail -3 killed_resume.out)"
grep -q "no checkpoint yet" killed/run.log || fail "run.log does not say the run started again: $(head -2 killed/run.log)"
if /usr/bin/python3 "$here/compare_runs.py" one/checkpoints/ckpt_20000.h5 killed/checkpoints/ckpt_20000.h5 one/timeseries.csv \
   killed/timeseries.csv > cmp0b.out; then echo "ok killed before its first checkpoint, started again on 2 ranks by resume: $(head -1 cmp0b.out)"
else fail "killed before its first checkpoint: $(cat cmp0b.out)"; fi

# (1) 3 ranks, then 2 ranks.
timeout 600 "$mpirun" --oversubscribe -np 3 "$dustdem" compress agg.h5 -o three "${opts[@]}" --max-steps 10000 > three.out 2>&1 ||
  fail "compress on 3 ranks: $(tail -3 three.out)"
grep -q "on 3 ranks" three/run.log || fail "run.log does not say 3 ranks"
# The resume moves everything in pieces of at most 4 KiB (DUSTDEM_MPI_MESSAGE_BYTES): the
# first redistribution of the checkpoint's state, the ghosts, and the checkpoints gathered to rank 0 in rounds.
DUSTDEM_MPI_MESSAGE_BYTES=4096 timeout 600 "$mpirun" --oversubscribe -np 2 "$dustdem" resume three --max-steps 20000 --threads 1 \
  > three_resume.out 2>&1 ||
  fail "resume on 2 ranks: $(tail -3 three_resume.out)"
grep -q "resuming .* on 2 ranks" three/run.log || fail "run.log does not show the resume on 2 ranks"
if /usr/bin/python3 "$here/compare_runs.py" one/checkpoints/ckpt_20000.h5 three/checkpoints/ckpt_20000.h5 one/timeseries.csv \
   three/timeseries.csv > cmp1.out; then echo "ok 3 ranks, then resumed on 2: $(head -3 cmp1.out | tr '\n' ' ')"
else fail "3 ranks then 2: $(cat cmp1.out)"; fi

# (1b) A resume that ends before its first step (the step limit is reached) rewrites the
# newest checkpoint from the state as read: it must stay the same.
timeout 600 "$mpirun" --oversubscribe -np 2 "$dustdem" resume three --max-steps 20000 --threads 1 > three_again.out 2>&1 ||
  fail "resume at the step limit on 2 ranks: $(tail -3 three_again.out)"
if /usr/bin/python3 "$here/compare_runs.py" one/checkpoints/ckpt_20000.h5 three/checkpoints/ckpt_20000.h5 one/timeseries.csv \
   three/timeseries.csv > cmp1b.out; then echo "ok a resume on 2 ranks that takes no step rewrites the same checkpoint"
else fail "resume at the step limit: $(cat cmp1b.out)"; fi

# (2) SIGTERM to mpirun, then one process. Open MPI 4.1's mpirun signals the ranks, which stop
# together at one step and checkpoint; mpirun itself then exits 1 (it reports a job it was told
# to terminate as failed, and refuses to forward SIGTERM instead: ess_base_forward_signals).
# (3) SIGUSR1, which mpirun forwards: the same stop, and exit 0.
"$dustdem" resume one --max-steps 30000 --threads 1 > one_resume.out 2>&1 || { echo "one-process resume failed"; exit 1; }
stop_run() {  # NAME SIGNAL: start on 2 ranks, send SIGNAL to mpirun once stepping, echo mpirun's exit status
  "$mpirun" --oversubscribe -np 2 "$dustdem" compress agg.h5 -o "$1" "${opts[@]}" --max-steps 1000000 > "$1.out" 2>&1 &
  local runner=$! rc=0
  for _ in $(seq 300); do sleep 0.1; grep -q "material" "$1/run.log" 2> /dev/null && break; done
  sleep 0.2  # stepping by now; since 0.6.0 two ranks make ~30000 steps a second here, and the stop must come before 30000
  kill "-$2" $runner
  wait $runner || rc=$?
  echo $rc
}
for case in "term TERM 15" "usr1 USR1 10"; do
  set -- $case
  rc=$(stop_run "$1" "$2")
  grep -q "stopped by signal $3 at step" "$1/run.log" || fail "SIG$2: run.log does not say the run was stopped by signal $3: $(tail -2 "$1/run.log")"
  stop_step=$(grep -o "stopped by signal $3 at step [0-9]*" "$1/run.log" | grep -o "[0-9]*$")
  [ "$1" = term ] && term_step=$stop_step
  [ -f "$1/checkpoints/ckpt_$stop_step.h5" ] || fail "SIG$2: no checkpoint at the stop step $stop_step"
  [ "$2" = USR1 ] && [ "$rc" -ne 0 ] && fail "SIGUSR1 to mpirun: exit $rc, not 0: $(tail -3 "$1.out")"
  echo "ok SIG$2 to mpirun: every rank stopped at step $stop_step with a checkpoint there; mpirun exit $rc"
done
# (4) SIGTERM to tools/mpirun.sh (what a batch system signals): exit 0 and the checkpoint.
tools=$(cd "$here/../../tools" && pwd)
bash "$tools/mpirun.sh" --oversubscribe -np 2 "$dustdem" compress agg.h5 -o wrapped "${opts[@]}" --max-steps 1000000 > wrapped.out 2>&1 &
runner=$!
for _ in $(seq 300); do sleep 0.1; grep -q "material" wrapped/run.log 2> /dev/null && break; done
sleep 1
kill -TERM $runner
rc=0
wait $runner || rc=$?
[ $rc -eq 0 ] || fail "SIGTERM to tools/mpirun.sh: exit $rc: $(tail -3 wrapped.out)"
grep -q "stopped by signal 10 at step" wrapped/run.log || fail "tools/mpirun.sh: the ranks did not stop on the forwarded signal"
echo "ok SIGTERM to tools/mpirun.sh: exit $rc, $(grep -o 'stopped by signal 10 at step [0-9]*' wrapped/run.log), checkpoints: $(ls wrapped/checkpoints | tr '\n' ' ')"
[ "${term_step:-30000}" -lt 30000 ] || fail "the SIGTERM came too late (step ${term_step:-none})"
"$dustdem" resume term --max-steps 30000 --threads 1 > term_resume.out 2>&1 || fail "resume as one process: $(tail -3 term_resume.out)"
if /usr/bin/python3 "$here/compare_runs.py" one/checkpoints/ckpt_30000.h5 term/checkpoints/ckpt_30000.h5 one/timeseries.csv \
   term/timeseries.csv > cmp2.out; then echo "ok 2 ranks stopped by SIGTERM, resumed as one process: $(head -3 cmp2.out | tr '\n' ' ')"
else fail "SIGTERM then one process: $(cat cmp2.out)"; fi
exit $failures
