# Sourced by the bad-input tests of the Python tools (test_figures_bad_input.sh,
# test_ensemble_pool.sh): how to damage a copy of a file, and the check that a tool given bad
# input ends with exit 1 and exactly one line on stderr that matches, never a traceback.
# The sourcing script defines fail() (which counts failures).

# cut_mid_row FILE: the file without the last 5 bytes, so its last line stops inside a row.
cut_mid_row() { local n; n=$(wc -c < "$1"); head -c $((n - 5)) "$1" > "$1.tmp" && mv "$1.tmp" "$1"; }
# set_field FILE LINE COLUMN VALUE: replace one comma-separated field (1-based line and column).
set_field() {
  awk -F, -v OFS=, -v l="$2" -v c="$3" -v v="$4" 'NR == l { $c = v } { print }' "$1" > "$1.tmp" && mv "$1.tmp" "$1"
}
# expect_one_line_error SCRIPT CASE PATTERN ARGS...: python3 SCRIPT ARGS exits 1 with one
# stderr line matching PATTERN (extended regex).
expect_one_line_error() {
  local script=$1 name=$2 pattern=$3 rc=0
  shift 3
  /usr/bin/python3 "$script" "$@" > "$name.stdout" 2> "$name.stderr" || rc=$?
  if [ $rc -ne 1 ]; then fail "$name: exit $rc, not 1; stderr: $(tail -3 "$name.stderr")"; return; fi
  if grep -q Traceback "$name.stderr"; then fail "$name: traceback: $(tail -3 "$name.stderr")"; return; fi
  if [ "$(wc -l < "$name.stderr")" -ne 1 ]; then fail "$name: stderr is not one line: $(cat "$name.stderr")"; return; fi
  if ! grep -qE -- "$pattern" "$name.stderr"; then fail "$name: message lacks /$pattern/: $(cat "$name.stderr")"; return; fi
  echo "ok $name: $(cat "$name.stderr")"
}
