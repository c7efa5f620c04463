#!/usr/bin/python3
"""Markdown table per filling factor for REPRODUCTION.md, from analysed run directories.

usage: /usr/bin/python3 tools/reproduction_table.py RUN_DIR [MORE_RUN_DIRS...]

Per φ (the time-series block nearest to it, and the snapshot at it): g/g_pred, ⟨Z⟩ and the
law 2 + 9.38 φ^1.62, ⟨F⟩/F_c, P, the kinetic share of P (block average as the run wrote it;
and at the snapshot, from box-frame velocities and from velocities relative to the mean flow of
the box), and the f_cum jump at F ≈ 0 (the fraction of contacts with |F| < 1e-3 F_c).
"""
import csv
import json
import os
import sys

PHIS = (0.01, 0.02, 0.04, 0.1, 0.2, 0.25, 0.3, 0.4, 0.5)


def rows(path):
    with open(path, newline="") as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def main():
    for run in sys.argv[1:]:
        cfg = json.load(open(os.path.join(run, "config.json")))
        series = rows(os.path.join(run, "analysis", "series.csv"))
        snaps = rows(os.path.join(run, "analysis", "snapshot_stats.csv"))
        print("\n**%s**, N = %d, seed %d, C_v = %g, k_n = %g, dt = %g t_c\n"
              % (cfg["material"]["name"], cfg["n"], cfg["seed"], cfg["cv"], cfg["kn"], cfg["dt_tc"]))
        print("| φ | g/g_pred | ⟨Z⟩ | law 2+9.38φ^1.62 | ⟨F⟩/F_c | P [Pa] | P_kin/P | snapshot P_kin/P: box frame → rel. to flow | f_cum jump at F≈0 |")
        print("|---|---|---|---|---|---|---|---|---|")
        top = max(r["phi"] for r in series)
        for phi in PHIS:
            if phi > top * 1.01:
                continue
            r = min(series, key=lambda s: abs(s["phi"] - phi))
            s = min(snaps, key=lambda s: abs(s["phi"] - phi)) if snaps else None
            at = s and abs(s["phi"] - phi) < 0.01 * phi
            jump = "%.3f" % s["force_free_fraction"] if at else "–"
            kin = ("%.3f → %.3f" % (s["P_kin_box"] / (s["P_contact"] + s["P_kin_box"]), s["P_kin"] / (s["P_contact"] + s["P_kin"]))
                   if at and "P_kin" in s else "–")
            print("| %.3f | %.3f | %.3f | %.3f | %.3g | %.4g | %.3f | %s | %s |"
                  % (r["phi"], r["g_over_g_pred"], r["Z"], r["Z_law"], r["F_mean_Fc"], r["P"], r["P_kin"] / r["P"], kin, jump))


if __name__ == "__main__":
    main()
