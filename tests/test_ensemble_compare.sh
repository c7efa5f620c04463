#!/usr/bin/env bash
# tools/ensemble_compare.py on a synthetic ensemble with known per-seed ratios (issue 13, item 3:
# the convergence checks from an ensemble). Four seeds of a setting "base" with
#   P_i(φ) = (1 + δ_i) 100 φ²,  Z_i = 2 + 5 φ + ε_i,  g_over_g_pred_i = 1 + 0.1 φ,
# blocks evenly spaced by 0.02 in ln φ from 0.04 (seed 4 stops at 0.2, the others at 0.3), and
# four variants on the same blocks, each seed's P multiplied by (1 + ρ_i), Z shifted by ζ_i and
# g/g_pred by γ_i:
#   close: ρ = ( 0.01, −0.01,  0.02,  0.00)  → mean 1.005, s.e. 0.00645, 95 % ±0.0205: within 0.10
#          (and its seed 1 stops early, at φ = 0.275: out of the comparison above its last block)
#   noisy: ρ = (−0.20,  0.20,  0.10, −0.10)  → mean 1.000, s.e. 0.0913,  95 % ±0.291:  not resolved
#   far:   ρ = ( 0.30,  0.35,  0.25,  0.30)  → mean 1.300, s.e. 0.0204,  95 % ±0.065:  OUTSIDE
#   near:  ρ = ( 0.04,  0.05,  0.06,  0.05)  → mean 1.050, s.e. 0.0041,  95 % ±0.013 against
#          the bound 0.06: not resolved (≠ 1) — the interval excludes 1 and reaches across the bound
# (t_{0.975}(3) = 3.182, t(2) = 4.303, t(1) = 12.706). Because the blocks are the same, each
# block-window mean of the variant is (1 + ρ_i) times the base's: the ratios are exact to
# rounding, and the expected values below are computed here from ρ, not by the tool.
# A call at φ = 0.27 checks that a seed whose variant stopped inside the window is compared over
# the range both runs cover (its ratio exactly 1 + ρ_1, not biased by the base's extra blocks);
# one with a window narrower than the blocks' spacing takes the ln φ interpolation.
# Then the bad inputs: one line on stderr naming the file or setting, exit 1, no traceback.
#   bash tests/test_ensemble_compare.sh ENSEMBLE_COMPARE_PY SCRATCH_DIR
set -euo pipefail
tests_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
compare=$1 scratch=$2
rm -rf "$scratch" && mkdir -p "$scratch" && cd "$scratch"
failures=0
fail() { echo "test_ensemble_compare: FAIL: $*" >&2; failures=$((failures + 1)); }
source "$tests_dir/bad_input_helpers.sh"

cat > synthetic.py <<'PY'
import math, os, statistics, sys
DELTA = (-0.1, 0.0, 0.1, 0.2); EPS = (0.0, 0.1, -0.1, 0.05)
VARIANTS = {  # ρ (P), ζ (Z), γ (g/g_pred), bound, verdict
    "close": ((0.01, -0.01, 0.02, 0.0), (0.01, 0.02, 0.0, 0.01), (0.0, 0.01, -0.01, 0.02), 0.10, "within"),
    "noisy": ((-0.2, 0.2, 0.1, -0.1), (0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0), 0.10, "not resolved"),
    "far": ((0.3, 0.35, 0.25, 0.3), (-0.1, -0.2, -0.1, -0.3), (0.1, 0.1, 0.2, 0.1), 0.10, "OUTSIDE"),
    "near": ((0.04, 0.05, 0.06, 0.05), (0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0), 0.06, "not resolved (≠ 1)")}
LAST = {"base": (0.3, 0.3, 0.3, 0.2), "close": (0.275, 0.3, 0.3, 0.2)}
T95 = {1: 12.706, 2: 4.303, 3: 3.182}  # two-sided 95 % Student t quantiles (published tables)


def blocks(i, name="base"):
    last, out = LAST.get(name, LAST["base"])[i], []
    while 0.04 * math.exp(0.02 * len(out)) <= last:
        out.append(0.04 * math.exp(0.02 * len(out)))
    return out


def write(root):
    for name, (rho, zeta, gamma, _, _) in [("base", ((0,) * 4, (0,) * 4, (0,) * 4, 0, None))] + list(VARIANTS.items()):
        for i in range(4):
            d = os.path.join(root, name, "seed_%d" % (i + 1), "analysis")
            os.makedirs(d)
            with open(os.path.join(d, "series.csv"), "w") as f:
                f.write("phi,Z,g_over_g_pred,P\n")
                for p in blocks(i, name):
                    f.write("%.17g,%.17g,%.17g,%.17g\n" % (p, 2 + 5 * p + EPS[i] + zeta[i], 1 + 0.1 * p + gamma[i],
                                                          (1 + rho[i]) * (1 + DELTA[i]) * 100 * p * p))
            with open(os.path.join(d, "snapshot_stats.csv"), "w") as f:
                f.write("phi,force_free_fraction\n0.1,0.3\n")


def stats(values):
    return statistics.fmean(values), statistics.stdev(values) / math.sqrt(len(values))


def check(pooled):
    bad = []
    for name, (rho, zeta, gamma, bound, word) in VARIANTS.items():
        with open(os.path.join(pooled, name + "_vs_base.csv")) as f:
            lines = f.read().splitlines()
        rows = [dict(zip(lines[0].split(","), l.split(","))) for l in lines[1:]]
        if [float(r["phi"]) for r in rows] != [0.05, 0.1, 0.15, 0.2, 0.25, 0.29]:
            bad.append("%s: phi column %r" % (name, [r["phi"] for r in rows]))
        for r in rows:
            phi = float(r["phi"])
            seeds = [i for i in range(4) if min(blocks(i)[-1], blocks(i, name)[-1]) >= phi]  # both runs reach φ
            mean, se = stats([1 + rho[i] for i in seeds])
            want = {"n": len(seeds), "P_ratio_mean": mean, "P_ratio_se": se, "P_ratio_half95": T95[len(seeds) - 1] * se}
            want["Z_diff_mean"], want["Z_diff_se"] = stats([zeta[i] for i in seeds])
            want["g_diff_mean"], want["g_diff_se"] = stats([gamma[i] for i in seeds])
            for k, v in want.items():
                if abs(float(r[k]) - v) > 1e-9 * max(1.0, abs(v)):
                    bad.append("%s phi %g: %s = %s, expected %.12g" % (name, phi, k, r[k], v))
            # The verdict as the module docstring of tools/seed_statistics.py defines it; at φ = 0.1
            # (four seeds) each variant shows the one it was made for.
            half, off = T95[len(seeds) - 1] * se, abs(mean - 1)
            expect = ("within" if off + half < bound else "OUTSIDE" if off - half >= bound
                      else "not resolved (≠ 1)" if off > half else "not resolved")
            if phi == 0.1 and expect != word:
                bad.append("%s: the synthetic ρ give %r at phi 0.1, not %r (test set-up)" % (name, expect, word))
            if r["verdict"] != expect:
                bad.append("%s phi %g: verdict %r, expected %r" % (name, phi, r["verdict"], expect))
    return bad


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
variants=(--variant close:0.10 --variant noisy:0.10 --variant far:0.10 --variant near:0.06)
/usr/bin/python3 "$compare" ens "${variants[@]}" > compare.stdout 2> compare.stderr || fail "comparing: exit $?: $(tail -3 compare.stderr)"
[ ! -s compare.stderr ] || fail "the comparison wrote to stderr: $(cat compare.stderr)"
if /usr/bin/python3 synthetic.py check ens/pooled > check.log 2>&1; then
  echo "ok ratio means, s.e., 95 % half-widths, n, Z differences and verdicts match rho (1e-9)"
else
  fail "compared values: $(head -5 check.log)"
fi
grep -q "^| 0.1 | 4 | 1.300 1.350 1.250 1.300 | 1.300 ± 0.020 (±0.065) | OUTSIDE |" compare.stdout ||
  fail "the Markdown row of far at phi 0.1 is not as expected: $(grep '^| 0.1 ' compare.stdout | tail -1)"

# A seed whose variant stopped inside the window (close, seed 1, at 0.275; the window at 0.27
# reaches 0.2835, the base has blocks to 0.2784 in it): both runs are read over [0.2565, 0.2729],
# so its ratio is exactly 1.01 (each run over its own blocks would give 0.989).
/usr/bin/python3 "$compare" ens --variant close:0.10 --phi 0.27 -o early > early.stdout 2>&1 || fail "early stop: exit $?: $(tail -2 early.stdout)"
grep -q "^| 0.27 | 3 | 1.010 0.990 1.020 | 1.007 ± 0.009" early.stdout || fail "early stop: $(grep '^| 0.27' early.stdout)"
/usr/bin/python3 - early/close_vs_base.csv <<'PY' || fail "early stop: the ratio of seed 1 is biased: $(tail -1 early/close_vs_base.csv)"
import sys
row = dict(zip(*[l.split(",") for l in open(sys.argv[1]).read().splitlines()]))
mean = (1.01 + 0.99 + 1.02) / 3
sys.exit(0 if abs(float(row["P_ratio_mean"]) - mean) < 1e-12 else 1)
PY

# A window narrower than the block spacing: the value interpolated in ln φ between blocks. P ∝ φ²
# is not linear in ln φ, but both runs interpolate between the same blocks, so the ratio is still
# exactly 1 + ρ_i.
/usr/bin/python3 "$compare" ens --variant far:0.10 --window 0.001 --phi 0.123 -o narrow > narrow.stdout 2>&1 ||
  fail "narrow window: exit $?: $(tail -2 narrow.stdout)"
awk -F, 'NR == 2 && $1 == 0.123 && $2 == 4 && ($3 - 1.3) ^ 2 < 1e-24 { ok = 1 } END { exit !ok }' narrow/far_vs_base.csv ||
  fail "narrow window: $(tail -1 narrow/far_vs_base.csv)"

copy() { rm -rf "$1" && cp -r ens "$1" && rm -rf "$1/pooled"; }
expect_error() { expect_one_line_error "$compare" "$@"; }

expect_error no_setting "ens/missing: no such setting folder" ens --variant missing:0.1
expect_error bad_variant "--variant 'half_cv': expected NAME:BOUND with 0 < BOUND < 1" ens --variant half_cv
expect_error bad_bound "--variant 'far:2': expected NAME:BOUND" ens --variant far:2
expect_error bad_phi "--phi '0.1,x': expected comma-separated filling factors in \(0, 1\)" ens --variant far:0.1 --phi 0.1,x
expect_error bad_window "--window must lie in \(0, 1\), got 0.0" ens --variant far:0.1 --window 0
copy one_common; rm -r one_common/far/seed_2 one_common/far/seed_3 one_common/far/seed_4
expect_error one_common "far vs base: 1 seed\(s\) in both \(1\); a comparison needs at least two" one_common --variant far:0.1
copy cut; cut_mid_row cut/far/seed_3/analysis/series.csv
expect_error cut "cut/far/seed_3/analysis/series.csv: line [0-9]+ is cut off" cut --variant far:0.1
copy no_analysis; rm -r no_analysis/base/seed_1/analysis
expect_error no_analysis "no_analysis/base/seed_1/analysis/series.csv: missing" no_analysis --variant far:0.1
copy not_finite; set_field not_finite/far/seed_2/analysis/series.csv 5 2 nan
expect_error not_finite "not_finite/far/seed_2/analysis/series.csv: line 5, column 'Z': nan is not a finite number" not_finite --variant far:0.1
copy two_folders; cp -r two_folders/far/seed_2 two_folders/far/seed_02
expect_error two_folders "two_folders/far: seed_02 and seed_2 are both seed 2" two_folders --variant far:0.1
copy negative; set_field negative/base/seed_1/analysis/series.csv 2 4 -500
expect_error negative "negative/base/seed_1/analysis/series.csv: P = .* near phi 0.05: a ratio needs a positive base pressure" negative --variant far:0.1 --window 0.5
expect_error unreached "far vs base: no phi of 0.9 is reached by two common seeds" ens --variant far:0.1 --phi 0.9

[ $failures -eq 0 ] || { echo "test_ensemble_compare: $failures check(s) failed" >&2; exit 1; }
echo "test_ensemble_compare: ratios, intervals and verdicts as expected; every bad input gave one line and exit 1"
