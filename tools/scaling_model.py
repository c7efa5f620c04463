#!/usr/bin/env python3
"""The performance model of docs/SCALING.md: time per step of the domain decomposition on P
cores (one rank per core) from measured costs, projected to large aggregates.

  t_step = c_p n (1 + g(n))                       compute, own particles and ghosts
         + m a + 72 B g n / bw                    ghost update: m partners, latency a
         + 3 a_c log2 P                           three reductions (rebuild flag, kick sums, contact sums)
         + (t_migrate + t_cuts) / k               the redistribution at every k-th step

n = N/P own particles; g(n) ghosts per own particle (measured on this machine, bench/scaling.sh
and docs/SCALING.md); c_p the compute per particle-step on one core; k steps between rebuilds.
Prints the table of docs/SCALING.md.
  /usr/bin/python3 tools/scaling_model.py
"""
import math

C_P = 5.0e-8          # s per particle-step on one core (2^14: 3.6e-8, 2^16: 6.5e-8 here, start of compression)
C_P_DENSE = 1.8       # factor at phi = 0.3 (bench/RESULTS.md)
G_REF, N_REF, BETA = 0.06, 16384, 0.8   # g(n) = G_REF (n / N_REF)^-BETA, fitted to the 2^18 runs
LATENCY = 3e-6        # s per point-to-point message (on a node ~1 us, InfiniBand 2-5 us)
LATENCY_COLL = 2e-6   # s per level of a reduction tree
BANDWIDTH = 1e10      # B/s per rank
PARTNERS = 26         # bricks around a brick in a 3-D grid
K_REBUILD = 120       # steps between rebuilds (measured with skin 0.3 r1; the default 0.6 rebuilds less often)
BYTES_PARTICLE = 128  # id + 15 doubles (x, v, ω, F, T)
BYTES_GHOST = 72      # 9 doubles: x, v, ω (no orientation since 0.6.0)


def ghosts_per_own(n):
    return G_REF * (n / N_REF) ** (-BETA)


def step_time(N, P, bisected_cuts=True, dense=False):
    n = N / P
    g = ghosts_per_own(n)
    cp = C_P * (C_P_DENSE if dense else 1.0)
    compute = cp * n * (1 + g)
    ghost = min(PARTNERS, P - 1) * LATENCY + BYTES_GHOST * g * n / BANDWIDTH
    reduce = 3 * LATENCY_COLL * math.log2(max(P, 2))
    # Migration: a few per cent of the own particles change rank per rebuild (measured ~1/1000
    # of the particles per rebuild at C_v = 2e-4 on 2^10); say 5 % of n, to up to 26 partners.
    migrate = min(PARTNERS, P - 1) * LATENCY + 0.05 * n * BYTES_PARTICLE / BANDWIDTH
    # The cuts. Bisected (since 0.5.1): 3 levels x ~25 rounds, each a sum over the ranks of one
    # count per cut of the level (at most P int64) and a binary search per cut on the rank's
    # own coordinates (~2 ns for the many groups where it holds none). Gathered (0.5.0): every
    # rank received every particle's scaled coordinates, 24 N bytes.
    rounds = 75  # measured: 51-76 sums in all for BCCA 2^14-2^18 on 8-512 ranks
    cuts = rounds * (LATENCY_COLL * math.log2(max(P, 2)) + 8 * P / BANDWIDTH + 2e-9 * P) if bisected_cuts else (
        24 * N / BANDWIDTH + LATENCY_COLL * math.log2(max(P, 2)))
    return compute + ghost + reduce + (migrate + cuts) / K_REBUILD, compute, g


def main():
    print(f"{'N':>9} {'P':>5} {'own/rank':>9} {'ghosts/own':>10} {'t_step [us]':>11} {'particle-steps/s':>16} {'efficiency':>10}"
          f" {'gathered cuts: eff.':>19}")
    for N in (2 ** 20, 2 ** 24):
        for P in (1, 64, 256, 1024, 4096):
            t, compute, g = step_time(N, P) if P > 1 else (C_P * N, C_P * N, 0.0)
            t_gather = step_time(N, P, bisected_cuts=False)[0] if P > 1 else t
            ideal = C_P * N / P
            print(f"{N:>9} {P:>5} {N // P:>9} {g:>10.3f} {1e6 * t:>11.1f} {N / t:>16.3g} {ideal / t:>10.2f} {ideal / t_gather:>19.2f}")
    days = lambda N, P: 1e14 * (N / 2 ** 20) / (N / step_time(N, P)[0]) / 86400
    print(f"a 2^20 compression at the paper's rate (1e14 particle-steps): {days(2**20, 64):.1f} days on 64 cores, "
          f"{days(2**20, 1024):.2f} days on 1024")


if __name__ == "__main__":
    main()
