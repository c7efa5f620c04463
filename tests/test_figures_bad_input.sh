#!/usr/bin/env bash
# tools/figures.py on bad input (issue 14, item 12): each case below, made from a copy of one
# tiny real run, must end with exit 1 and exactly one line on stderr that names the file (and
# the line and column where there is one), never a Python traceback. One case is not an error:
# a kinetic_pressure.csv whose last row is cut (a run still writing it) loses that row with a
# one-line warning, as `dustdem analyze` does for timeseries.csv, and the figures are drawn.
#   bash tests/test_figures_bad_input.sh DUSTDEM_BINARY FIGURES_PY SCRATCH_DIR
set -euo pipefail
tests_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
dustdem=$1 figures=$2 scratch=$3
rm -rf "$scratch" && mkdir -p "$scratch" && cd "$scratch"
failures=0
fail() { echo "test_figures_bad_input: FAIL: $*" >&2; failures=$((failures + 1)); }
source "$tests_dir/bad_input_helpers.sh"

"$dustdem" --log-level warn aggregate --n 256 --seed 3 -o agg.h5
"$dustdem" --log-level warn compress agg.h5 -o good --material ice --cv 1e-4 --kn 0.1 --phi-stop 0.11 \
  --snapshot-phi 0.04,0.1 --threads 1
"$dustdem" --log-level warn analyze good

# copy NAME: a fresh copy of the good run to damage.
copy() { rm -rf "$1" && cp -r good "$1"; }

# expect_error CASE PATTERN ARGS...: figures.py ARGS exits 1 with one stderr line matching PATTERN.
expect_error() { expect_one_line_error "$figures" "$@"; }

# The undamaged run draws without a word on stderr (so the cases below test the damage only).
/usr/bin/python3 "$figures" good -o figs_good > good.stdout 2> good.stderr || fail "the good run: exit $?: $(tail -3 good.stderr)"
[ ! -s good.stderr ] || fail "the good run wrote to stderr: $(cat good.stderr)"

copy series_cut; cut_mid_row series_cut/analysis/series.csv
expect_error series_cut "series_cut/analysis/series.csv: line [0-9]+ .*cut" series_cut -o figs

copy series_garbage; printf '\x89PNG\r\n\x1a\n\x00\xff\xfe garbage' > series_garbage/analysis/series.csv
expect_error series_garbage "series_garbage/analysis/series.csv: " series_garbage -o figs

copy series_text; printf 'hello\nworld\n' > series_text/analysis/series.csv
expect_error series_text "series_text/analysis/series.csv: no column 'phi'" series_text -o figs

copy series_value; set_field series_value/analysis/series.csv 3 2 0.5x
expect_error series_value "series_value/analysis/series.csv: line 3, column 't_tc': '0.5x' is not a number" series_value -o figs

copy series_fields; sed -i '4s/,[^,]*$//' series_fields/analysis/series.csv
expect_error series_fields "series_fields/analysis/series.csv: line 4 has 13 fields, the header has 14" series_fields -o figs

copy no_dissipation; rm no_dissipation/analysis/dissipation.csv
expect_error no_dissipation "no_dissipation/analysis/dissipation.csv: missing" no_dissipation -o figs

copy empty_analysis; rm -f empty_analysis/analysis/*
expect_error empty_analysis "empty_analysis/analysis/series.csv: missing" empty_analysis -o figs

# A run with a header-only timeseries.csv: analyze accepts it and writes a header-only series.
copy header_only; head -1 good/timeseries.csv > header_only/timeseries.csv
"$dustdem" --log-level warn analyze header_only
expect_error header_only "header_only/analysis/series.csv: no data rows" header_only -o figs

copy kinetic_value; set_field kinetic_value/kinetic_pressure.csv 3 4 nope
expect_error kinetic_value "kinetic_value/kinetic_pressure.csv: line 3, column 'P_kin_box': 'nope' is not a number" kinetic_value -o figs

copy fcum_cut; cut_mid_row fcum_cut/analysis/fcum_all_phi_0.100.csv
expect_error fcum_cut "fcum_cut/analysis/fcum_all_phi_0.100.csv: line [0-9]+ .*cut" fcum_cut -o figs

copy stats_cut; cut_mid_row stats_cut/analysis/snapshot_stats.csv
expect_error stats_cut "stats_cut/analysis/snapshot_stats.csv: line [0-9]+ .*cut" stats_cut -o figs

# An analysis written before the fabric columns (issue 15) existed: named, with what to do.
copy stats_old; cut -d, -f1-14 good/analysis/snapshot_stats.csv > stats_old/analysis/snapshot_stats.csv
expect_error stats_old "stats_old/analysis/snapshot_stats.csv: no column 'fabric_anisotropy' \\(run .dustdem analyze stats_old. again\\)" stats_old -o figs

copy snapshot_garbage; echo "not hdf5" > snapshot_garbage/snapshots/phi_0.040.h5
expect_error snapshot_garbage "snapshot_garbage/snapshots/phi_0.040.h5: " snapshot_garbage -o figs

copy config_field; /usr/bin/python3 -c "import json,sys; c=json.load(open(sys.argv[1])); del c['cv']; json.dump(c, open(sys.argv[1], 'w'))" \
  config_field/config.json
expect_error config_field "config_field/config.json: no field 'cv'" config_field -o figs

copy config_json; printf '{"n": 256,\n  "cv" 1}\n' > config_json/config.json
expect_error config_json "config_json/config.json: line 2, column 8" config_json -o figs

touch a_file
expect_error output_is_file "a_file: exists and is not a directory" good -o a_file

mkdir -p plain_dir
expect_error not_a_run_dir "plain_dir has no config.json" plain_dir -o figs
expect_error run_is_a_file "agg.h5 has no config.json" agg.h5 -o figs
expect_error second_run_bad "no_dissipation/analysis/dissipation.csv: missing" good no_dissipation -o figs

# Not an error: the last row of kinetic_pressure.csv cut (the run still writing it).
copy kinetic_cut; cut_mid_row kinetic_cut/kinetic_pressure.csv
rc=0
/usr/bin/python3 "$figures" kinetic_cut -o figs_kinetic_cut > kinetic_cut.stdout 2> kinetic_cut.stderr || rc=$?
if [ $rc -ne 0 ]; then
  fail "kinetic_cut: exit $rc: $(tail -3 kinetic_cut.stderr)"
elif [ "$(wc -l < kinetic_cut.stderr)" -ne 1 ] || ! grep -qE "kinetic_cut/kinetic_pressure.csv: line [0-9]+ .*left out" kinetic_cut.stderr; then
  fail "kinetic_cut: expected one warning line, got: $(cat kinetic_cut.stderr)"
elif [ ! -s figs_kinetic_cut/pressure.png ] || ! head -1 figs_kinetic_cut/pressure.csv | grep -q P_kin_box; then
  fail "kinetic_cut: pressure figure without P_kin_box"
else
  echo "ok kinetic_cut: $(cat kinetic_cut.stderr)"
fi

[ $failures -eq 0 ] || { echo "test_figures_bad_input: $failures case(s) failed" >&2; exit 1; }
echo "test_figures_bad_input: every bad input gave one line and exit 1"
