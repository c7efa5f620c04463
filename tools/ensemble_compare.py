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

Per φ of --phi and per seed, P is the mean of the seed's blocks (analysis/series.csv) within
--window (relative) of φ — at C_v = 3e-7 some fifty blocks — or, where no block is that close,
the value interpolated linearly in ln φ between the two bracketing blocks; a seed whose blocks
do not reach φ is left out there. ⟨Z⟩ and g/g_pred are taken the same way.

Writes <variant>_vs_<base>.csv (phi, n, the mean, s.e. and 95 % half-width of the P ratio, the
verdict, the mean and s.e. of Z(variant) − Z(base) and of the g/g_pred ratio) and prints the
same as a Markdown table. Verdicts: tools/seed_statistics.py. Bad input (a missing analysis,
a malformed CSV, a setting that is not there, fewer than two common seeds) ends it with one
line naming the file or setting, and exit status 1.
"""
import argparse
import math
import os
import sys

import numpy as np

import ensemble_pool  # noqa: E402  (tools/ is the script's folder)
from seed_statistics import VERDICT_NOTE, mean_se, verdict  # noqa: E402
from strict_csv import InputError  # noqa: E402

DEFAULT_PHIS = "0.05,0.1,0.15,0.2,0.25,0.29"


def seeds_of(out, setting):
    path = os.path.join(out, setting)
    if not os.path.isdir(path):
        raise InputError("%s: no such setting folder" % path)
    seeds = {}
    for entry in sorted(os.listdir(path)):
        m = ensemble_pool.SEED_DIR.fullmatch(entry)
        if m and os.path.isdir(os.path.join(path, entry)):
            seeds[int(m.group(1))] = ensemble_pool.Seed(os.path.join(path, entry), int(m.group(1)))
    return seeds


def value_at(seed, quantity, phi, window):
    """The seed's quantity at φ: the mean of its blocks within `window` of φ, else the value
    interpolated in ln φ; NaN where its blocks do not reach φ."""
    blocks = seed.series["phi"]
    near = np.abs(blocks / phi - 1) < window
    if near.any():
        return float(np.mean(seed.series[quantity][near]))
    return float(seed.at(quantity, np.array([phi]))[0])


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
            b, v = base_seeds[s], variant_seeds[s]
            pb, pv = value_at(b, "P", phi, window), value_at(v, "P", phi, window)
            if math.isnan(pb) or math.isnan(pv):
                continue
            if not pb > 0:
                raise InputError("%s: P = %r near phi %g: a ratio needs a positive base pressure"
                                 % (os.path.join(b.dir, "analysis", "series.csv"), pb, phi))
            ratio.append(pv / pb)
            dz.append(value_at(v, "Z", phi, window) - value_at(b, "Z", phi, window))
            dg.append(value_at(v, "g_over_g_pred", phi, window) / value_at(b, "g_over_g_pred", phi, window))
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
            f.write("phi,n,P_ratio_mean,P_ratio_se,P_ratio_half95,verdict,Z_diff_mean,Z_diff_se,g_ratio_mean,g_ratio_se\n")
            for phi, n, mean, se, half, word, zm, zse, gm, gse, _ in rows:
                f.write("%.17g,%d,%.17g,%.17g,%.17g,%s,%.17g,%.17g,%.17g,%.17g\n" % (phi, n, mean, se, half, word, zm, zse, gm, gse))
    except OSError as e:
        raise InputError("%s: cannot write (%s)" % (path, e.strerror)) from None
    print("### %s vs %s (bound %g on |P ratio − 1|; seeds %s)\n" % (variant, base, bound, " ".join(map(str, common))))
    print("| phi | n | P(%s)/P(%s) per seed | mean ± s.e. (95 %% half-width) | verdict | Z(%s) − Z(%s) | g/g_pred ratio |"
          % (variant, base, variant, base))
    print("|---|---|---|---|---|---|---|")
    for phi, n, mean, se, half, word, zm, zse, gm, gse, ratio in rows:
        print("| %g | %d | %s | %.3f ± %.3f (±%.3f) | %s | %+.4f ± %.4f | %.4f ± %.4f |"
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
