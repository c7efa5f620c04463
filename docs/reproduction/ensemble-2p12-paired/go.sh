#!/usr/bin/env bash
# The paired ensemble of CONVERGENCE.md ("What an ensemble at the paper's rate can resolve"):
# 2^12 ice at C_v = 3e-7, seeds 1-8, the base setting (k_n = 0.1) and k_n = 0.01 from the same
# aggregates, seed by seed, one run at a time on one thread. Finished runs are kept in this folder,
# and a run stopped before phi = 0.3 is carried into it whole (seed_<S>.carry/, a few MB): commit
# it, and on another machine the same command restores them and goes on with the rest.
#   mkdir -p runs && nohup taskset -c 1 bash docs/reproduction/ensemble-2p12-paired/go.sh >> runs/ensemble-2p12-paired.out 2>&1 &
# End of a working period: SIGTERM to ensemble.sh (pkill -TERM -f "ensemble.sh -o runs/ensemble-2p12-paired"),
# wait until it has exited (the run writes a checkpoint and is carried), then commit this folder.
# DUSTDEM_BUILD_DIR: the folder of the dustdem binary (default: build/); keep one binary for a
# whole stint (copy it aside: a rebuild under a running ensemble changes the next run's binary).
# Options given to go.sh are passed on after these and win (e.g. --jobs 2 once both cores are free).
# Then: /usr/bin/python3 tools/ensemble_compare.py runs/ensemble-2p12-paired --variant kn001:0.10
set -euo pipefail
cd "$(dirname "$0")/../../.."
DUSTDEM_BUILD_DIR=${DUSTDEM_BUILD_DIR:-$PWD/build} exec bash tools/ensemble.sh -o runs/ensemble-2p12-paired \
  --keep docs/reproduction/ensemble-2p12-paired --order seeds --n 4096 --material ice --seeds "1 2 3 4 5 6 7 8" \
  --setting "base:--cv 3e-7 --kn 0.1 --checkpoint-minutes 10" \
  --setting "kn001:--cv 3e-7 --kn 0.01 --checkpoint-minutes 10" --phi-stop 0.3 --jobs 1 --threads 1 "$@"
