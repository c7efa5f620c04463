#!/usr/bin/env bash
# The 2^14 runs at the paper's settings (docs/reproduction/REPRODUCTION.md, "At the paper's size"),
# started, resumed and carried across working periods and machines.
#
#   bash tools/paper_runs.sh run  RUN [--threads N]   # start, or resume (restoring the carried state
#                                                     # on a machine that lacks the run), to phi = 0.3;
#                                                     # at the end analyse, draw, copy into docs/
#   bash tools/paper_runs.sh save RUN                 # carry RUN's state into the tracked folder
#   bash tools/paper_runs.sh list                     # the runs, their settings and where each stands
#
# Runs live in runs/paper-2p14/RUN (ignored by git), their carried state in
# docs/reproduction/paper-2p14/carry/RUN (tools/carry_run.sh), the finished figures and CSVs in
# docs/reproduction/paper-2p14/RUN. Each run keeps the binary it was started with in
# runs/paper-2p14/bin/dustdem (copied from build/ if missing; bin/COMMIT says which commit), so that
# every stint of a run uses the same code; dustdem continues a run bit for bit on any thread count.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD

# name       material  C_v    k_n    (N = 2^14, seed 1, dt = 0.1 t_c, phi_stop = 0.3 for all)
runs_table='
glass          glass  3e-7  0.1
ice-fiducial   ice    1e-7  0.01
ice-cv1e-7     ice    1e-7  0.1
ice-cv3e-7     ice    3e-7  0.1
'
work=$root/runs/paper-2p14 carry=$root/docs/reproduction/paper-2p14/carry docs=$root/docs/reproduction/paper-2p14

usage() { echo "usage: $0 run RUN [--threads N] | save RUN | list   (RUN: $(echo "$runs_table" | awk 'NF {printf "%s ", $1}'))" >&2; exit 2; }
settings() {  # settings RUN: "material cv kn", or exit 2 for an unknown run
  local row
  row=$(echo "$runs_table" | awk -v r="$1" '$1 == r {print $2, $3, $4}')
  [ -n "$row" ] || { echo "$0: unknown run '$1'" >&2; usage; }
  echo "$row"
}
binary() {  # the run folder's own binary, made from build/ on first use
  if [ ! -x "$work/bin/dustdem" ]; then
    [ -x "$root/build/dustdem" ] || { echo "$0: no build/dustdem: build first (bash tools/test.sh or cmake)" >&2; exit 1; }
    mkdir -p "$work/bin"
    cp "$root/build/dustdem" "$work/bin/dustdem"
    echo "dustdem $("$work/bin/dustdem" --version) from commit $(git rev-parse --short HEAD), copied $(date -u +%FT%TZ)" >> "$work/bin/COMMIT"
  fi
  echo "$work/bin/dustdem"
}

[ $# -ge 1 ] || usage
cmd=$1; shift
case $cmd in
  list)
    echo "$runs_table" | while read -r name material cv kn; do
      [ -n "$name" ] || continue
      where="not started"
      [ -f "$carry/$name/config.json" ] && where="carried: $(ls "$carry/$name/checkpoints")"
      [ -f "$work/$name/config.json" ] && where=$("$(binary)" status "$work/$name" | head -2 | tr -s ' ' | paste -sd';')
      printf '%-13s %-5s C_v %-5s k_n %-5s %s\n' "$name" "$material" "$cv" "$kn" "$where"
    done ;;
  save)
    [ $# -eq 1 ] || usage
    settings "$1" > /dev/null
    bash "$root/tools/carry_run.sh" save "$work/$1" "$carry/$1" ;;
  run)
    [ $# -ge 1 ] || usage
    name=$1; shift
    threads=1
    while [ $# -gt 0 ]; do
      case $1 in --threads) threads=$2; shift 2 ;; *) usage ;; esac
    done
    read -r material cv kn < <(settings "$name")
    dustdem=$(binary)
    mkdir -p "$work" && cd "$work"
    if [ ! -f "$name/config.json" ] && [ -f "$carry/$name/config.json" ]; then
      bash "$root/tools/carry_run.sh" restore "$carry/$name" "$name"
    fi
    if [ -f "$name/config.json" ]; then
      nice -n 10 "$dustdem" resume "$name" --threads "$threads"
    else
      agg=agg_${material}_16384_seed1.h5
      [ -f "$agg" ] || "$dustdem" aggregate --n 16384 --seed 1 --material "$material" -o "$agg"
      nice -n 10 "$dustdem" compress "$agg" -o "$name" --material "$material" --cv "$cv" --kn "$kn" --phi-stop 0.3 \
        --checkpoint-minutes 10 --threads "$threads"
    fi
    if "$dustdem" status "$name" | head -1 | grep -q ": finished"; then
      "$dustdem" analyze "$name"
      /usr/bin/python3 "$root/tools/figures.py" "$name" -o "$name/figures"
      mkdir -p "$docs/$name"
      cp "$name"/figures/* "$name"/timeseries.csv "$name"/kinetic_pressure.csv "$docs/$name/"
      cp "$name"/analysis/*.csv "$docs/$name/"
      bash "$root/tools/carry_run.sh" save "$name" "$carry/$name"
      echo "$0: $name finished: figures and CSVs in $docs/$name; commit them"
    fi ;;
  *) usage ;;
esac
