#!/usr/bin/python3
"""Compare settings of an ensemble (tools/ensemble.sh) seed by seed: P(variant)/P(base) per φ.

usage: /usr/bin/python3 tools/ensemble_compare.py OUT --variant NAME:BOUND [--variant ...]
                        [--base base] [--phi 0.05,0.1,0.15,0.2,0.25,0.29] [--window 0.05]
                        [-o OUT/pooled]

OUT holds one folder per setting (OUT/<setting>/seed_<S>/, analysed by `dustdem analyze`, as
for tools/ensemble_pool.py). Each variant is compared with the base setting on the seeds both
hold: a variant run starts from the same aggregate as its base run, so the ratio of the two is
taken per seed and its scatter over the seeds is the chaotic run-to-run noise (MODEL §10.9
asks for |P(variant)/P(base) − 1| below a bound: 0.10 for C_v halved and for the other k_n,
0.02 for Δt halved).

Per φ of --phi and per seed, both runs (base and variant) are read over the same φ range: the
window [φ(1 − w), φ(1 + w)] (w = --window) cut to the part both runs' blocks cover, so a run
that stopped a little earlier does not bias the ratio. P is the mean of each run's blocks
(analysis/series.csv) in that range — at C_v = 3e-7 some fifty blocks — or, where either run
has none there, each run's value interpolated linearly in ln φ between its two bracketing
blocks. A seed whose runs do not both reach φ is left out there. ⟨Z⟩ and g/g_pred are taken
the same way and compared as differences (g/g_pred can be near 0 at low φ).

Writes <variant>_vs_<base>.csv (phi, n, the mean, s.e. and 95 % half-width of the P ratio, the
verdict, the mean and s.e. of Z(variant) − Z(base) and of g/g_pred(variant) − g/g_pred(base))
and prints the same as a Markdown table. Verdicts: tools/seed_statistics.py. Bad input (a
missing analysis, a malformed CSV or a value that is not finite, a setting that is not there,
two folders for one seed, fewer than two common seeds) ends it with one line naming the file
or setting, and exit status 1.
"""
import argparse
import os
import sys

import numpy as np

import ensemble_pool  # noqa: E402  (tools/ is the script's folder)
from seed_statistics import VERDICT_NOTE, mean_se, verdict  # noqa: E402
from strict_csv import InputError  # noqa: E402

DEFAULT_PHIS = "0.05,0.1,0.15,0.2,0.25,0.29"


QUANTITIES = tuple(q for q, *_ in ensemble_pool.QUANTITIES)  # the block quantities of series.csv


def seeds_of(out, setting):
    path = os.path.join(out, setting)
    if not os.path.isdir(path):
        raise InputError("%s: no such setting folder" % path)
    seeds = {}
    for number, run_dir in ensemble_pool.seed_dirs(path):
        if number in seeds:
            raise InputError("%s: %s and %s are both seed %d" % (path, os.path.basename(seeds[number].dir), os.path.basename(run_dir), number))
        seed = ensemble_pool.Seed(run_dir, number)
        for q in QUANTITIES:
            bad = np.flatnonzero(~np.isfinite(seed.series[q]))
            if len(bad):
                raise InputError("%s: line %d, column '%s': %r is not a finite number"
                                 % (os.path.join(seed.dir, "analysis", "series.csv"), bad[0] + 2, q, seed.series[q][bad[0]]))
        seeds[number] = seed
    return seeds


def values_at(base, variant, phi, window):
    """{quantity: (base value, variant value)} at φ over the range both runs cover (module
    docstring), or None where the two runs do not both reach φ."""
    lo = max(base.series["phi"][0], variant.series["phi"][0])
    hi = min(base.series["phi"][-1], variant.series["phi"][-1])
    if not lo <= phi <= hi:
        return None
    a, b = max(phi * (1 - window), lo), min(phi * (1 + window), hi)
    out = {}
    for q in QUANTITIES:
        pair = []
        for run in (base, variant):
            blocks = run.series["phi"]
            inside = (blocks >= a) & (blocks <= b)
            pair.append(float(np.mean(run.series[q][inside])) if inside.any() else None)
        if None in pair:  # a window narrower than either run's block spacing: interpolate both
            pair = [float(run.at(q, np.array([phi]))[0]) for run in (base, variant)]
        out[q] = tuple(pair)
    return out


def compare(out, base, variant, bound, phis, window, dest):
    base_seeds, variant_seeds = seeds_of(out, base), seeds_of(out, variant)
    common = sorted(set(base_seeds) & set(variant_seeds))
    if len(common) < 2:
        raise InputError("%s vs %s: %d seed(s) in both (%s); a comparison needs at least two"
                         % (variant, base, len(common), " ".join(map(str, common)) or "none"))
    rows = []
    for phi in phis:
        ratio, dz, dg = [], [], []
        for s in common:
            b = base_seeds[s]
            values = values_at(b, variant_seeds[s], phi, window)
            if values is None:
                continue
            pb, pv = values["P"]
            if not pb > 0:
                raise InputError("%s: P = %r near phi %g: a ratio needs a positive base pressure"
                                 % (os.path.join(b.dir, "analysis", "series.csv"), pb, phi))
            ratio.append(pv / pb)
            dz.append(values["Z"][1] - values["Z"][0])
            dg.append(values["g_over_g_pred"][1] - values["g_over_g_pred"][0])
        if len(ratio) < 2:
            continue
        mean, se, half, word = verdict(ratio, bound)
        zm, zse = mean_se(dz)
        gm, gse = mean_se(dg)
        rows.append((phi, len(ratio), mean, se, half, word, zm, zse, gm, gse, ratio))
    if not rows:
        raise InputError("%s vs %s: no phi of %s is reached by two common seeds" % (variant, base, ",".join("%g" % p for p in phis)))
    path = os.path.join(dest, "%s_vs_%s.csv" % (variant, base))
    try:
        with open(path, "w") as f:
            f.write("phi,n,P_ratio_mean,P_ratio_se,P_ratio_half95,verdict,Z_diff_mean,Z_diff_se,g_diff_mean,g_diff_se\n")
            for phi, n, mean, se, half, word, zm, zse, gm, gse, _ in rows:
                f.write("%.17g,%d,%.17g,%.17g,%.17g,%s,%.17g,%.17g,%.17g,%.17g\n" % (phi, n, mean, se, half, word, zm, zse, gm, gse))
    except OSError as e:
        raise InputError("%s: cannot write (%s)" % (path, e.strerror)) from None
    print("### %s vs %s (bound %g on |P ratio − 1|; seeds %s)\n" % (variant, base, bound, " ".join(map(str, common))))
    print("| phi | n | P(%s)/P(%s) per seed | mean ± s.e. (95 %% half-width) | verdict | Z(%s) − Z(%s) | g/g_pred: %s − %s |"
          % (variant, base, variant, base, variant, base))
    print("|---|---|---|---|---|---|---|")
    for phi, n, mean, se, half, word, zm, zse, gm, gse, ratio in rows:
        print("| %g | %d | %s | %.3f ± %.3f (±%.3f) | %s | %+.4f ± %.4f | %+.4f ± %.4f |"
              % (phi, n, " ".join("%.3f" % r for r in ratio), mean, se, half, word, zm, zse, gm, gse))
    print("\n" + VERDICT_NOTE + "\n")
    return path


def parse_variant(text):
    name, sep, bound = text.rpartition(":")
    try:
        value = float(bound)
    except ValueError:
        value = float("nan")
    if not sep or not name or not 0 < value < 1:
        raise InputError("--variant %r: expected NAME:BOUND with 0 < BOUND < 1 (e.g. half_cv:0.10)" % text)
    return name, value


def parse_phis(text):
    try:
        phis = [float(p) for p in text.split(",")]
    except ValueError:
        phis = []
    if not phis or not all(0 < p < 1 for p in phis):
        raise InputError("--phi %r: expected comma-separated filling factors in (0, 1)" % text)
    return phis


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("ensemble", help="the -o folder of tools/ensemble.sh")
    ap.add_argument("--base", default="base", help="the setting the others are compared with (default base)")
    ap.add_argument("--variant", action="append", required=True, help="NAME:BOUND, e.g. half_cv:0.10 (repeatable)")
    ap.add_argument("--phi", default=DEFAULT_PHIS, help="filling factors to compare at (default %s)" % DEFAULT_PHIS)
    ap.add_argument("--window", type=float, default=0.05, help="relative φ window of the block mean (default 0.05)")
    ap.add_argument("-o", "--output", help="where the CSVs go (default ENSEMBLE/pooled)")
    args = ap.parse_args()
    variants = [parse_variant(v) for v in args.variant]
    phis = parse_phis(args.phi)
    if not 0 < args.window < 1:
        raise InputError("--window must lie in (0, 1), got %r" % args.window)
    dest = args.output or os.path.join(args.ensemble, "pooled")
    try:
        os.makedirs(dest, exist_ok=True)
    except OSError as e:
        raise InputError("%s: cannot create (%s)" % (dest, e.strerror)) from None
    for name, bound in variants:
        compare(args.ensemble, args.base, name, bound, phis, args.window, dest)


if __name__ == "__main__":
    try:
        main()
    except InputError as e:
        sys.exit("ensemble_compare.py: " + " ".join(str(e).split("\n")))
