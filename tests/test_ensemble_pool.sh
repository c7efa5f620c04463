#!/usr/bin/env bash
# tools/ensemble_pool.py on synthetic ensembles with known means and scatter (issue 13, item 4).
# Each fake run directory holds only what the pooler reads (analysis/series.csv and
# analysis/snapshot_stats.csv), built from a formula and per-seed offsets:
#   setting "linear" (checked to 1e-9 relative): with u = ln φ, which the pooler interpolates in
#     linearly, so its interpolation is exact and only rounding is left:
#     P_i = (1 + δ_i) 100 (6 + u),  Z_i = 2.5 + 0.5 (u + 5) + ε_i,  g_over_g_pred_i = (1 + γ_i)(1.5 + 0.1 u)
#   setting "power" (checked to 3e-4): the brief's P_i = (1 + δ_i) 100 φ², where the linear
#     interpolation in u between blocks h ≤ 0.023 apart is off by at most h²/8 · (d²P/du²)/P = h²/2 = 2.7e-4
#   force_free_fraction_i = 0.1 + 0.5 φ_s + κ_i at the snapshots φ_s (1 − 1e-5 i).
# δ = (−0.1, 0, 0.1, 0.2), ε = (−0.2, 0, 0.1, 0.3), γ = (−0.05, 0.05, 0, 0.1), κ = (0.01, −0.02, 0.03, 0).
# The seeds start at slightly different φ and seed 4 stops at 0.25 (the others at 0.3), so n
# drops to 3 above its last block. The expected mean is the offsets' mean and the expected
# s.e. their sample standard deviation / sqrt(n), times the formula, over the seeds covering φ.
# Then the bad inputs: one line on stderr naming the file, exit 1, no traceback.
#   bash tests/test_ensemble_pool.sh ENSEMBLE_POOL_PY SCRATCH_DIR
set -euo pipefail
tests_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
pool=$1 scratch=$2
rm -rf "$scratch" && mkdir -p "$scratch" && cd "$scratch"
failures=0
fail() { echo "test_ensemble_pool: FAIL: $*" >&2; failures=$((failures + 1)); }
source "$tests_dir/bad_input_helpers.sh"

# The synthetic ensemble and, in the same script, the check of the pooled CSVs against it.
cat > synthetic.py <<'PY'
import math, statistics, sys
DELTA = (-0.1, 0.0, 0.1, 0.2); EPS = (-0.2, 0.0, 0.1, 0.3); GAMMA = (-0.05, 0.05, 0.0, 0.1); KAPPA = (0.01, -0.02, 0.03, 0.0)
FIRST = (0.0100, 0.0102, 0.0098, 0.0101); LAST = (0.30, 0.30, 0.30, 0.25)
SNAPSHOTS = (0.02, 0.04, 0.1, 0.2, 0.25, 0.3)
LAWS = {  # setting: (P, Z, g_over_g_pred) of seed i at φ, tolerance
    "linear": (lambda i, p: (1 + DELTA[i]) * 100 * (6 + math.log(p)),
               lambda i, p: 2.5 + 0.5 * (math.log(p) + 5) + EPS[i],
               lambda i, p: (1 + GAMMA[i]) * (1.5 + 0.1 * math.log(p)), 1e-9),
    "power": (lambda i, p: (1 + DELTA[i]) * 100 * p ** 2,
              lambda i, p: 2.5 + 0.5 * (math.log(p) + 5) + EPS[i],
              lambda i, p: (1 + GAMMA[i]) * (1.5 + 0.1 * math.log(p)), 3e-4),
}


def blocks(i):
    """Seed i's block φ: from FIRST[i], spaced 0.02 + 0.001 i in ln φ, up to LAST[i]."""
    h, out = 0.02 + 0.001 * i, []
    while FIRST[i] * math.exp(len(out) * h) <= LAST[i]:
        out.append(FIRST[i] * math.exp(len(out) * h))
    return out


def ffrac(i, p):
    return 0.1 + 0.5 * p + KAPPA[i]


def write(root):
    import os
    for name, (P, Z, G, _) in LAWS.items():
        for i in range(4):
            d = os.path.join(root, name, "seed_%d" % (i + 1), "analysis")
            os.makedirs(d)
            with open(os.path.join(d, "series.csv"), "w") as f:
                f.write("phi,t_tc,Z,g_over_g_pred,P\n")
                for k, p in enumerate(blocks(i)):
                    f.write("%.17g,%d,%.17g,%.17g,%.17g\n" % (p, k, Z(i, p), G(i, p), P(i, p)))
            with open(os.path.join(d, "snapshot_stats.csv"), "w") as f:
                f.write("phi,n_contacts,force_free_fraction\n")
                for s in SNAPSHOTS:
                    p = s * (1 - 1e-5 * i)
                    if p <= LAST[i]:
                        f.write("%.17g,100,%.17g\n" % (p, ffrac(i, p)))


def read(path):
    with open(path) as f:
        lines = f.read().splitlines()
    header = lines[0].split(",")
    return [dict(zip(header, map(float, l.split(",")))) for l in lines[1:]]


def close(a, b, tol):
    return abs(a - b) <= tol * max(abs(b), 1e-300)


def check(pooled):
    import os
    bad = []
    for name, (P, Z, G, tol) in LAWS.items():
        rows = read(os.path.join(pooled, name + "_pooled.csv"))
        firsts = [blocks(i)[0] for i in range(4)]
        lasts = [blocks(i)[-1] for i in range(4)]
        lo, hi = max(firsts), sorted(lasts)[-2]
        if len(rows) != 50:
            bad.append("%s: %d rows, not 50" % (name, len(rows)))
        if rows[0]["phi"] != lo or rows[-1]["phi"] != hi:
            bad.append("%s: grid %r..%r, not %r..%r" % (name, rows[0]["phi"], rows[-1]["phi"], lo, hi))
        for k, r in enumerate(rows):
            p = r["phi"]
            want = lo * (hi / lo) ** (k / 49)  # evenly spaced in ln φ
            if not close(p, want, 1e-12):
                bad.append("%s: grid point %d is %r, not %r" % (name, k, p, want))
            covering = [i for i in range(4) if firsts[i] <= p <= lasts[i]]
            if r["n"] != len(covering):
                bad.append("%s: phi %g: n = %g, not %d" % (name, p, r["n"], len(covering)))
            for q, law, offsets in (("P", P, DELTA), ("Z", Z, EPS), ("g_over_g_pred", G, GAMMA)):
                mean, se = expected_of(law, offsets, p, covering)
                # The s.e. is checked relative to the mean: an interpolation error e_i of each
                # seed moves it by at most max|e_i| / sqrt(n − 1), which is a fraction of P, not of
                # the s.e. (with tol = 1e-9 only rounding is left, relative to either).
                se_ok = close(r[q + "_se"], se, tol) if tol < 1e-6 else abs(r[q + "_se"] - se) <= 1.5 * tol * abs(mean)
                if not close(r[q + "_mean"], mean, tol) or not se_ok:
                    bad.append("%s: phi %g: %s mean %.12g se %.12g, expected %.12g and %.12g (n = %d)"
                               % (name, p, q, r[q + "_mean"], r[q + "_se"], mean, se, len(covering)))
        snaps = read(os.path.join(pooled, name + "_snapshots_pooled.csv"))
        if [round(s["phi"], 3) for s in snaps] != list(SNAPSHOTS):
            bad.append("%s: snapshots at %r" % (name, [s["phi"] for s in snaps]))
        for s in snaps:
            m = round(s["phi"], 3)
            covering = [i for i in range(4) if m * (1 - 1e-5 * i) <= LAST[i]]
            vals = [ffrac(i, m * (1 - 1e-5 * i)) for i in covering]
            mean, se = statistics.fmean(vals), statistics.stdev(vals) / math.sqrt(len(vals))
            if s["n"] != len(covering) or not close(s["force_free_fraction_mean"], mean, 1e-9) \
                    or not close(s["force_free_fraction_se"], se, 1e-9):
                bad.append("%s: snapshot %g: n %g mean %.12g se %.12g, expected %d, %.12g, %.12g"
                           % (name, m, s["n"], s["force_free_fraction_mean"], s["force_free_fraction_se"], len(covering), mean, se))
    return bad


def expected_of(law, offsets, p, covering):
    """Mean and s.e. over the covering seeds of law(i, p), from the offsets: each law is
    a + b·offset at fixed φ, so mean = a + b·mean(offsets) and s.e. = |b| stdev(offsets)/sqrt(n)."""
    # a and b from two seeds with different offsets (law evaluated, not the pooler's numbers).
    i0, i1 = 0, 3
    b = (law(i1, p) - law(i0, p)) / (offsets[i1] - offsets[i0])
    a = law(i0, p) - b * offsets[i0]
    o = [offsets[i] for i in covering]
    return a + b * statistics.fmean(o), abs(b) * statistics.stdev(o) / math.sqrt(len(o))


if __name__ == "__main__":
    if sys.argv[1] == "write":
        write(sys.argv[2])
    else:
        problems = check(sys.argv[2])
        for line in problems[:20]:
            print(line)
        sys.exit(1 if problems else 0)
PY

/usr/bin/python3 synthetic.py write ens
/usr/bin/python3 "$pool" ens > pool.stdout 2> pool.stderr || fail "pooling the synthetic ensemble: exit $?: $(tail -3 pool.stderr)"
[ ! -s pool.stderr ] || fail "the synthetic ensemble wrote to stderr: $(cat pool.stderr)"
if /usr/bin/python3 synthetic.py check ens/pooled > check.log 2>&1; then
  echo "ok pooled means, s.e. and n match the offsets (linear: 1e-9, power: 3e-4)"
else
  fail "pooled values: $(head -5 check.log)"
fi
for name in linear power; do
  for ext in png pdf; do [ -s "ens/pooled/${name}_band.$ext" ] || fail "ens/pooled/${name}_band.$ext missing or empty"; done
done
# -o elsewhere
/usr/bin/python3 "$pool" ens -o elsewhere > /dev/null 2>&1 && [ -s elsewhere/linear_pooled.csv ] || fail "-o elsewhere wrote nothing"

# copy NAME: a fresh copy of the synthetic ensemble to damage.
copy() { rm -rf "$1" && cp -r ens "$1" && rm -rf "$1/pooled"; }
# expect_error CASE PATTERN ARGS...: the pooler exits 1 with one stderr line matching PATTERN.
expect_error() { expect_one_line_error "$pool" "$@"; }

copy no_analysis; rm -r no_analysis/linear/seed_2/analysis
expect_error no_analysis "no_analysis/linear/seed_2/analysis/series.csv: missing \(run .dustdem analyze" no_analysis

copy series_cut; cut_mid_row series_cut/linear/seed_3/analysis/series.csv
expect_error series_cut "series_cut/linear/seed_3/analysis/series.csv: line [0-9]+ is cut off" series_cut

copy stats_cut; cut_mid_row stats_cut/power/seed_1/analysis/snapshot_stats.csv
expect_error stats_cut "stats_cut/power/seed_1/analysis/snapshot_stats.csv: line [0-9]+ is cut off" stats_cut

copy series_value; set_field series_value/linear/seed_1/analysis/series.csv 3 5 12x
expect_error series_value "series_value/linear/seed_1/analysis/series.csv: line 3, column 'P': '12x' is not a number" series_value

copy series_fields; sed -i '4s/,[^,]*$//' series_fields/linear/seed_1/analysis/series.csv
expect_error series_fields "series_fields/linear/seed_1/analysis/series.csv: line 4 has 4 fields, the header has 5" series_fields

copy series_column; sed -i '1s/g_over_g_pred/g_ratio/' series_column/linear/seed_4/analysis/series.csv
expect_error series_column "series_column/linear/seed_4/analysis/series.csv: no column 'g_over_g_pred'" series_column

copy stats_column; sed -i '1s/force_free_fraction/ff/' stats_column/linear/seed_4/analysis/snapshot_stats.csv
expect_error stats_column "stats_column/linear/seed_4/analysis/snapshot_stats.csv: no column 'force_free_fraction'" stats_column

copy series_empty; : > series_empty/linear/seed_2/analysis/series.csv
expect_error series_empty "series_empty/linear/seed_2/analysis/series.csv: empty file" series_empty

copy series_binary; printf '\x89PNG\r\n\x1a\n\x00\xff\xfe' > series_binary/linear/seed_2/analysis/series.csv
expect_error series_binary "series_binary/linear/seed_2/analysis/series.csv: not a text file" series_binary

copy phi_order; set_field phi_order/linear/seed_2/analysis/series.csv 5 1 0.001
expect_error phi_order "phi_order/linear/seed_2/analysis/series.csv: line 5, column 'phi': .* does not exceed the row before" phi_order

# No overlap: seed 1 moved to φ > 1, beyond every other seed's last block.
copy no_overlap; awk -F, -v OFS=, 'NR > 1 { $1 = $1 * 100 } { print }' no_overlap/linear/seed_1/analysis/series.csv > t && mv t no_overlap/linear/seed_1/analysis/series.csv
expect_error no_overlap "no_overlap/linear: no phi range covered by two seeds" no_overlap

copy one_seed; rm -r one_seed/linear/seed_2 one_seed/linear/seed_3 one_seed/linear/seed_4
expect_error one_seed "one_seed/linear: 1 seed run\(s\); pooling needs at least two" one_seed

mkdir -p empty_ensemble/notasetting
expect_error no_settings "empty_ensemble: no <setting>/seed_<S>/ run directories" empty_ensemble
expect_error not_a_folder "no_such_folder: not a folder" no_such_folder
touch a_file
expect_error output_is_file "a_file: exists and is not a directory" ens -o a_file

[ $failures -eq 0 ] || { echo "test_ensemble_pool: $failures check(s) failed" >&2; exit 1; }
echo "test_ensemble_pool: pooled means, s.e., n and figures as expected; every bad input gave one line and exit 1"
