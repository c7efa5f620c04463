"""A dustdem aggregate (HDF5) as a LAMMPS data file (atom_style sphere) in a periodic cube, for
the side-by-side benchmark of bench/run_benchmarks.sh. The cube is the aggregate's bounding box
plus 4 r1 on every side (dustdem's own box differs; the particles and their contacts, which set
the cost, are the same). The aggregate's bonds touch exactly (d = 2 r1), which LAMMPS counts as
a contact or not by round-off (half of them at step 0), so the positions are drawn 1e-6 of
their distance closer to the centre: every bond overlaps by ~1e-13 m (δ0 ~ 1e-9 m) and is a
contact, as in dustdem.
    /usr/bin/python3 bench/lammps/export_data.py AGGREGATE.h5 OUT.data"""
import sys

import h5py

aggregate, out = sys.argv[1], sys.argv[2]
with h5py.File(aggregate, "r") as f:
    x = f["positions"][()]
    r1 = float(f.attrs["radius"])
    density = float(f.attrs["density"])
lo, hi = x.min(axis=0), x.max(axis=0)
centre = 0.5 * (lo + hi)
half = 0.5 * float((hi - lo).max()) + 4 * r1
with open(out, "w") as d:
    d.write("dustdem aggregate %s\n\n%d atoms\n1 atom types\n\n" % (aggregate, len(x)))
    for axis in "xyz":
        d.write("%.17g %.17g %slo %shi\n" % (-half, half, axis, axis))
    d.write("\nAtoms # sphere\n\n")
    for k, p in enumerate((x - centre) * (1 - 1e-6)):
        d.write("%d 1 %.17g %.17g %.17g %.17g %.17g\n" % (k + 1, 2 * r1, density, p[0], p[1], p[2]))
