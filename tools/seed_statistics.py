"""The statistics of a quantity measured once per seed, shared by tools/convergence_table.py and
tools/ensemble_compare.py: mean, standard error, the 95 % Student-t interval of the mean and the
verdict of a convergence bound (MODEL §10.9)."""
import math

# Two-sided 95 % Student t quantiles t_{0.975}(dof), dof = seeds − 1 (scipy.stats.t.ppf(0.975, dof),
# to 3 decimals). With three seeds the interval is ±4.3 s.e., not ±2. Past 30 degrees of
# freedom the value for 30 is used: slightly wider than the exact one (at most 4.2 %, against 1.960).
T95 = (12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
       2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042)

VERDICT_NOTE = ("verdicts (95 % interval of the mean ratio over seeds, Student t): within = the whole interval inside the bound; "
                "OUTSIDE = the whole interval beyond the bound; not resolved = the interval reaches across the bound "
                "(more seeds or a larger N needed), marked (≠ 1) where it excludes 1 (a real effect, its size not resolved)")


def t95(dof):
    if dof < 1:
        raise ValueError("an interval needs at least two values")
    return T95[min(dof, len(T95)) - 1]


def mean_se(values):
    """(mean, standard error s / sqrt(n)) of a list of at least two values; s is the sample
    standard deviation sqrt(Σ (y − mean)² / (n − 1))."""
    n = len(values)
    if n < 2:
        raise ValueError("a standard error needs at least two values")
    mean = math.fsum(values) / n
    s = math.sqrt(math.fsum((y - mean) ** 2 for y in values) / (n - 1))
    return mean, s / math.sqrt(n)


def verdict(ratios, bound):
    """(mean, s.e., 95 % half-width, verdict) of per-seed ratios against |ratio − 1| < bound:
    within if the whole interval mean ± half lies inside the bound, OUTSIDE if it lies wholly
    beyond it, else not resolved (with "(≠ 1)" where the interval excludes 1)."""
    mean, se = mean_se(ratios)
    half = t95(len(ratios) - 1) * se
    if abs(mean - 1) + half < bound:
        word = "within"
    elif abs(mean - 1) - half >= bound:
        word = "OUTSIDE"
    else:
        word = "not resolved" + (" (≠ 1)" if abs(mean - 1) > half else "")
    return mean, se, half, word
