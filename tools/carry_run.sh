#!/bin/bash
# carry_run.sh: carry a long run from one machine to the next through a folder that git tracks.
#
#   tools/carry_run.sh save    RUN_DIR CARRY_DIR   # RUN_DIR's resumable state -> CARRY_DIR
#   tools/carry_run.sh restore CARRY_DIR RUN_DIR   # CARRY_DIR -> a new RUN_DIR, ready for dustdem resume
#
# Why: a working period may end on one machine and the next begin on a fresh one, where only what
# was committed exists (runs/ is ignored by git). A run directory needs, to be resumed bit for bit
# and analysed later: config.json, run.log, the CSVs, the snapshots and its newest checkpoint. The
# older checkpoints, the lock files, run.xdmf and the network files are left behind (dustdem export
# RUN_DIR --xdmf rebuilds the last two).
#
# save may run while dustdem is still writing RUN_DIR: the checkpoint is copied first, and the CSVs
# only grow, so each copied CSV is at least as long as the length the checkpoint recorded (resume cuts
# it back to that length). A snapshot or log line newer than the checkpoint is rewritten on resume.
# For the freshest state, stop the run with SIGTERM first (it writes a checkpoint as it stops).
set -euo pipefail

usage() { echo "usage: $0 save RUN_DIR CARRY_DIR | restore CARRY_DIR RUN_DIR" >&2; exit 2; }
[ $# -eq 3 ] || usage
mode=$1 from=$2 to=$3

# The checkpoint with the highest step number: names are checkpoints/ckpt_<step>.h5.
newest_checkpoint() {
  find "$1/checkpoints" -maxdepth 1 -name 'ckpt_*.h5' -printf '%f\n' 2>/dev/null |
    sed -n 's/^ckpt_\([0-9][0-9]*\)\.h5$/\1/p' | sort -n | tail -1
}

# Copies the resumable state of run directory $1 into the (new or emptied) folder $2.
copy_state() {
  local src=$1 dst=$2 step
  [ -f "$src/config.json" ] || { echo "$0: $src/config.json: missing: not a run directory" >&2; exit 1; }
  step=$(newest_checkpoint "$src")
  [ -n "$step" ] || { echo "$0: $src/checkpoints: no checkpoint to carry" >&2; exit 1; }
  rm -rf "$dst.partial" && mkdir -p "$dst.partial/checkpoints" "$dst.partial/snapshots"
  cp -p "$src/checkpoints/ckpt_$step.h5" "$dst.partial/checkpoints/"
  cp -p "$src/config.json" "$src/run.log" "$dst.partial/"
  find "$src" -maxdepth 1 -name '*.csv' -exec cp -p {} "$dst.partial/" \;
  find "$src/snapshots" -maxdepth 1 \( -name 'phi_*.h5' -o -name 'phi_*.xdmf' \) -exec cp -p {} "$dst.partial/snapshots/" \;
  # Swap in whole, so that an interrupted copy never leaves a half-carried folder behind.
  rm -rf "$dst" && mv "$dst.partial" "$dst"
  echo "$0: $src -> $dst (checkpoint at step $step, $(find "$dst/snapshots" -name 'phi_*.h5' | wc -l) snapshot(s), $(du -sh "$dst" | cut -f1))"
}

case $mode in
  save)
    copy_state "$from" "$to" ;;
  restore)
    # Never overwrite a run directory that may hold newer work than the carried copy.
    if [ -e "$to" ]; then
      mine=$(newest_checkpoint "$to"); theirs=$(newest_checkpoint "$from")
      echo "$0: $to exists (newest checkpoint ${mine:-none}; the carried one is ${theirs:-none}): move it away first" >&2
      exit 1
    fi
    copy_state "$from" "$to" ;;
  *) usage ;;
esac
