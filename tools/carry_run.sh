#!/bin/bash
# carry_run.sh: carry a long run from one machine to the next through a folder that git tracks.
#
#   tools/carry_run.sh save [--force] RUN_DIR CARRY_DIR   # RUN_DIR's resumable state -> CARRY_DIR
#   tools/carry_run.sh restore CARRY_DIR RUN_DIR          # CARRY_DIR -> a new RUN_DIR, for dustdem resume
#   tools/carry_run.sh step DIR                           # the step of DIR's newest checkpoint (empty: none)
#   tools/carry_run.sh later CARRY_DIR RUN_DIR            # exit 0 if CARRY_DIR's newest checkpoint is of a later
#                                                         # step than RUN_DIR's (RUN_DIR is stale), else 1
#
# Why: a working period may end on one machine and the next begin on a fresh one, where only what
# was committed exists (runs/ is ignored by git). A run directory needs, to be resumed bit for bit
# and analysed later: config.json, run.log, the CSVs, the snapshots and its newest checkpoint. The
# older checkpoint, the lock files, run.xdmf and the network files are left behind (dustdem export
# RUN_DIR --xdmf rebuilds the last two).
#
# save may run while dustdem is still writing RUN_DIR: the checkpoint is chosen and copied first,
# and the CSVs only grow, so each copied CSV is at least as long as the length the checkpoint
# recorded (resume cuts it back to that length). A snapshot newer than the checkpoint is written
# again on resume; lines of run.log newer than it stay. For the freshest state, stop the run with
# SIGTERM first (it writes a checkpoint as it stops).
#
# Safety: a carried folder holds a marker file, .carried. save replaces only a folder that has one
# (or none at all), refuses a source that has one (arguments swapped), refuses RUN_DIR and
# CARRY_DIR inside one another, and refuses to replace a carried checkpoint of a later step than
# the one it would write (a stale machine) unless --force. Each copy is made in a fresh temporary
# folder beside the destination and moved into place whole; restore never replaces a folder.
set -euo pipefail

usage() { echo "usage: $0 save [--force] RUN_DIR CARRY_DIR | restore CARRY_DIR RUN_DIR | step DIR | later CARRY_DIR RUN_DIR" >&2; exit 2; }
die() { echo "$0: $*" >&2; exit 1; }
[ $# -ge 1 ] || usage
mode=$1; shift
# The step of the newest checkpoint (names are checkpoints/ckpt_<step>.h5); empty when there is none.
newest_step() {
  [ -d "$1/checkpoints" ] || return 0
  find "$1/checkpoints" -maxdepth 1 -name 'ckpt_*.h5' -printf '%f\n' |
    sed -n 's/^ckpt_\([0-9][0-9]*\)\.h5$/\1/p' | sort -n | tail -1
}
if [ "$mode" = step ]; then
  [ $# -eq 1 ] && [ -n "$1" ] || usage
  newest_step "${1%/}"
  exit 0
fi
# later: the one test of a stale local copy that paper_runs.sh and ensemble.sh share. It prints
# "at step C, here at step L" (L "none" when RUN_DIR has no checkpoint) for the caller's message.
if [ "$mode" = later ]; then
  [ $# -eq 2 ] && [ -n "$1" ] && [ -n "$2" ] || usage
  carried=$(newest_step "${1%/}") here=$(newest_step "${2%/}")
  [ "${carried:-0}" -gt "${here:-0}" ] || exit 1
  echo "at step $carried, here at step ${here:-none}"
  exit 0
fi
force=0
[ "$mode" = save ] && [ "${1:-}" = --force ] && { force=1; shift; }
[ $# -eq 2 ] || usage
from=${1%/} to=${2%/}
[ -n "$from" ] && [ -n "$to" ] || usage

src_real=$(realpath -m -- "$from") dst_real=$(realpath -m -- "$to")
case "$dst_real/" in "$src_real/"*) die "$to lies inside $from (or is it): refused" ;; esac
case "$src_real/" in "$dst_real/"*) die "$from lies inside $to: refused" ;; esac
is_run() { [ -f "$1/config.json" ] || die "$1/config.json: missing: not a run directory"; }

tmp=""
trap '[ -n "$tmp" ] && rm -rf -- "$tmp"' EXIT
# Copies the resumable state of run directory $1 into the new folder $2, checkpoint first.
copy_state() {
  local src=$1 out=$2 step
  step=$(newest_step "$src")
  [ -n "$step" ] || die "$src/checkpoints: no checkpoint to carry"
  mkdir -p "$out/checkpoints" "$out/snapshots"
  # dustdem writes a checkpoint under a temporary name and renames it into place, and only ever
  # deletes it after that: a copy is of a whole file, even if the run prunes it meanwhile.
  cp -p -- "$src/checkpoints/ckpt_$step.h5" "$out/checkpoints/" ||
    die "$src/checkpoints/ckpt_$step.h5: could not be copied (pruned by the running dustdem before the copy began?): try again"
  find "$src" -maxdepth 1 -name '*.csv' -exec cp -p -- {} "$out/" \;
  cp -p -- "$src/config.json" "$src/run.log" "$out/"
  if [ -d "$src/snapshots" ]; then
    find "$src/snapshots" -maxdepth 1 \( -name 'phi_*.h5' -o -name 'phi_*.xdmf' \) -exec cp -p -- {} "$out/snapshots/" \;
  fi
  echo "$step"
}

case $mode in
  save)
    [ ! -e "$from/.carried" ] || die "$from is a carried copy (it has .carried): to bring it back, use restore"
    is_run "$from"
    if [ -e "$to" ]; then
      [ -f "$to/.carried" ] || die "$to exists and is not a carried copy (no .carried): refused, nothing written"
      theirs=$(newest_step "$to") mine=$(newest_step "$from")
      if [ -n "$theirs" ] && [ -n "$mine" ] && [ "$theirs" -gt "$mine" ] && [ $force -eq 0 ]; then
        die "$to holds a later checkpoint (step $theirs) than $from (step $mine): refused (--force replaces it)"
      fi
    fi
    mkdir -p -- "$(dirname -- "$to")"
    tmp=$(mktemp -d "$(dirname -- "$to")/.carry.XXXXXX") && chmod 755 "$tmp"  # mktemp makes it 0700
    step=$(copy_state "$from" "$tmp")
    printf 'carried from %s (host %s) at %s; checkpoint step %s\n' "$src_real" "$(hostname)" "$(date -u +%FT%TZ)" "$step" > "$tmp/.carried"
    # Swap in whole: an interruption leaves either the old carry or the new one, never half of one.
    if [ -e "$to" ]; then
      old=$(mktemp -d "$(dirname -- "$to")/.carry-old.XXXXXX")
      mv -T -- "$to" "$old/previous" || { rmdir -- "$old"; die "$to: cannot be moved aside: nothing changed"; }
      mv -T -- "$tmp" "$to" || { mv -T -- "$old/previous" "$to"; die "$to: the new copy could not be moved in: the old one is back"; }
      tmp="$old"  # the old carry, removed on exit
    else
      mv -T -- "$tmp" "$to" || die "$to: the copy could not be moved in"
      tmp=""
    fi
    echo "$0: $from -> $to (checkpoint at step $step, $(find "$to/snapshots" -name 'phi_*.h5' | wc -l) snapshot(s), $(du -sh -- "$to" | cut -f1))" ;;
  restore)
    [ -f "$from/.carried" ] || die "$from is not a carried copy (no .carried)"
    is_run "$from"
    [ ! -e "$to" ] || die "$to exists (newest checkpoint $(newest_step "$to" || true)): move it away first; nothing written"
    mkdir -p -- "$(dirname -- "$to")"
    tmp=$(mktemp -d "$(dirname -- "$to")/.restore.XXXXXX") && chmod 755 "$tmp"
    step=$(copy_state "$from" "$tmp")
    # mv -T onto a folder that appeared meanwhile fails unless it is empty: nothing is replaced.
    mv -T -- "$tmp" "$to" || die "$to appeared while restoring: left as it is"
    tmp=""
    echo "$0: $from -> $to (checkpoint at step $step): continue with dustdem resume $to" ;;
  *) usage ;;
esac
