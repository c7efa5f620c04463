#!/usr/bin/python3
"""Pool an ensemble of seeds (tools/ensemble.sh): mean and standard error over the seeds per φ.

usage: /usr/bin/python3 tools/ensemble_pool.py OUT [-o OUT/pooled] [--points 50]

OUT holds one folder per setting, each with seed_<S>/ run directories that `dustdem analyze`
has been run on. For each setting it reads every seed's analysis/series.csv (one row per
averaging block) and analysis/snapshot_stats.csv (one row per snapshot) and writes

  <setting>_pooled.csv            phi, n, then mean and s.e. of P, Z, g_over_g_pred per φ
  <setting>_snapshots_pooled.csv  phi, n, mean and s.e. of force_free_fraction per snapshot
  <setting>_band.png/.pdf         P(φ) log-log, <Z>(φ), g/g_pred(φ) and the force-free fraction:
                                  the mean with a ±1 s.e. band and every seed as a thin line

Choices (the blocks of different seeds sit at slightly different φ, since the initial box
depends on the aggregate):
  - grid: `--points` values of φ spaced evenly in ln φ, φ_k = φ_lo (φ_hi/φ_lo)^(k/(points−1)),
    from φ_lo = the largest first-block φ of the seeds (so every seed covers the start) to
    φ_hi = the second largest last-block φ (so at least two seeds, hence a scatter, cover every
    point); a seed that stopped earlier (not finished, or ending a little below the others)
    is left out beyond its last block, and n says how many seeds each point holds.
  - interpolation: linear in ln φ between a seed's two bracketing blocks,
    y(φ) = y_j + (y_{j+1} − y_j) (ln φ − ln φ_j) / (ln φ_{j+1} − ln φ_j); no extrapolation.
  - mean ȳ = (1/n) Σ y_i; standard error s.e. = s / sqrt(n) with the sample standard deviation
    s = sqrt(Σ (y_i − ȳ)² / (n − 1)) over the n seeds at that φ.
  - the force-free fraction (|F| < 1e-3 F_c) is only known at the snapshots: it is pooled per
    snapshot, the rows of the seeds whose φ agree within 1 % forming one snapshot (φ given as
    their mean), without interpolation.
Bad input (a missing analysis, a cut or malformed CSV, fewer than two seeds, no common range)
ends it with one line naming the file or setting, and exit status 1.
"""
import argparse
import math
import os
import re
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# The pooled block quantities: (series.csv column, label, log y axis, y range or None). g/g_pred
# of a single block swings by 10^3 at low phi, where P is near 0: the axis shows [0, 2], where
# the law (1) and its approach can be read.
QUANTITIES = (("P", "P [Pa]", True, None), ("Z", "<Z>", False, None),
              ("g_over_g_pred", "g / g_pred (axis [0, 2])", False, (0.0, 2.0)))
SNAPSHOT_QUANTITY = "force_free_fraction"
SNAPSHOT_TOLERANCE = 0.01  # snapshot rows within 1 % in φ are the same snapshot
SEED_DIR = re.compile(r"seed_(\d+)")


import strict_csv  # noqa: E402  (tools/ is the script's folder)
from strict_csv import InputError  # noqa: E402


def read_csv(path, columns, hint):
    """{column: numpy array} of the given columns of a CSV written whole by `dustdem analyze`."""
    data = strict_csv.read_csv(path, columns, hint=hint)
    return {c: np.array(data[c]) for c in columns}


class Seed:
    """One run directory's pooled inputs."""

    def __init__(self, run_dir, seed):
        self.dir, self.seed = run_dir, seed
        analysis = os.path.join(run_dir, "analysis")
        hint = " (run `dustdem analyze %s`)" % run_dir
        path = os.path.join(analysis, "series.csv")
        self.series = read_csv(path, ("phi",) + tuple(q for q, *_ in QUANTITIES), hint)
        phi = self.series["phi"]
        if len(phi) < 2:
            raise InputError("%s: fewer than 2 data rows (nothing to interpolate)" % path)
        bad = np.flatnonzero(~(phi > 0) | ~np.isfinite(phi))
        if len(bad):
            raise InputError("%s: line %d, column 'phi': %r is not a positive number" % (path, bad[0] + 2, phi[bad[0]]))
        # The box only shrinks, so φ grows from block to block; anything else is not a series.csv.
        bad = np.flatnonzero(np.diff(phi) <= 0)
        if len(bad):
                raise InputError("%s: line %d, column 'phi': %r does not exceed the row before" % (path, bad[0] + 3, phi[bad[0] + 1]))
        self.snapshots = read_csv(os.path.join(analysis, "snapshot_stats.csv"), ("phi", SNAPSHOT_QUANTITY), hint)
        self.snapshots_path = os.path.join(analysis, "snapshot_stats.csv")

    def at(self, quantity, grid):
        """The quantity interpolated linearly in ln φ onto grid; NaN outside this seed's blocks."""
        phi = self.series["phi"]
        y = np.interp(np.log(grid), np.log(phi), self.series[quantity])
        y[(grid < phi[0]) | (grid > phi[-1])] = np.nan
        return y


def mean_se(values):
    """Per column of values [seeds × points] (NaN = the seed does not cover that point):
    n, the mean (1/n) Σ y_i, and s.e. = sqrt(Σ (y_i − mean)² / (n − 1)) / sqrt(n)."""
    n = np.sum(~np.isnan(values), axis=0)
    mean = np.nansum(values, axis=0) / n
    ss = np.nansum((values - mean) ** 2, axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        se = np.where(n > 1, np.sqrt(ss / (n - 1)) / np.sqrt(n), np.nan)
    return n, mean, se


def common_grid(name, seeds, points):
    """The log-spaced φ grid of the module docstring, or an InputError when no φ range is
    covered by two seeds."""
    lo = max(s.series["phi"][0] for s in seeds)
    hi = sorted(s.series["phi"][-1] for s in seeds)[-2]
    if not hi > lo:
        raise InputError("%s: no phi range covered by two seeds (largest first-block phi = %.6g, second largest last-block phi = %.6g)"
                         % (name, lo, hi))
    grid = np.exp(np.linspace(math.log(lo), math.log(hi), points))
    grid[0], grid[-1] = lo, hi  # exactly the blocks' φ, not exp(log(φ)) one ulp off
    return grid


def pool_snapshots(seeds):
    """[(mean φ, [(seed, value)])] per snapshot: the seeds' rows sorted by φ, a new snapshot
    starting where φ exceeds the first φ of the current one by more than SNAPSHOT_TOLERANCE."""
    rows = sorted((phi, s, v) for s in seeds for phi, v in zip(s.snapshots["phi"], s.snapshots[SNAPSHOT_QUANTITY]))
    groups = []
    for phi, s, v in rows:
        if not groups or phi > groups[-1][0] * (1 + SNAPSHOT_TOLERANCE):
            groups.append((phi, []))
        if any(t is s for t, _, _ in groups[-1][1]):
            raise InputError("%s: two snapshots within %g %% in phi near %.6g (cannot tell which to pool)"
                             % (s.snapshots_path, 100 * SNAPSHOT_TOLERANCE, phi))
        groups[-1][1].append((s, phi, v))
    return [(float(np.mean([p for _, p, _ in members])), [(s, v) for s, _, v in members]) for _, members in groups]


def write_csv(path, header, columns):
    try:
        with open(path, "w") as f:
            f.write(",".join(header) + "\n")
            for row in zip(*columns):
                f.write(",".join("%d" % v if isinstance(v, (int, np.integer)) else "%.17g" % v for v in row) + "\n")
    except OSError as e:
        raise InputError("%s: cannot write (%s)" % (path, e.strerror)) from None


def positive(y):
    """y with the values a log axis cannot show (≤ 0) as NaN, so they leave gaps."""
    y = np.array(y, dtype=float)
    y[~(y > 0)] = np.nan
    return y


def seed_dirs(setting_dir):
    """[(seed number, run directory)] of the seed_<S>/ folders of a setting, in name order."""
    try:
        entries = sorted(os.listdir(setting_dir))
    except OSError as e:
        raise InputError("%s: cannot list (%s)" % (setting_dir, e.strerror)) from None
    found = []
    for entry in entries:
        m = SEED_DIR.fullmatch(entry)
        if m and os.path.isdir(os.path.join(setting_dir, entry)):
            found.append((int(m.group(1)), os.path.join(setting_dir, entry)))
    return found


def pool_setting(name, setting_dir, out, points):
    seeds = [Seed(run_dir, number) for number, run_dir in seed_dirs(setting_dir)]
    seeds.sort(key=lambda s: s.seed)
    if len(seeds) < 2:
        raise InputError("%s: %d seed run(s); pooling needs at least two" % (setting_dir, len(seeds)))
    grid = common_grid(setting_dir, seeds, points)

    header, columns, pooled = ["phi", "n"], [grid, None], {}
    for q, *_ in QUANTITIES:
        n, mean, se = mean_se(np.array([s.at(q, grid) for s in seeds]))
        columns[1] = n
        header += [q + "_mean", q + "_se"]
        columns += [mean, se]
        pooled[q] = (mean, se)
    write_csv(os.path.join(out, name + "_pooled.csv"), header, columns)

    snaps = pool_snapshots(seeds)
    snap_phi = np.array([phi for phi, _ in snaps])
    snap_n, snap_mean, snap_se = [], [], []
    for _, members in snaps:
        n, mean, se = mean_se(np.array([[v] for _, v in members]))
        snap_n.append(int(n[0])), snap_mean.append(mean[0]), snap_se.append(se[0])
    write_csv(os.path.join(out, name + "_snapshots_pooled.csv"),
              ["phi", "n", SNAPSHOT_QUANTITY + "_mean", SNAPSHOT_QUANTITY + "_se"], [snap_phi, snap_n, snap_mean, snap_se])

    fewer = np.flatnonzero(columns[1] < len(seeds))
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    for ax, (q, label, log_y, y_range) in zip(axes.flat, QUANTITIES):
        mean, se = pooled[q]
        for i, s in enumerate(seeds):  # one colour per seed in every panel
            keep = (s.series["phi"] >= grid[0]) & (s.series["phi"] <= grid[-1])
            y = s.series[q][keep]
            ax.plot(s.series["phi"][keep], positive(y) if log_y else y, color="C%d" % (i % 10), lw=0.5, alpha=0.7)
        lower, upper = mean - se, mean + se
        if log_y:
            mean, lower, upper = positive(mean), positive(lower), positive(upper)
            ax.set_yscale("log")
        ax.fill_between(grid, lower, upper, color="k", alpha=0.25, lw=0, label="±1 s.e.")
        ax.plot(grid, mean, "k-", lw=1.6, label="mean of %d seeds" % len(seeds))
        if len(fewer):  # beyond here some seed has stopped: the mean is over fewer seeds
            ax.axvline(grid[fewer[0]], color="0.5", ls=":", lw=1, label="fewer seeds beyond (n in the CSV)")
        ax.set_xscale("log")
        if y_range:
            ax.set_ylim(*y_range)
        ax.set_xlabel("filling factor phi")
        ax.set_ylabel(label)
        ax.legend(fontsize=8)
    ax = axes.flat[3]
    for i, s in enumerate(seeds):
        ax.plot(s.snapshots["phi"], s.snapshots[SNAPSHOT_QUANTITY], "o-", color="C%d" % (i % 10), ms=3, lw=0.5, alpha=0.7)
    if len(snap_phi):
        ax.errorbar(snap_phi, snap_mean, yerr=snap_se, fmt="ks-", ms=4, capsize=3, label="mean ± 1 s.e. per snapshot")
        ax.legend(fontsize=8)
    ax.set_xscale("log")
    ax.set_xlabel("filling factor phi")
    ax.set_ylabel("force-free fraction (|F| < 1e-3 F_c)")
    fig.suptitle("%s: %d seeds (%s); thin lines: each seed" % (name, len(seeds), " ".join(str(s.seed) for s in seeds)))
    fig.tight_layout()
    for ext in ("png", "pdf"):
        path = os.path.join(out, name + "_band." + ext)
        try:
            fig.savefig(path, dpi=110)
        except OSError as e:
            raise InputError("%s: cannot write (%s)" % (path, e.strerror)) from None
    plt.close(fig)
    print("ensemble_pool.py: %s: %d seeds, phi %.4g..%.4g -> %s" % (name, len(seeds), grid[0], grid[-1],
                                                                    os.path.join(out, name + "_pooled.csv")))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("ensemble", help="the -o folder of tools/ensemble.sh")
    ap.add_argument("-o", "--output", help="where the pooled files go (default ENSEMBLE/pooled)")
    ap.add_argument("--points", type=int, default=50, help="points of the common φ grid (default 50)")
    args = ap.parse_args()
    if args.points < 2:
        raise InputError("--points must be at least 2, got %d" % args.points)
    if not os.path.isdir(args.ensemble):
        raise InputError("%s: not a folder" % args.ensemble)
    # A setting is a folder of OUT holding at least one seed_<S>/ folder.
    settings = []
    for entry in sorted(os.listdir(args.ensemble)):
        path = os.path.join(args.ensemble, entry)
        if os.path.isdir(path) and any(SEED_DIR.fullmatch(e) for e in os.listdir(path)):
            settings.append((entry, path))
    if not settings:
        raise InputError("%s: no <setting>/seed_<S>/ run directories" % args.ensemble)
    out = args.output or os.path.join(args.ensemble, "pooled")
    if os.path.exists(out) and not os.path.isdir(out):
        raise InputError("%s: exists and is not a directory" % out)
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        raise InputError("%s: cannot create (%s)" % (out, e.strerror)) from None
    for name, path in settings:
        pool_setting(name, path, out, args.points)


if __name__ == "__main__":
    try:
        main()
    except InputError as e:
        sys.exit("ensemble_pool.py: " + " ".join(str(e).split("\n")))
