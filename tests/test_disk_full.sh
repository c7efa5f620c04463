#!/usr/bin/env bash
# A full disk during `dustdem compress` (issue 14, item 5): a real, tiny tmpfs (root only;
# exit 77 = skipped otherwise). Each write that fails (snapshot, CSV, checkpoint) must end the
# run with exit 1 — never a signal — and one error line naming the path and strerror; every
# checkpoint left in the run directory must still be usable. A run.log that cannot be written
# (a link to /dev/full) stops a resume the same way.
#   bash tests/test_disk_full.sh DUSTDEM_BINARY SCRATCH_DIR
set -uo pipefail
dustdem=$1 scratch=$2
failures=0
fail() { echo "test_disk_full: FAIL: $*" >&2; failures=$((failures + 1)); }
if [ "$(id -u)" != 0 ]; then echo "test_disk_full: skipped (needs root to mount a tmpfs)"; exit 77; fi
rm -rf "$scratch" && mkdir -p "$scratch/full" && cd "$scratch" || exit 1
if ! mount -t tmpfs -o size=200k tmpfs full 2>/dev/null; then echo "test_disk_full: skipped (cannot mount a tmpfs here)"; exit 77; fi
trap 'umount "$scratch/full" 2>/dev/null' EXIT
"$dustdem" --log-level warn aggregate --n 256 --seed 3 -o agg.h5 || exit 1

# run SIZE: compress into a fresh tmpfs of SIZE until it fills.
run() {
  umount full 2>/dev/null; mount -t tmpfs -o size="$1" tmpfs full || exit 1
  "$dustdem" compress agg.h5 -o full/run --cv 1e-4 --kn 0.1 --average-window 20 --phi-stop 0.3 --threads 1 \
    --snapshot-phi 0.02,0.025,0.03,0.035,0.04,0.045,0.05 --checkpoint-minutes 1e9 > out.txt 2>&1
  local rc=$?
  [ "$rc" = 1 ] || fail "size $1: exit $rc, expected 1 (disk full)"
  local errors
  errors=$(grep -c '\[error\]' out.txt)
  [ "$errors" = 1 ] || fail "size $1: $errors error lines, expected 1"
  grep '\[error\]' out.txt | grep -q "full/run/.*: .*No space left on device" || fail "size $1: no path with 'No space left on device': $(grep '\[error\]' out.txt)"
  grep -q '\.tmp\.' out.txt && fail "size $1: the error names a temporary file"
  # Every checkpoint left behind resumes (copied to a disk with room).
  for ckpt in full/run/checkpoints/ckpt_*.h5; do
    [ -e "$ckpt" ] || continue
    rm -rf copy && cp -r full/run copy
    local step=${ckpt##*ckpt_}; step=${step%.h5}
    find copy/checkpoints -name 'ckpt_*.h5' ! -name "ckpt_$step.h5" -delete
    "$dustdem" resume copy --max-steps $((step + 10)) > resume.txt 2>&1 || fail "size $1: $ckpt does not resume: $(tail -1 resume.txt)"
    grep -q "skipping unusable" resume.txt && fail "size $1: $ckpt was damaged by the full disk"
  done
  ls full/run/checkpoints | grep -q corrupt && fail "size $1: a checkpoint was set aside as corrupt"
  echo "test_disk_full: size $1: $(grep '\[error\]' out.txt | sed 's/.*\[error\] //'); checkpoints left: $(ls full/run/checkpoints | tr '\n' ' ')"
}
# Sizes chosen so the disk fills at different writes (checkpoint, snapshot, CSV).
for size in 150k 200k 260k 330k 420k; do run "$size"; done

# run.log on a device that is always full.
umount full 2>/dev/null; mount -t tmpfs -o size=4m tmpfs full || exit 1
"$dustdem" --log-level warn compress agg.h5 -o full/log --cv 1e-4 --kn 0.1 --average-window 20 --phi-stop 0.02 --threads 1 \
  --snapshot-phi "" > /dev/null 2>&1 || fail "the run for the log case failed"
rm -f full/log/run.log && ln -s /dev/full full/log/run.log
"$dustdem" resume full/log --phi-stop 0.025 > out.txt 2>&1
rc=$?
[ "$rc" = 1 ] || fail "run.log on /dev/full: exit $rc, expected 1"
grep '\[error\]' out.txt | grep -q "run.log: log write failed.*No space left on device" || fail "run.log on /dev/full: $(grep '\[error\]' out.txt)"
echo "test_disk_full: run.log on /dev/full: $(grep '\[error\]' out.txt | sed 's/.*\[error\] //')"

[ "$failures" = 0 ] && echo "test_disk_full: all passed"
exit $((failures > 0))
