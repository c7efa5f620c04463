"""tests/mpi: compare two run directories' final checkpoints and their snapshots (particles by
id, contacts by id pair: bitwise) and their time series (relative to each column's largest
value)."""
import sys
import h5py
import numpy as np

def load(path):
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda n, o: out.__setitem__(n, o[()]) if isinstance(o, h5py.Dataset) else None)
    return out

a, b = load(sys.argv[1]), load(sys.argv[2])
ia, ib = np.argsort(a["particles/id"]), np.argsort(b["particles/id"])
bad = [k for k in a if k.startswith("particles/") and not np.array_equal(a[k][ia], b[k][ib])]
def contact_keys(d):
    ida, idb = d["particles/id"][d["contacts/index_a"]], d["particles/id"][d["contacts/index_b"]]
    return np.minimum(ida, idb) * (1 << 32) + np.maximum(ida, idb)
ka, kb = contact_keys(a), contact_keys(b)
oa, ob = np.argsort(ka), np.argsort(kb)
same_keys = len(ka) == len(kb) and np.array_equal(ka[oa], kb[ob])
bad_c = [k for k in a if (k.startswith("contacts/") or k.startswith("slot_outputs/")) and "index" not in k
         and not (same_keys and np.array_equal(a[k][oa], b[k][ob]))]
# The sums over contacts and particles follow the ranks' order in their last bits.
def close(x, y):
    return np.allclose(x, y, rtol=1e-12, atol=1e-12 * max(1e-300, float(np.max(np.abs(x)))))
bad_s = [k for k in a if k.split("/")[0] in ("sums", "dissipation", "block_sums") or k in ("scalars/kinetic", "scalars/kinetic_peculiar")
         if not close(a[k], b[k])]
bad_s += [k for k in ("scalars/t", "scalars/L", "scalars/L0", "counters/step") if not np.array_equal(a[k], b[k])]
bad_c += bad_s
print(f"particles: {len(ia)}, fields differing: {bad}; contacts: {len(ka)} vs {len(kb)}, same pairs: {same_keys}, fields differing: {bad_c}")
# Snapshots of the two runs, file by file: particles by id, contacts by id pair, bitwise.
import glob, os
def run_dir(ckpt):
    return os.path.dirname(os.path.dirname(ckpt))
snaps_a = sorted(os.path.basename(p) for p in glob.glob(os.path.join(run_dir(sys.argv[1]), "snapshots", "phi_*.h5")))
snaps_b = sorted(os.path.basename(p) for p in glob.glob(os.path.join(run_dir(sys.argv[2]), "snapshots", "phi_*.h5")))
snap_bad = [] if snaps_a == snaps_b else [f"snapshot files differ: {snaps_a} vs {snaps_b}"]
for name in snaps_a if snaps_a == snaps_b else []:
    sa = load(os.path.join(run_dir(sys.argv[1]), "snapshots", name))
    sb = load(os.path.join(run_dir(sys.argv[2]), "snapshots", name))
    pa, pb = np.argsort(sa["particles/id"]), np.argsort(sb["particles/id"])
    for k in ("particles/position", "particles/velocity", "particles/angular_velocity"):
        if not np.array_equal(sa[k][pa], sb[k][pb]): snap_bad.append(f"{name}: {k}")
    def pairs(d):
        ids = d["contacts/ids"].reshape(-1, 2)
        return np.minimum(ids[:, 0], ids[:, 1]) * (1 << 32) + np.maximum(ids[:, 0], ids[:, 1])
    ca, cb = np.argsort(pairs(sa)), np.argsort(pairs(sb))
    if not np.array_equal(pairs(sa)[ca], pairs(sb)[cb]): snap_bad.append(f"{name}: contact pairs"); continue
    for k in ("contacts/F_jkr", "contacts/F_damp", "contacts/d", "contacts/x", "contacts/phi_twist", "contacts/xi", "contacts/zeta"):
        if not np.array_equal(sa[k].reshape(len(ca), -1)[ca], sb[k].reshape(len(cb), -1)[cb]): snap_bad.append(f"{name}: {k}")
print(f"snapshots: {len(snaps_a)} compared, differing: {snap_bad}")
ta = np.genfromtxt(sys.argv[3], delimiter=",", names=True)
tb = np.genfromtxt(sys.argv[4], delimiter=",", names=True)
worst, name = 0.0, ""
for n in ta.dtype.names:
    scale = np.max(np.abs(ta[n])) or 1.0
    d = float(np.max(np.abs(ta[n] - tb[n]))) / scale
    if d > worst: worst, name = d, n
print(f"time series: {len(ta)} vs {len(tb)} rows; largest difference {worst:.3g} (column {name}, relative to its largest value)")
ok = not bad and same_keys and not bad_c and not snap_bad and len(ta) == len(tb) and worst <= 1e-12
print("OK" if ok else "DIFFERENT")
sys.exit(0 if ok else 1)
