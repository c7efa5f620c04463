#!/usr/bin/python3
"""Figures of the target paper from dustdem run directories (after `dustdem analyze`).

usage: /usr/bin/python3 tools/figures.py RUN_DIR [MORE_RUN_DIRS...] -o FIGDIR

Writes PNG and PDF of each figure and, beside each, the CSV of the data it shows.
Bad input (a file missing, cut or not what dustdem writes) ends it with one line naming the
file, and the line and column where there is one, and exit status 1.
"""
import argparse
import csv
import json
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

try:
    import h5py  # noqa: E402
except ImportError:  # snapshots of the box need h5py; the other figures do not
    h5py = None


from strict_csv import InputError, read_csv, read_text, warn  # noqa: E402  (tools/ is the script's folder)


def read_json_field(config, path, keys, kind):
    """config[k1][k2]... of type kind, or an InputError naming the field."""
    value = config
    for k in keys:
        if not isinstance(value, dict) or k not in value:
            raise InputError("%s: no field %r" % (path, ".".join(keys)))
        value = value[k]
    if not isinstance(value, kind) or isinstance(value, bool):
        what = kind.__name__ if isinstance(kind, type) else "number"
        raise InputError("%s: field %r is %r, not a %s" % (path, ".".join(keys), value, what))
    return value


def read_snapshot(path):
    """Positions, L and r1 of a snapshot (needs h5py); an unreadable file or a missing dataset is
    an InputError."""
    try:
        with h5py.File(path, "r") as f:
            pos = f["particles/position"][...]
            L = float(f.attrs["L"])
            r1 = float(f.attrs["r1"])
    except (OSError, KeyError, TypeError, ValueError) as e:  # h5py's ways of saying "not this file"
        raise InputError("%s: cannot read the snapshot (%s)" % (path, " ".join(str(e).split()))) from None
    if pos.ndim != 2 or pos.shape[1] != 3:
        raise InputError("%s: particles/position has shape %s, not [N, 3]" % (path, pos.shape))
    return pos, L, r1


def write_csv(path, columns, data):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for row in zip(*data):
            w.writerow(["%.10g" % v for v in row])


class Run:
    # The series.csv columns the figures use.
    SERIES = ("phi", "F_mean_Fc", "g", "g_pred", "g_pred_law", "Z", "Z_law", "P", "P_jkr", "P_damp", "P_kin")
    DISSIPATION = ("phi", "W_damp", "W_roll", "W_slide", "W_twist", "W_break")
    STRUCTURE = ("phi", "fabric_anisotropy", "force_fabric_anisotropy", "relative_asphericity")

    def __init__(self, path):
        self.path = path
        config = os.path.join(path, "config.json")
        if not os.path.isfile(config):
            raise InputError("%s has no config.json (not a dustdem run directory)" % path)
        try:
            self.config = json.loads(read_text(config))
        except json.JSONDecodeError as e:
            raise InputError("%s: line %d, column %d: %s" % (config, e.lineno, e.colno, e.msg)) from None
        self.material = read_json_field(self.config, config, ("material", "name"), str)
        self.label = "%s N=%d Cv=%g" % (self.material, read_json_field(self.config, config, ("n",), int),
                                        read_json_field(self.config, config, ("cv",), (int, float)))
        analysis = os.path.join(path, "analysis")
        if not os.path.isdir(analysis):
            raise InputError("%s has no analysis/ (run `dustdem analyze %s` first)" % (path, path))
        self.analysis = analysis
        hint = " (run `dustdem analyze %s` again)" % path
        self.series = read_csv(os.path.join(analysis, "series.csv"), self.SERIES, min_rows=1, hint=hint)
        # Written since dustdem 0.2.0: the box-frame kinetic pressure beside the flow-relative one.
        kinetic = os.path.join(path, "kinetic_pressure.csv")
        self.kinetic = read_csv(kinetic, ("phi", "P_kin_box"), growing=True) if os.path.exists(kinetic) else None
        self.dissipation = read_csv(os.path.join(analysis, "dissipation.csv"), self.DISSIPATION, min_rows=1, hint=hint)
        self.structure = read_csv(os.path.join(analysis, "snapshot_stats.csv"), self.STRUCTURE, hint=hint)
        try:
            names = os.listdir(analysis)
        except OSError as e:
            raise InputError("%s: cannot list (%s)" % (analysis, e.strerror)) from None
        self.snapshot_tags = sorted(m.group(1) for m in map(re.compile(r"fcum_all_(phi_\d+(?:\.\d+)?)\.csv").fullmatch, names) if m)

    def nearest_tag(self, phi):
        """The snapshot written at φ (within 5 %), or None: a run stopped early has none."""
        near = [t for t in self.snapshot_tags if abs(float(t[4:]) - phi) <= 0.05 * phi]
        return min(near, key=lambda t: abs(float(t[4:]) - phi)) if near else None


def save(fig, figdir, name, columns, data):
    fig.tight_layout()
    try:
        for ext in ("png", "pdf"):
            fig.savefig(os.path.join(figdir, name + "." + ext), dpi=130)
        write_csv(os.path.join(figdir, name + ".csv"), columns, data)
    except OSError as e:  # a full disk or a folder taken away while drawing
        raise InputError("%s: cannot write (%s)" % (e.filename or os.path.join(figdir, name), e.strerror)) from None
    plt.close(fig)
    print("wrote", os.path.join(figdir, name + ".png"))


def padded(columns):
    """Columns of unequal length as equal-length CSV columns (NaN-padded)."""
    n = max((len(c) for c in columns), default=0)
    return [list(c) + [math.nan] * (n - len(c)) for c in columns]


def fcum_figure(curves, title, figdir, name):
    """Cumulative force distributions; curves = [(label, csv path, line style)]."""
    if not curves:
        print("figures.py: no snapshot for %s, skipping" % name)
        return
    fig, ax = plt.subplots(figsize=(6, 4.5))
    cols, data = [], []
    for label, path, style in curves:
        d = read_csv(path, ("F_Fc", "f_cum_at_or_below"))
        ax.step(d["F_Fc"], d["f_cum_at_or_below"], style, where="post", label=label)
        cols += ["F_Fc " + label, "f_cum " + label]
        data += [d["F_Fc"], d["f_cum_at_or_below"]]
    ax.set_xlabel("F / F_c")
    ax.set_ylabel("f_cum(< F)")
    ax.set_xlim(-0.2, 0.2)
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=10)
    save(fig, figdir, name, cols, padded(data))


def box_snapshot(run, phi, figdir, name, slab_r1=4.0):
    """Paper Fig. 1: a slab |z| < slab_r1 r1 through the box (blue) and the neighbouring
    periodic boxes (grey), projected on x-y; a full projection of a dense box is a solid square."""
    if h5py is None:
        print("figures.py: h5py missing, skipping", name)
        return
    tag = run.nearest_tag(phi)
    if tag is None:
        print("figures.py: %s has no snapshot at phi = %g, skipping %s" % (run.path, phi, name))
        return
    pos, L, r1 = read_snapshot(os.path.join(run.path, "snapshots", tag + ".h5"))
    keep = abs(pos[:, 2]) < slab_r1 * r1
    xs, ys, zs = pos[keep, 0] / r1, pos[keep, 1] / r1, pos[keep, 2] / r1
    h = L / r1 / 2
    fig, ax = plt.subplots(figsize=(6.5, 6.5))
    # marker area (points²) of a circle of radius r1 on this axis
    pts_per_r1 = 0.8 * 6.5 * 72.0 / (6 * h)
    size = math.pi * pts_per_r1 ** 2
    for i in (-1, 0, 1):
        for j in (-1, 0, 1):
            if i or j:
                ax.scatter(xs + 2 * i * h, ys + 2 * j * h, s=size, c="0.72", linewidths=0)
    ax.scatter(xs, ys, s=size, c="tab:blue", linewidths=0)
    ax.plot([-h, h, h, -h, -h], [-h, -h, h, h, -h], "k-", lw=1)
    ax.set_xlim(-3 * h, 3 * h)
    ax.set_ylim(-3 * h, 3 * h)
    ax.set_aspect("equal")
    ax.set_xlabel("x / r1")
    ax.set_ylabel("y / r1")
    ax.set_title("%s, phi = %s\nslab |z| < %g r1; box blue, neighbouring boxes grey" % (run.label, tag[4:], slab_r1), fontsize=10)
    save(fig, figdir, name, ["x_r1", "y_r1", "z_r1"], [xs, ys, zs])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("-o", "--output", required=True)
    args = ap.parse_args()
    # Each run's tables are read and checked before anything is drawn; the per-snapshot files
    # (fcum_*, pdiff_*, snapshots/*.h5) as the figure that shows them is drawn.
    runs = [Run(p) for p in args.runs]
    main_run = runs[0]
    out = args.output
    if os.path.exists(out) and not os.path.isdir(out):
        raise InputError("%s: exists and is not a directory (-o names the folder for the figures)" % out)
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        raise InputError("%s: cannot create (%s)" % (out, e.strerror)) from None

    for phi, name in ((0.04, "fig1_box_phi0.04"), (0.1, "fig1_box_phi0.10")):
        box_snapshot(main_run, phi, out, name)

    # Fig. 2: cumulative force distributions at φ = 0.1 and 0.25 (all contacts and x > 0).
    curves = []
    for phi in (0.1, 0.25):
        tag = main_run.nearest_tag(phi)
        if tag is not None:
            for subset, style, what in (("all", "-", "all"), ("pos", "--", "x > 0")):
                curves.append(("%s, %s" % (tag, what), os.path.join(main_run.analysis, "fcum_%s_%s.csv" % (subset, tag)), style))
    fcum_figure(curves, "Fig. 2: cumulative distribution of contact forces\n" + main_run.label, out, "fig2_fcum")

    # Fig. 3: ⟨F⟩(φ).
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for r in runs:
        ax.loglog(r.series["phi"], [abs(v) for v in r.series["F_mean_Fc"]], label=r.label)
    ax.set_xlabel("filling factor phi")
    ax.set_ylabel("|<F>| / F_c")
    ax.legend()
    ax.set_title("Fig. 3: mean contact force")
    save(fig, out, "fig3_mean_force", [c + "_" + r.label for r in runs for c in ("phi", "F_mean_Fc")],
         padded([r.series[c] for r in runs for c in ("phi", "F_mean_Fc")]))

    # Fig. 4: g(φ) with 4c0/(<Z>φ), every run on one plot. The paper draws ice red and glass
    # blue with the prediction dashed; the same here, each run's prediction a darker shade.
    paper_colours = {"ice": ("tab:red", "darkred"), "glass": ("tab:blue", "navy")}
    fig, ax = plt.subplots(figsize=(6, 4.5))
    cols, data = [], []
    for r in runs:
        keep = [k for k, p in enumerate(r.series["phi"]) if p >= 0.01]
        phi = [r.series["phi"][k] for k in keep]
        points, line = paper_colours.get(r.material, (None, None))
        ax.loglog(phi, [r.series["g"][k] for k in keep], "o", ms=3, color=points, label="g, " + r.label)
        ax.loglog(phi, [r.series["g_pred"][k] for k in keep], "--", color=line, label="4c0/(<Z>phi), " + r.label)
        ax.loglog(phi, [r.series["g_pred_law"][k] for k in keep], ":", color=line, label="4c0/(Z_law phi), " + r.label)
        cols += ["phi_" + r.label, "g_" + r.label, "g_pred_" + r.label, "g_pred_law_" + r.label]
        data += [phi, [r.series["g"][k] for k in keep], [r.series["g_pred"][k] for k in keep],
                 [r.series["g_pred_law"][k] for k in keep]]
    ax.set_xlabel("filling factor phi")
    ax.set_ylabel("g = <F> / (pi r1^2 P)")
    ax.legend(fontsize=7)
    ax.set_title("Fig. 4: normalized mean force")
    save(fig, out, "fig4_g", cols, padded(data))

    # Fig. 5: <Z>(φ) with 2 + 9.38 φ^1.62.
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for r in runs:
        ax.plot(r.series["phi"], r.series["Z"], label=r.label)
    phis = sorted(main_run.series["phi"])
    ax.plot(phis, [2 + 9.38 * p ** 1.62 for p in phis], "k--", label="2 + 9.38 phi^1.62")
    ax.set_xscale("log")
    ax.set_xlabel("filling factor phi")
    ax.set_ylabel("<Z>")
    ax.legend()
    ax.set_title("Fig. 5: coordination number")
    save(fig, out, "fig5_Z", [c + "_" + r.label for r in runs for c in ("phi", "Z", "Z_law")],
         padded([r.series[c] for r in runs for c in ("phi", "Z", "Z_law")]))

    # Fig. 6 (paper appendix): p_diff at Δ = 0.01 and 0.001 F_c, at φ = 0.1, contacts with x > 0.
    tag = main_run.nearest_tag(0.1)
    if tag is None:
        print("figures.py: %s has no snapshot at phi = 0.1, skipping fig6_pdiff" % main_run.path)
    else:
        fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
        cols, data = [], []
        for ax, delta in zip(axes, ("0.01", "0.001")):
            d = read_csv(os.path.join(main_run.analysis, "pdiff_pos_d%s_%s.csv" % (delta, tag)), ("F_Fc", "p_diff"))
            ax.plot(d["F_Fc"], d["p_diff"], drawstyle="steps-mid")
            ax.set_xlabel("F / F_c")
            ax.set_ylabel("p_diff [1/F_c]")
            ax.set_xlim(-0.3, 0.3)
            ax.set_title("%s: Delta = %s F_c, %s, x > 0" % (main_run.label, delta, tag), fontsize=10)
            cols += ["F_Fc_d" + delta, "p_diff_d" + delta]
            data += [d["F_Fc"], d["p_diff"]]
        save(fig, out, "fig6_pdiff", cols, padded(data))

    # Fig. 7: f_cum of every run at φ = 0.25.
    curves = [("%s, %s" % (r.label, r.nearest_tag(0.25)), os.path.join(r.analysis, "fcum_all_%s.csv" % r.nearest_tag(0.25)), "-")
              for r in runs if r.nearest_tag(0.25) is not None]
    fcum_figure(curves, "Fig. 7: cumulative distributions of several runs", out, "fig7_fcum_runs")

    # P(φ) and its parts.
    fig, ax = plt.subplots(figsize=(6, 4.5))
    s = main_run.series
    for key, style in (("P", "k-"), ("P_jkr", "b--"), ("P_damp", "g:"), ("P_kin", "r-.")):
        ax.loglog(s["phi"], [max(abs(v), 1e-30) for v in s[key]], style, label="|%s|" % key)
    cols, data = ["phi", "P", "P_jkr", "P_damp", "P_kin"], [s["phi"], s["P"], s["P_jkr"], s["P_damp"], s["P_kin"]]
    k = main_run.kinetic
    # kinetic_pressure.csv has one row per block, as timeseries.csv (hence series.csv): the rows
    # they share are the same blocks, so a run that went on after `analyze`, or a last row left
    # out, shortens the shared part and the rest is NaN.
    n = min(len(k["phi"]), len(s["phi"])) if k is not None else 0
    if n and all(abs(a - b) <= 1e-9 * abs(b) for a, b in zip(k["phi"][:n], s["phi"][:n])):
        ax.loglog(k["phi"][:n], k["P_kin_box"][:n], color="orange", lw=0.8, label="P_kin from box-frame v (not in P)")
        cols.append("P_kin_box")
        data.append(k["P_kin_box"][:n] + [math.nan] * (len(s["phi"]) - n))
    elif n:
        warn("%s: its phi column is not series.csv's; P_kin_box left out of the pressure figure"
             % os.path.join(main_run.path, "kinetic_pressure.csv"))
    ax.set_xlabel("filling factor phi")
    ax.set_ylabel("pressure [Pa]")
    ax.legend()
    ax.set_title("Virial pressure and its parts, " + main_run.label)
    save(fig, out, "pressure", cols, data)

    # Dissipation channels.
    fig, ax = plt.subplots(figsize=(6, 4.5))
    d = main_run.dissipation
    for key in ("W_damp", "W_roll", "W_slide", "W_twist", "W_break"):
        ax.semilogx(d["phi"], d[key], label=key)
    ax.set_xlabel("filling factor phi")
    ax.set_ylabel("cumulative dissipated energy [J]")
    ax.legend()
    ax.set_title("Dissipation per channel, " + main_run.label)
    save(fig, out, "dissipation", ["phi", "W_damp", "W_roll", "W_slide", "W_twist", "W_break"],
         [d["phi"], d["W_damp"], d["W_roll"], d["W_slide"], d["W_twist"], d["W_break"]])

    # Fabric and shape per snapshot (issue 15; definitions in src/analysis/fabric.hpp and
    # gyration.hpp): the deviatoric anisotropy of <n n> and of the F_jkr-weighted fabric, and
    # the relative asphericity b/R_g^2 of the positions unwrapped along the contacts.
    with_snapshots = [r for r in runs if r.structure["phi"]]
    if not with_snapshots:
        print("figures.py: no snapshot rows in snapshot_stats.csv, skipping fabric_shape")
    else:
        fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(10, 4.2))
        cols, data = [], []
        for r in with_snapshots:
            st = r.structure
            ax_a.loglog(st["phi"], st["fabric_anisotropy"], "o-", ms=4, label="<n n>, " + r.label)
            ax_a.loglog(st["phi"], st["force_fabric_anisotropy"], "s--", ms=4, label="<F n n>/<F>, " + r.label)
            ax_b.semilogx(st["phi"], st["relative_asphericity"], "o-", ms=4, label=r.label)
            for c in Run.STRUCTURE:
                cols.append(c + "_" + r.label)
                data.append(st[c])
        ax_a.set_xlabel("filling factor phi")
        ax_a.set_ylabel("anisotropy sqrt(3/2 dev:dev) / tr")
        ax_a.legend(fontsize=7)
        ax_a.set_title("Fabric anisotropy (the F-weighted one is large where <F> ~ 0)", fontsize=10)
        ax_b.set_xlabel("filling factor phi")
        ax_b.set_ylabel("asphericity b / R_g^2")
        ax_b.set_ylim(0, 1)
        ax_b.legend(fontsize=7)
        ax_b.set_title("Shape of the positions unwrapped along the contacts", fontsize=10)
        save(fig, out, "fabric_shape", cols, padded(data))


if __name__ == "__main__":
    try:
        main()
    except InputError as e:
        sys.exit("figures.py: " + " ".join(str(e).split("\n")))
