#!/usr/bin/env bash
# An ensemble of seeds × settings, run, resumed and pooled (issue 13, item 4).
#   bash tools/ensemble.sh -o OUT --n N --seeds "1 2 3 4" --setting "NAME:COMPRESS OPTIONS" [--setting ...]
#        [--material ice] [--phi-stop 0.3] [--jobs 2] [--threads 1] [--max-steps 0]
#        [--order settings|seeds] [--keep KEEP]
# e.g. --setting "base:--cv 3e-7 --kn 0.1" --setting "kn001:--cv 3e-7 --kn 0.01".
# Per seed one aggregate OUT/agg_<material>_<N>_seed<S>.h5; per (setting, seed) one run directory
# OUT/<setting>/seed_<S>/ (its console output beside it in seed_<S>.out). A run whose run.log says
# it reached phi_stop is kept; one with a checkpoint is resumed; any other is started afresh.
# At most --jobs runs at once, each on --threads threads; each run is analysed when it ends.
# --max-steps is dustdem's: the steps of a run in all (0: none), so a later call without it
# lifts the limit. SIGTERM or SIGINT is passed on to the runs as SIGTERM (they checkpoint and
# exit 0); no further run is started, and the script waits for them and exits 143 (130 for
# SIGINT) without pooling. Re-running the same command
# goes on where it stopped. At the end: tools/ensemble_pool.py OUT (OUT/pooled/).
# --order: the runs setting by setting (settings, the default: every seed of the first setting,
# then the next) or seed by seed (seeds: every setting of seed 1, then seed 2, ...), so that
# a paired comparison (tools/ensemble_compare.py) gains a whole pair at a time.
# --keep KEEP: a folder that outlives OUT (one tracked by git: OUT is lost with its machine).
# Each finished run's record (config.json, run.log, analysis/series.csv and snapshot_stats.csv:
# what pooling and comparing read) is copied to KEEP/<setting>/seed_<S>/, with setting.txt,
# and each aggregate to KEEP/. A run that OUT lacks and KEEP holds is restored from KEEP and
# kept, and a missing aggregate is taken from KEEP, not made again (a variant must start from its
# base run's aggregate, whatever generator version runs later); an aggregate in OUT that differs
# from the kept one is refused. A run stopped before phi_stop (a signal, --max-steps) is carried whole
# (tools/carry_run.sh: its newest checkpoint, CSVs and snapshots) to KEEP/<setting>/seed_<S>.carry/;
# where OUT lacks it, it is restored from there and resumed, bit for bit; the carry is removed
# when the run finishes. A local copy older than its carry is refused.
{  # the whole script in one group: bash parses all of it before it runs, so an edit or a
   # checkout of this file while it runs (days, for an ensemble) cannot change what it does
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)  # paths given (-o, DUSTDEM_BUILD_DIR) stay the caller's
me=ensemble.sh
out="" n="" seeds="" material=ice phi_stop=0.3 jobs=2 threads=1 max_steps=0 order=settings keep=""
settings=()
while [ $# -gt 0 ]; do
  [ $# -ge 2 ] || { echo "$me: option '$1' needs a value" >&2; exit 2; }
  case "$1" in
    -o|--output) out=$2 ;; --n) n=$2 ;; --seeds) seeds=$2 ;; --material) material=$2 ;;
    --setting) settings+=("$2") ;; --phi-stop) phi_stop=$2 ;; --jobs) jobs=$2 ;;
    --threads) threads=$2 ;; --max-steps) max_steps=$2 ;; --order) order=$2 ;; --keep) keep=$2 ;;
    *) echo "$me: unknown option '$1'" >&2; exit 2 ;;
  esac
  shift 2
done
[ -n "$out" ] || { echo "$me: -o OUT is required" >&2; exit 2; }
[[ $n =~ ^[1-9][0-9]*$ ]] || { echo "$me: --n must be a positive integer, got '$n'" >&2; exit 2; }
[ -n "${seeds// }" ] || { echo "$me: --seeds is required (e.g. --seeds \"1 2 3 4\")" >&2; exit 2; }
declare -A seen=()
for s in $seeds; do
  [[ $s =~ ^[0-9]+$ ]] || { echo "$me: --seeds: '$s' is not a non-negative integer" >&2; exit 2; }
  [ -z "${seen[$s]+x}" ] || { echo "$me: --seeds: $s given twice (two runs cannot share seed_$s/)" >&2; exit 2; }
  seen[$s]=1
done
[[ $jobs =~ ^[1-9][0-9]*$ ]] || { echo "$me: --jobs must be a positive integer, got '$jobs'" >&2; exit 2; }
[[ $threads =~ ^[1-9][0-9]*$ ]] || { echo "$me: --threads must be a positive integer, got '$threads'" >&2; exit 2; }
[[ $max_steps =~ ^[0-9]+$ ]] || { echo "$me: --max-steps must be a non-negative integer, got '$max_steps'" >&2; exit 2; }
[ "$order" = settings ] || [ "$order" = seeds ] || { echo "$me: --order must be 'settings' or 'seeds', got '$order'" >&2; exit 2; }
if [ -n "$keep" ]; then  # KEEP is tracked by git, OUT holds whole runs: neither may hold the other
  keep_abs=$(realpath -m "$keep") out_abs=$(realpath -m "$out")
  case "$keep_abs/" in "$out_abs"/*) echo "$me: --keep $keep lies inside -o $out (or is it)" >&2; exit 2 ;; esac
  case "$out_abs/" in "$keep_abs"/*) echo "$me: -o $out lies inside --keep $keep" >&2; exit 2 ;; esac
fi
[ ${#settings[@]} -gt 0 ] || { echo "$me: at least one --setting NAME:OPTIONS is required" >&2; exit 2; }
declare -A setting_args=()
names=()
for s in "${settings[@]}"; do
  name=${s%%:*} args=${s#*:}
  [[ $s == *:* && $name =~ ^[A-Za-z0-9_.-]+$ && $name != pooled ]] || {
    echo "$me: --setting '$s': NAME:OPTIONS with NAME of letters, digits, '_', '.', '-' (and not 'pooled')" >&2; exit 2; }
  [ -z "${setting_args[$name]+x}" ] || { echo "$me: --setting '$name' given twice" >&2; exit 2; }
  # The script sets these itself, the same for every run of the ensemble.
  for word in $args; do
    case "$word" in -o|--output|--phi-stop|--threads|--max-steps|--material|--force)
      echo "$me: --setting '$name': $word is set by $me, not per setting" >&2; exit 2 ;; esac
  done
  setting_args[$name]=$args
  names+=("$name")
done
build=${DUSTDEM_BUILD_DIR:-$root/build}
dustdem=$build/dustdem
[ -x "$dustdem" ] || { echo "$me: $dustdem not built (run bash tools/test.sh or tools/main_job.sh first)" >&2; exit 1; }
mkdir -p "$out"

# A kept or resumed run must have been made with the same options: each setting folder keeps
# what it was made with (setting.txt) and a different call into it is refused, never mixed.
# Every folder is checked before any stamp is written, so a refusal leaves nothing behind.
stamp_of() { echo "n=$n material=$material phi_stop=$phi_stop options=${setting_args[$1]}"; }
folders() { echo "$out"; [ -z "$keep" ] || echo "$keep"; }
for name in "${names[@]}"; do
  while read -r base; do
    if [ -f "$base/$name/setting.txt" ] && [ "$(cat "$base/$name/setting.txt")" != "$(stamp_of "$name")" ]; then
      echo "$me: $base/$name was made with '$(cat "$base/$name/setting.txt")', not '$(stamp_of "$name")'; use another folder or setting name" >&2; exit 2
    fi
  done <<< "$(folders)"
done
for name in "${names[@]}"; do
  while read -r base; do
    mkdir -p "$base/$name"
    [ -f "$base/$name/setting.txt" ] || stamp_of "$name" > "$base/$name/setting.txt"
  done <<< "$(folders)"
done

declare -A running=()   # pid -> "NAME SEED"
stop=0
on_signal() {  # on_signal EXIT_STATUS
  stop=$1
  echo "$me: signal received; stopping ${#running[@]} run(s) (SIGTERM: they write a checkpoint and exit)" >&2
  for pid in "${!running[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
}
trap 'on_signal 143' TERM
trap 'on_signal 130' INT

# copy_whole FROM TO: a copy that appears under its name only once it is whole.
copy_whole() { cp "$1" "$2.tmp" && mv "$2.tmp" "$2"; }

# The aggregates, once per seed; written under a temporary name so a cut one is never used.
for seed in $seeds; do
  [ $stop -eq 0 ] || break
  agg=$out/agg_${material}_${n}_seed$seed.h5
  # A kept aggregate is the one its kept runs started from: it is used, not made again.
  if [ ! -f "$agg" ] && [ -n "$keep" ] && [ -f "$keep/$(basename "$agg")" ]; then
    copy_whole "$keep/$(basename "$agg")" "$agg" || { echo "$me: cannot copy the kept aggregate into $agg" >&2; exit 1; }
  fi
  if [ ! -f "$agg" ]; then
    "$dustdem" --log-level warn aggregate --n "$n" --seed "$seed" --material "$material" -o "$agg.tmp.h5" --force
    mv "$agg.tmp.h5" "$agg"
  fi
  if [ -n "$keep" ]; then
    kept_agg=$keep/$(basename "$agg")
    if [ ! -f "$kept_agg" ]; then
      copy_whole "$agg" "$kept_agg" || { echo "$me: cannot copy $agg into $keep" >&2; exit 1; }
    elif ! cmp -s "$agg" "$kept_agg"; then
      echo "$me: $agg is not the aggregate the kept runs of seed $seed were made from ($kept_agg): move $agg away to use the kept one" >&2; exit 1
    fi
  fi
done

finished() { [ -f "$1/run.log" ] && grep -q "reached phi_stop" "$1/run.log"; }

# The record of a finished run: what pooling and comparing read, and what says how it was made.
# run.log, which marks a run finished, is last, so that a cut copy is never taken for one.
kept_files="config.json analysis/series.csv analysis/snapshot_stats.csv run.log"
# keep_copy FROM TO: the record from one run folder into another, file by file in that order.
keep_copy() {
  local f
  mkdir -p "$2/analysis" || return 1
  for f in $kept_files; do copy_whole "$1/$f" "$2/$f" || return 1; done
}

# keep_finished DIR KEPT CARRY: a finished run's record into KEPT (unless it is there already),
# and its carry, now stale, removed; nothing without --keep.
keep_finished() {
  [ -n "$2" ] || return 0
  finished "$2" || keep_copy "$1" "$2" || return 1
  rm -rf "$3"
}

# carry_unfinished DIR CARRY: a stopped run's resumable state (tools/carry_run.sh) into CARRY,
# for another machine to go on from; nothing without --keep or without a checkpoint. Sets
# carry_note to what the run's line says of it.
carry_note=""
carry_unfinished() {
  carry_note=""
  [ -n "$2" ] && [ -n "$(ls "$1"/checkpoints/ckpt_*.h5 2>/dev/null)" ] || return 0
  bash "$root/tools/carry_run.sh" save "$1" "$2" >> "$1.out" 2>&1 && carry_note="carried"
}

# run_one NAME SEED: one run, in the background. Exit status: 10 kept, 11 started and
# finished, 12 resumed and finished, 13 started and stopped before phi_stop, 14 resumed and
# stopped, 1 failed. dustdem runs as its own background child so that the TERM trap can pass
# the signal on and wait for its checkpoint (a shell waiting on a foreground child runs no trap).
run_one() {
  set +e  # this is a subshell of its own: its exit status is the outcome, not an error
  local name=$1 seed=$2 dir=$out/$1/seed_$2 how child="" rc=0 stopped=0
  local agg=$out/agg_${material}_${n}_seed$seed.h5
  # Set before dustdem starts, so that no SIGTERM can end this shell and leave dustdem behind.
  trap 'stopped=1; [ -z "$child" ] || kill -TERM "$child" 2>/dev/null' TERM
  [ $stopped -eq 0 ] || { echo "stopped  $dir (signal before it started)"; return 13; }
  local kept=${keep:+$keep/$name/seed_$seed}
  if [ -n "$kept" ] && ! finished "$dir" && finished "$kept"; then
    if [ -e "$dir" ]; then
      echo "FAILED   $dir (kept in $kept as finished, but here unfinished: move $dir away to restore it)"; return 1
    fi
    keep_copy "$kept" "$dir" || { echo "FAILED   $dir (cannot restore it from $kept)"; return 1; }
    rm -rf "$kept.carry"  # a carry left by a machine that stopped between the record and its removal
    echo "kept     $dir (restored from $kept)"; return 10
  fi
  # An unfinished run carried in KEEP (stopped on another machine) goes on from its carry.
  local carried=${kept:+$kept.carry}
  if [ -n "$carried" ] && [ -f "$carried/.carried" ] && ! finished "$dir"; then
    local steps
    if [ ! -e "$dir" ]; then
      bash "$root/tools/carry_run.sh" restore "$carried" "$dir" >> "$dir.out" 2>&1 ||
        { echo "FAILED   $dir (cannot restore it from $carried: $(tail -n 1 "$dir.out"))"; return 1; }
    elif steps=$(bash "$root/tools/carry_run.sh" later "$carried" "$dir"); then
      echo "FAILED   $dir (carried in $carried $steps: move $dir away to go on from the carry)"; return 1
    fi
  fi
  if finished "$dir"; then
    # A run that finished while its analysis was cut short (a signal) is analysed now.
    if [ ! -f "$dir/analysis/series.csv" ] && ! "$dustdem" --log-level warn analyze "$dir" >> "$dir.out" 2>&1; then
      echo "FAILED   $dir (kept; analyze): $(tail -n 1 "$dir.out")"; return 1
    fi
    keep_finished "$dir" "$kept" "$carried" || { echo "FAILED   $dir (kept; cannot copy its record to $kept)"; return 1; }
    echo "kept     $dir (reached phi_stop before)"; return 10
  fi
  # A signal while the carry was restored: start nothing.
  [ $stopped -eq 0 ] || { echo "stopped  $dir (signal before it started)"; return 13; }
  # No --log-level warn for compress and resume: run.log gets the console's level, and the
  # "reached phi_stop" line that marks a finished run is an info line.
  if [ -n "$(ls "$dir"/checkpoints/ckpt_*.h5 2>/dev/null)" ]; then
    how=resumed
    "$dustdem" resume "$dir" --threads "$threads" --max-steps "$max_steps" >> "$dir.out" 2>&1 &
  else
    how=started
    # shellcheck disable=SC2086  # the setting's options are words by design
    "$dustdem" compress "$agg" -o "$dir" --material "$material" ${setting_args[$name]} --phi-stop "$phi_stop" \
      --threads "$threads" --max-steps "$max_steps" --force > "$dir.out" 2>&1 &
  fi
  child=$!
  [ $stopped -eq 0 ] || kill -TERM "$child" 2>/dev/null  # a signal before $child was known
  while :; do
    rc=0; wait $child || rc=$?
    kill -0 $child 2>/dev/null || break  # a trap ended the wait, not the run: wait again
  done
  if [ $rc -ne 0 ]; then echo "FAILED   $dir ($how, exit $rc): $(tail -n 1 "$dir.out")"; return 1; fi
  if [ $stopped -eq 1 ]; then
    carry_unfinished "$dir" "$carried" || { echo "FAILED   $dir ($how; signal, checkpoint written, not carried: $(tail -n 1 "$dir.out"))"; return 1; }
    echo "stopped  $dir ($how; signal, checkpoint written${carry_note:+, $carry_note})"; return $([ $how = started ] && echo 13 || echo 14)
  fi
  if ! "$dustdem" --log-level warn analyze "$dir" >> "$dir.out" 2>&1; then
    echo "FAILED   $dir (analyze): $(tail -n 1 "$dir.out")"; return 1
  fi
  if finished "$dir"; then
    keep_finished "$dir" "$kept" "$carried" || { echo "FAILED   $dir (finished; cannot copy its record to $kept)"; return 1; }
    echo "done     $dir ($how, reached phi_stop = $phi_stop, analysed)"; return $([ $how = started ] && echo 11 || echo 12)
  fi
  local limit
  limit=$(sed -n 's/.*\(stopped at the step limit [0-9]*\) (\(phi = [0-9.]*\)).*/\1, \2/p' "$dir/run.log" | tail -n 1)
  carry_unfinished "$dir" "$carried" || { echo "FAILED   $dir ($how; ${limit:-stopped before phi_stop}; not carried: $(tail -n 1 "$dir.out"))"; return 1; }
  echo "stopped  $dir ($how; ${limit:-stopped before phi_stop}; analysed${carry_note:+; $carry_note})"
  return $([ $how = started ] && echo 13 || echo 14)
}

declare -A counts=([10]=0 [11]=0 [12]=0 [13]=0 [14]=0 [1]=0)

# reap: wait for one run to end and count it.
reap() {
  local pid="" rc=0
  wait -n -p pid || rc=$?
  # The wait was ended by a signal (the trap did the rest); bash may then leave pid unset.
  [ -n "${pid:-}" ] || return 0
  # A signal that ends the wait leaves bash's `wait -n -p` naming a job that still runs, with
  # status 128 + signal: not its end (a job that did end is gone, and kill -0 fails).
  if [ $rc -gt 128 ] && kill -0 "$pid" 2>/dev/null; then return 0; fi
  unset "running[$pid]"
  [ -n "${counts[$rc]+x}" ] || rc=1
  counts[$rc]=$((counts[$rc] + 1))
}

# The runs in the order asked for: "NAME SEED" per line.
plan=$(if [ "$order" = settings ]; then
         for name in "${names[@]}"; do for seed in $seeds; do echo "$name $seed"; done; done
       else
         for seed in $seeds; do for name in "${names[@]}"; do echo "$name $seed"; done; done
       fi)
start=$(date +%s)
total=0
while read -r name seed; do
  while [ ${#running[@]} -ge "$jobs" ]; do reap; done
  [ $stop -eq 0 ] || break
  run_one "$name" "$seed" < /dev/null &
  running[$!]="$name $seed"
  [ $stop -eq 0 ] || kill -TERM $! 2>/dev/null || true  # a signal between the start and the line above
  total=$((total + 1))
done <<< "$plan"
while [ ${#running[@]} -gt 0 ]; do reap; done

fin=$((counts[10] + counts[11] + counts[12]))
planned=$(( ${#names[@]} * $(echo $seeds | wc -w) ))
echo "== $me: $total of $planned run(s) in $(( $(date +%s) - start )) s: $fin finished (${counts[10]} kept, $((counts[11] + counts[12])) now)," \
     "$((counts[12] + counts[14])) resumed, $((counts[13] + counts[14])) stopped before phi_stop, ${counts[1]} failed"
[ $stop -eq 0 ] || { echo "$me: stopped by a signal; run the same command again to go on" >&2; exit $stop; }
/usr/bin/python3 "$root/tools/ensemble_pool.py" "$out"
[ "${counts[1]}" -eq 0 ] || exit 1
exit
}
