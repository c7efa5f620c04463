#!/usr/bin/env bash
# mpirun for dustdem runs that a batch system stops with SIGTERM: Open MPI 4.1's mpirun, sent
# SIGTERM, stops the ranks (they write their checkpoint) but then exits 1, and it cannot be
# told to forward SIGTERM instead. This wrapper turns SIGTERM and SIGINT into the SIGUSR1 that
# mpirun forwards, so the run stops with one checkpoint and the job ends with exit 0.
#   bash tools/mpirun.sh -np 4 build/dustdem compress AGG.h5 -o runs/r4 ...
set -u
mpirun "$@" &
child=$!
forward() { kill -USR1 "$child" 2> /dev/null; }
trap forward TERM INT
status=0
while :; do
  wait "$child"
  status=$?
  kill -0 "$child" 2> /dev/null || break  # wait returned for a trapped signal: mpirun still runs
done
exit $status
