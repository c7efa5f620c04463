#!/usr/bin/python3
"""Table of P(variant)/P(base) per phi from the runs of tools/convergence.sh (MODEL §10.9 ◆).

P is the block pressure of timeseries.csv averaged over the blocks within 5 % of each phi
(interpolated between the two nearest blocks where none is that close).
The seed-to-seed scatter of the base runs is printed beside it, and each mean ratio carries its
standard error over the seeds: a difference smaller than the noise cannot be resolved.
"""
import argparse
import csv
import os
import statistics
import sys

from seed_statistics import VERDICT_NOTE, verdict  # tools/ is the script's folder

PHIS = (0.05, 0.1, 0.15, 0.2, 0.25, 0.29)
WINDOW = 0.05  # blocks within 5 % of phi are averaged


def block_pressure(run_dir):
    path = os.path.join(run_dir, "timeseries.csv")
    if not os.path.isfile(path):
        sys.exit("convergence_table.py: %s is missing (has the run started?)" % path)
    with open(path, newline="") as f:
        rows = [r for r in csv.DictReader(f)]
    pts = sorted((float(r["phi"]), float(r["P"])) for r in rows if r.get("P"))
    out = {}
    for phi in PHIS:
        near = [p for f, p in pts if abs(f / phi - 1) < WINDOW]
        if near:
            out[phi] = statistics.fmean(near)
            continue
        # Blocks coarser than the window (fast C_v): interpolate between the bracketing two.
        out[phi] = None
        for (f0, p0), (f1, p1) in zip(pts, pts[1:]):
            if f0 <= phi <= f1:
                out[phi] = p0 + (p1 - p0) * (phi - f0) / (f1 - f0)
                break
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("--seeds", required=True)
    ap.add_argument("--other-kn", required=True)
    args = ap.parse_args()
    seeds = args.seeds.split()
    variants = (("half_cv", "C_v halved", 0.10), ("kn_" + args.other_kn, "k_n = " + args.other_kn, 0.10), ("half_dt", "dt halved", 0.02))
    # Each run's timeseries.csv is read once, for every phi at a time.
    pressure = {(s, v): block_pressure(os.path.join(args.out, "seed%s_%s" % (s, v)))
                for s in seeds for v in ["base"] + [v for v, _, _ in variants]}
    base = {s: pressure[(s, "base")] for s in seeds}
    print("| phi | base P [Pa], mean over seeds | seed scatter (max/min − 1) | " +
          " | ".join("%s (bound %g %%): P/P_base per seed → mean ± s.e." % (label, 100 * b) for _, label, b in variants) + " |")
    print("|---" * (3 + len(variants)) + "|")
    worst = {v: 0.0 for v, _, _ in variants}
    worst_se = {v: 0.0 for v, _, _ in variants}
    for phi in PHIS:
        bp = [base[s][phi] for s in seeds if base[s][phi] is not None]
        if not bp:
            continue
        scatter = max(bp) / min(bp) - 1 if min(bp) > 0 else float("nan")
        cells = []
        for v, _, bound in variants:
            ratios = []
            for s in seeds:
                p = pressure[(s, v)][phi]
                if p is not None and base[s][phi]:
                    ratios.append(p / base[s][phi])
            if len(ratios) == 1:
                cells.append("%.3f (one seed: no interval)" % ratios[0])
            elif ratios:
                # Standard error of the mean ratio over seeds: the chaotic run-to-run scatter.
                mean, se, _, word = verdict(ratios, bound)
                worst[v] = max(worst[v], abs(mean - 1))
                worst_se[v] = max(worst_se[v], se)
                cells.append("%s → %.3f ± %.3f, %s" % (" ".join("%.3f" % r for r in ratios), mean, se, word))
            else:
                cells.append("–")
        print("| %.2f | %.4g | %.3f | %s |" % (phi, statistics.fmean(bp), scatter, " | ".join(cells)))
    print()
    for v, label, bound in variants:
        print("%s: largest |mean ratio − 1| = %.3f, largest s.e. %.3f (MODEL §10.9 bound %g)" % (label, worst[v], worst_se[v], bound))
    print(VERDICT_NOTE)


if __name__ == "__main__":
    main()
