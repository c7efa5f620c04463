"""tests/mpi: compare two run directories' final checkpoints (particles by id, contacts by id pair: bitwise)
and their time series (relative to each column's largest value)."""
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
bad_c = [k for k in a if k.startswith("contacts/") and "index" not in k and not (same_keys and np.array_equal(a[k][oa], b[k][ob]))]
print(f"particles: {len(ia)}, fields differing: {bad}; contacts: {len(ka)} vs {len(kb)}, same pairs: {same_keys}, fields differing: {bad_c}")
ta = np.genfromtxt(sys.argv[3], delimiter=",", names=True)
tb = np.genfromtxt(sys.argv[4], delimiter=",", names=True)
worst, name = 0.0, ""
for n in ta.dtype.names:
    scale = np.max(np.abs(ta[n])) or 1.0
    d = float(np.max(np.abs(ta[n] - tb[n]))) / scale
    if d > worst: worst, name = d, n
print(f"time series: {len(ta)} vs {len(tb)} rows; largest difference {worst:.3g} (column {name}, relative to its largest value)")
ok = not bad and same_keys and not bad_c and len(ta) == len(tb) and worst <= 1e-12
print("OK" if ok else "DIFFERENT")
sys.exit(0 if ok else 1)
