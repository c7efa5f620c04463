#!/usr/bin/env bash
# One rank fails, the others must not hang: rank 1 alone is given a damaged aggregate while
# rank 0 reads a good one and goes on to the collective decomposition. Expected: every rank
# stops within the time limit, the exit status is non-zero, and the message names rank 1 and
# the file. Then a rank killed by a signal: mpirun must stop the rest, non-zero.
#   test_mpi_fault.sh MPIRUN DUSTDEM
set -uo pipefail
mpirun=$1 dustdem=$2
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1  # CI runs as root
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
"$dustdem" aggregate --n 1024 --seed 3 -o "$work/good.h5" > /dev/null || { echo "cannot make the aggregate"; exit 1; }
head -c 3000 "$work/good.h5" > "$work/cut.h5"  # truncated: only rank 1 reads this one

rc=0
timeout 120 "$mpirun" --oversubscribe -np 1 "$dustdem" bench "$work/good.h5" --steps 20000 --threads 1 : \
  -np 1 "$dustdem" bench "$work/cut.h5" --steps 20000 --threads 1 > "$work/out" 2>&1 || rc=$?
if [ $rc -eq 0 ]; then fail "bad input on rank 1: exit 0"; fi
if [ $rc -eq 124 ]; then fail "bad input on rank 1: the ranks hung (timeout)"; fi
if ! grep -q "rank 1 of 2: .*cut.h5" "$work/out"; then fail "no message naming rank 1 and the file: $(head -5 "$work/out")"; fi
[ $rc -ne 0 ] && [ $rc -ne 124 ] && echo "ok bad input on one rank: exit $rc, $(grep -o 'rank 1 of 2: .*' "$work/out" | head -1)"

# A bad message size in the environment: one message naming the variable and its value.
rc=0
DUSTDEM_MPI_MESSAGE_BYTES=4k timeout 60 "$mpirun" --oversubscribe -np 2 "$dustdem" bench "$work/good.h5" --steps 10 --threads 1 \
  > "$work/out1" 2>&1 || rc=$?
if [ $rc -eq 0 ] || [ $rc -eq 124 ]; then fail "DUSTDEM_MPI_MESSAGE_BYTES=4k: exit $rc"; fi
grep -q "DUSTDEM_MPI_MESSAGE_BYTES = '4k': expected a whole number of bytes" "$work/out1" ||
  fail "DUSTDEM_MPI_MESSAGE_BYTES=4k: no message naming it: $(head -3 "$work/out1")"
[ $rc -ne 0 ] && [ $rc -ne 124 ] && echo "ok a bad DUSTDEM_MPI_MESSAGE_BYTES: exit $rc, $(grep -o "DUSTDEM_MPI_MESSAGE_BYTES = .*" "$work/out1" | head -1)"

rc=0
( timeout 120 "$mpirun" --oversubscribe -np 2 "$dustdem" bench "$work/good.h5" --steps 100000000 --threads 1 > "$work/out2" 2>&1 ) &
runner=$!
sleep 8
running=$(pgrep -fc "dustdem bench $work/good.h5 --steps 100000000" || true)
if [ "$running" -lt 2 ]; then fail "the two ranks were not running before the kill ($running found): $(head -3 "$work/out2")"; fi
pkill -KILL -f "dustdem bench $work/good.h5 --steps 100000000" -n   # the newest rank only
wait $runner || rc=$?
if [ $rc -eq 0 ]; then fail "a rank killed by SIGKILL: exit 0"; fi
if [ $rc -eq 124 ]; then fail "a rank killed by SIGKILL: the others hung (timeout)"; fi
[ $rc -ne 0 ] && [ $rc -ne 124 ] && echo "ok a rank killed by a signal: mpirun stopped the others, exit $rc"
if pgrep -f "dustdem bench $work/good.h5" > /dev/null; then fail "ranks left running"; pkill -KILL -f "dustdem bench $work/good.h5"; fi

# A rank killed while checkpoints are written (one every ~0.6 s): whatever the moment, the
# newest checkpoint left is whole — the resume reads it without setting any aside.
( timeout 120 "$mpirun" --oversubscribe -np 2 "$dustdem" compress "$work/good.h5" -o "$work/run" --cv 2e-4 --kn 0.01 --threads 1 \
    --checkpoint-minutes 0.01 --max-steps 100000000 > "$work/out3" 2>&1 ) &
runner=$!
for _ in $(seq 300); do sleep 0.1; [ "$(ls "$work/run/checkpoints" 2> /dev/null | wc -l)" -ge 2 ] && break; done
sleep 0.$((RANDOM % 9 + 1))
pkill -KILL -f "dustdem compress $work/good.h5 -o $work/run" -n
rc=0
wait $runner || rc=$?
[ $rc -ne 0 ] || fail "a rank killed during checkpointing: exit 0"
rc=0
"$dustdem" resume "$work/run" --max-steps 1 > "$work/out4" 2>&1 || rc=$?
# --max-steps 1 lies behind the checkpoint: the resume reads it and stops at once.
if grep -q "skipping unusable checkpoint" "$work/run/run.log"; then fail "a partial checkpoint was left as the newest: $(grep skipping "$work/run/run.log")"; fi
grep -q "resuming" "$work/run/run.log" || fail "the resume after the kill did not read a checkpoint: $(tail -3 "$work/out4")"
echo "ok a rank killed during checkpointing: the newest checkpoint ($(ls "$work/run/checkpoints" | sort -t_ -k2 -n | tail -1)) is whole and resumes"
exit $failures
