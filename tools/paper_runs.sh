#!/usr/bin/env bash
# The 2^14 runs at the paper's settings (docs/reproduction/REPRODUCTION.md, "At the paper's size"),
# started, resumed and carried across working periods and machines.
#
#   bash tools/paper_runs.sh run  RUN [RUN...] [--threads N]
#                                                     # start, or resume (restoring the carried state
#                                                     # on a machine that lacks the run), to phi = 0.3;
#                                                     # at the end carry it, analyse, draw, copy into docs/;
#                                                     # several RUNs: one after the other, each only once
#                                                     # the one before has reached phi = 0.3 (a run stopped
#                                                     # by SIGTERM, or a SIGTERM to this script, ends the
#                                                     # list there)
#   bash tools/paper_runs.sh save RUN                 # carry RUN's state (and its binary) into the tracked folder
#   bash tools/paper_runs.sh list                     # the runs, their settings and where each stands
#   bash tools/paper_runs.sh figures                  # the paper's figures from every finished run together
#                                                     # (the fiducial run first), into docs/.../paper-2p14/figures
#
# Runs live in runs/paper-2p14/RUN (ignored by git), their carried state in
# docs/reproduction/paper-2p14/carry/RUN (tools/carry_run.sh), the finished figures and CSVs in
# docs/reproduction/paper-2p14/RUN. Each run keeps the binary it started with,
# runs/paper-2p14/bin/RUN/dustdem, carried too (carry/bin/RUN): built from the checkout (HEAD) when the
# run starts, for x86-64-v4 (AVX-512), not -march=native, so that it runs, and gives the same
# numbers, on any such machine. dustdem continues a run bit for bit on any thread count, but two
# versions need not give the same bits, so a run's binary is replaced only by a version shown to
# give the same trajectories bit for bit (bin/RUN/COMMIT, the run's history and
# docs/reproduction/REPRODUCTION.md record the switch); a run started later takes the engine of
# its day.
{  # the whole script in one group: bash parses all of it before it runs, so an edit or a
   # checkout of this file while it runs (days, for a paper run) cannot change what it does
set -euo pipefail
shopt -s inherit_errexit  # a failure inside $(...) (a build in `binary`) ends the script too
cd "$(dirname "$0")/.."
root=$PWD

# name       material  C_v    k_n    (N = 2^14, seed 1, dt = 0.1 t_c, phi_stop = 0.3 for all)
runs_table='
glass          glass  3e-7  0.1
ice-fiducial   ice    1e-7  0.01
ice-cv1e-7     ice    1e-7  0.1
ice-cv3e-7     ice    3e-7  0.1
'
work=$root/runs/paper-2p14 docs=$root/docs/reproduction/paper-2p14
carry=$docs/carry arch=x86-64-v4 n=16384 phi_stop=0.3
# For tests only (tests/test_paper_runs.sh): other folders, a tiny N and phi_stop, a given binary.
if [ -n "${PAPER_RUNS_TEST_DIR:-}" ]; then
  work=$PAPER_RUNS_TEST_DIR/runs docs=$PAPER_RUNS_TEST_DIR/docs carry=$PAPER_RUNS_TEST_DIR/docs/carry
  n=${PAPER_RUNS_TEST_N:-64} phi_stop=${PAPER_RUNS_TEST_PHI_STOP:-0.03}
fi

usage() { echo "usage: $0 run RUN [RUN...] [--threads N] | save RUN | list | figures   (RUN: $(echo "$runs_table" | awk 'NF {printf "%s ", $1}'))" >&2; exit 2; }
die() { echo "$0: $*" >&2; exit 1; }
settings() {  # settings RUN: "material cv kn"; empty for an unknown run
  echo "$runs_table" | awk -v r="$1" 'NF && $1 == r {print $2, $3, $4}'
}
newest_step() { bash "$root/tools/carry_run.sh" step "$1"; }  # one definition, in carry_run.sh
first_line() { local text; text=$("$@") || return $?; echo "${text%%$'\n'*}"; }  # no pipe: no SIGPIPE
# A local copy of RUN older than its carry (a stale machine, or a run with no checkpoint yet) is
# neither resumed nor drawn: stop with what to do. Call in $work.
refuse_stale() {
  local steps
  [ -f "$carry/$1/config.json" ] && [ -e "$1" ] || return 0
  if steps=$(bash "$root/tools/carry_run.sh" later "$carry/$1" "$1"); then
    die "the carried $1 is later than $work/$1 (carried $steps): move $work/$1 and $work/bin/$1 away and run again"
  fi
}

# binary RUN: RUN's binary, runs/paper-2p14/bin/RUN/dustdem: the one there, else the carried one,
# else (for a run not started anywhere) one built for $arch from the checkout's last commit (HEAD,
# exported with git archive: uncommitted edits never reach a run). A run restored from the carry
# takes the carried binary: a different local one is refused.
binary() {
  local run=$1 dir=$work/bin/$1 head src
  if [ -x "$dir/dustdem" ] && [ ! -e "$work/$run" ] && [ -x "$carry/bin/$run/dustdem" ] && ! cmp -s "$dir/dustdem" "$carry/bin/$run/dustdem"; then
    die "$dir/dustdem differs from the carried $carry/bin/$run/dustdem, and $run comes from the carry: move $dir away and run again"
  fi
  if [ ! -x "$dir/dustdem" ]; then
    mkdir -p "$dir"
    if [ -x "$carry/bin/$run/dustdem" ]; then
      cp -p "$carry/bin/$run/dustdem" "$dir/dustdem.tmp" && cp -p "$carry/bin/$run/COMMIT" "$dir/COMMIT" || die "$carry/bin/$run: cannot copy its dustdem and COMMIT"
    elif [ -e "$work/$run" ] || [ -e "$carry/$run" ]; then
      die "$run has no binary ($dir/dustdem, $carry/bin/$run/dustdem): a run goes on only with the binary it started with (a carry made before each run had its own keeps it in $carry/bin/dustdem: copy that and its COMMIT into $carry/bin/$run/)"
    elif [ -n "${PAPER_RUNS_TEST_BINARY:-}" ]; then
      cp "$PAPER_RUNS_TEST_BINARY" "$dir/dustdem.tmp" && echo "test binary $PAPER_RUNS_TEST_BINARY" > "$dir/COMMIT"
    else
      head=$(git -C "$root" rev-parse --short=12 HEAD) || die "$root: not a git checkout: cannot build a binary for the new run $run"
      src=$root/build-paper/src-$head
      mkdir -p "$root/build-paper"
      (  # one build at a time: two lists may start runs at once
        flock 9
        if [ ! -f "$src/CMakeLists.txt" ]; then
          rm -rf "$src.tmp" && mkdir -p "$src.tmp" && git -C "$root" archive HEAD | tar -x -C "$src.tmp" && mv "$src.tmp" "$src"
        fi
        cmake -S "$src" -B "$src/build" -DCMAKE_BUILD_TYPE=Release -DDUSTDEM_NATIVE=OFF -DDUSTDEM_ARCH=$arch > /dev/null &&
          cmake --build "$src/build" -j"$(nproc)" --target dustdem > /dev/null
      ) 9> "$root/build-paper/.lock" || die "building dustdem at commit $head for $run failed (in $src/build)"
      cp "$src/build/dustdem" "$dir/dustdem.tmp"
      echo "dustdem $("$dir/dustdem.tmp" --version), commit $head, built $(date -u +%FT%TZ) with $(g++ --version | head -1): -DDUSTDEM_NATIVE=OFF -DDUSTDEM_ARCH=$arch" > "$dir/COMMIT"
    fi
    mv "$dir/dustdem.tmp" "$dir/dustdem"
  fi
  "$dir/dustdem" --version > /dev/null || die "$dir/dustdem does not run on this machine (it needs $arch: AVX-512); see docs/reproduction/REPRODUCTION.md"
  echo "$dir/dustdem"
}

save() {  # save RUN: the run's state, and its binary if the carried one differs
  bash "$root/tools/carry_run.sh" save "$work/$1" "$carry/$1"
  mkdir -p "$carry/bin/$1"
  if ! cmp -s "$work/bin/$1/dustdem" "$carry/bin/$1/dustdem"; then
    cp -p "$work/bin/$1/dustdem" "$carry/bin/$1/dustdem.tmp" && mv "$carry/bin/$1/dustdem.tmp" "$carry/bin/$1/dustdem"
  fi
  cp -p "$work/bin/$1/COMMIT" "$carry/bin/$1/COMMIT"
}

# run_one RUN THREADS: start or resume RUN to phi_stop; once it is there carry it, analyse, draw
# and copy the figures and CSVs into docs/. Sets $dustdem and $state (the first line of RUN's
# dustdem status after the run). Leaves the shell in $work.
run_one() {
  local name=$1 threads=$2 row material cv kn agg
  row=$(settings "$name")
  [ -n "$row" ] || { echo "$0: unknown run '$name'" >&2; usage; }
  read -r material cv kn <<< "$row"
  dustdem=$(binary "$name")
  [ -z "${stopped:-}" ] || return 0  # signalled while its binary was being built: start nothing
  mkdir -p "$work" && cd "$work"
  if [ -f "$carry/$name/config.json" ] && [ ! -e "$name" ]; then
    bash "$root/tools/carry_run.sh" restore "$carry/$name" "$name"
  fi
  refuse_stale "$name"
  if [ -e "$name" ] && [ ! -f "$name/config.json" ]; then
    die "$work/$name exists but holds no run (no config.json): move it away"
  fi
  if [ -f "$name/config.json" ]; then
    state=$(first_line "$dustdem" status "$name")
    [[ $state == *": finished"* ]] || nice -n 10 "$dustdem" resume "$name" --threads "$threads"
  else
    agg=agg_${material}_${n}_seed1.h5
    [ -f "$agg" ] || "$dustdem" aggregate --n "$n" --seed 1 --material "$material" -o "$agg"
    nice -n 10 "$dustdem" compress "$agg" -o "$name" --material "$material" --cv "$cv" --kn "$kn" --phi-stop "$phi_stop" \
      --checkpoint-minutes 10 --threads "$threads"
  fi
  state=$(first_line "$dustdem" status "$name")
  if [[ $state == *": finished"* ]]; then
    save "$name"
    "$dustdem" analyze "$name"
    /usr/bin/python3 "$root/tools/figures.py" "$name" -o "$name/figures"
    mkdir -p "$docs/$name/analysis"
    cp "$name"/figures/* "$name"/timeseries.csv "$name"/kinetic_pressure.csv "$name"/config.json "$docs/$name/"
    cp "$name"/analysis/*.csv "$docs/$name/analysis/"
    echo "$0: $name finished: figures and CSVs in $docs/$name; commit them with $carry/$name"
  fi
}

[ $# -ge 1 ] || usage
cmd=$1; shift
case $cmd in
  list)
    [ $# -eq 0 ] || usage
    echo "$runs_table" | while read -r name material cv kn; do
      [ -n "$name" ] || continue
      status_bin=$work/bin/$name/dustdem  # the run's own: a later version's checkpoints may be newer
      [ -x "$status_bin" ] || status_bin=$carry/bin/$name/dustdem
      [ -x "$status_bin" ] || status_bin=$root/build/dustdem
      where=""
      [ -f "$work/$name/config.json" ] && where="$(first_line "$status_bin" status "$work/$name" || true)"
      [ -f "$carry/$name/config.json" ] && where="${where:+$where; }carried: checkpoint step $(newest_step "$carry/$name")"
      [ -n "$where" ] || where="not started"
      printf '%-13s %-5s C_v %-5s k_n %-5s %s\n' "$name" "$material" "$cv" "$kn" "$where"
    done ;;
  save)
    [ $# -eq 1 ] || usage
    [ -n "$(settings "$1")" ] || { echo "$0: unknown run '$1'" >&2; usage; }
    [ -x "$work/bin/$1/dustdem" ] || die "$work/bin/$1/dustdem: missing: nothing to carry"
    save "$1" ;;
  run)
    names=() threads=$(nproc)
    while [ $# -gt 0 ]; do
      case $1 in
        --threads) [ $# -ge 2 ] && [[ $2 =~ ^[1-9][0-9]*$ ]] || usage; threads=$2; shift 2 ;;
        -*) usage ;;
        *) [ -n "$(settings "$1")" ] || { echo "$0: unknown run '$1'" >&2; usage; }
           [[ " ${names[*]:-} " != *" $1 "* ]] || { echo "$0: run '$1' given twice" >&2; usage; }
           names+=("$1"); shift ;;
      esac
    done
    [ ${#names[@]} -ge 1 ] || usage
    # A SIGTERM or SIGINT to this script (pkill -TERM -f "paper_runs.sh run") starts no later run.
    # The run under way goes on until its dustdem ends: signal that too to stop it now (a Ctrl-C
    # reaches both). Without this, a stop that lands between two runs, or a stop step that reaches
    # phi_stop, would let the next run start unattended.
    stopped=""
    trap 'stopped=yes' TERM INT
    for i in "${!names[@]}"; do
      run_one "${names[$i]}" "$threads"
      [ $((i + 1)) -lt ${#names[@]} ] || break
      if [ -n "$stopped" ]; then
        echo "$0: signalled during ${names[$i]}: not started: ${names[*]:$((i + 1))}"
        break
      elif [[ $state != *": finished"* ]]; then
        echo "$0: ${names[$i]} stopped before phi = $phi_stop: not started: ${names[*]:$((i + 1))}"
        break
      fi
    done ;;
  figures)  # the paper's figures from every finished run on one set of plots, the fiducial run first
    [ $# -eq 0 ] || usage
    mkdir -p "$work" && cd "$work"
    finished=()
    for name in ice-fiducial $(echo "$runs_table" | awk 'NF && $1 != "ice-fiducial" {print $1}'); do  # the table's order
      [ -e "$name" ] || [ -f "$carry/$name/config.json" ] || continue
      dustdem=$(binary "$name")  # each run read by its own
      if [ ! -e "$name" ] && [ -f "$carry/$name/config.json" ]; then  # carried from another machine
        state=$(first_line "$dustdem" status "$carry/$name")
        [[ $state == *": finished"* ]] && bash "$root/tools/carry_run.sh" restore "$carry/$name" "$name"
      fi
      refuse_stale "$name"
      [ -f "$name/config.json" ] || continue
      state=$(first_line "$dustdem" status "$name")
      [[ $state == *": finished"* ]] || continue
      "$dustdem" analyze "$name"  # always: an analysis made before the run finished would be stale
      finished+=("$name")
    done
    [ ${#finished[@]} -gt 0 ] || die "no run has reached phi_stop yet: no figures to draw"
    /usr/bin/python3 "$root/tools/figures.py" "${finished[@]}" -o "$docs/figures"
    echo "$0: the paper's figures from ${finished[*]} in $docs/figures" ;;
  *) usage ;;
esac
exit
}
