# Run by pvbatch from tests/test_paraview.sh: RUN_DIR/run.xdmf as ParaView's own readers see
# it, against the snapshots (read with h5py, independently of dustdem's writer).
#   pvbatch tests/paraview_check.py RUN_DIR
import glob
import os
import sys

import h5py
import numpy as np
from paraview import simple
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonDataModel import vtkCompositeDataSet

VTK_POLY_VERTEX, VTK_LINE, VTK_POLY_LINE = 2, 3, 4


def fail(msg):
    print("paraview_check: FAIL: " + msg)
    sys.exit(1)


def leaves(data):
    """(name, dataset) of every leaf, depth first, in block order."""
    out = []
    if data.IsA("vtkMultiPieceDataSet"):
        for i in range(data.GetNumberOfPieces()):
            out += leaves(data.GetPiece(i))
    elif data.IsA("vtkMultiBlockDataSet"):
        for i in range(data.GetNumberOfBlocks()):
            name = data.GetMetaData(i).Get(vtkCompositeDataSet.NAME()) if data.HasMetaData(i) else None
            sub = leaves(data.GetBlock(i))
            out += [(name if n is None else n, d) for n, d in sub] if data.GetBlock(i) else []
    else:
        out.append((None, data))
    return out


def cell_types(ds):
    return {ds.GetCellType(k) for k in range(ds.GetNumberOfCells())}


run = sys.argv[1]
snaps = sorted(glob.glob(os.path.join(run, "snapshots", "phi_*.h5")))
if not snaps:
    fail(run + " has no snapshots")
expected_times = []
for path in snaps:
    with h5py.File(path, "r") as f:
        expected_times.append(float(f.attrs["t_tc"]))
expected_times.sort()

# Check the last snapshot (the most contacts, the most likely to cross a face).
with h5py.File(snaps[-1], "r") as f:
    t_check = float(f.attrs["t_tc"])
    L = float(f.attrs["L"])
    n = int(f.attrs["n"])
    ids = f["particles/id"][...]
    pos = f["particles/position"][...]
    pairs = f["contacts/ids"][...]
    F_jkr = f["contacts/F_jkr"][...]
nc = len(F_jkr)
row = {int(i): k for k, i in enumerate(ids)}
a = np.array([row[int(i)] for i in pairs[:, 0]], dtype=int)
b = np.array([row[int(i)] for i in pairs[:, 1]], dtype=int)
r_ab = pos[a] - pos[b]
r_ab -= L * np.floor(r_ab / L + 0.5)  # minimum image
n_across = int(np.count_nonzero(np.any(np.abs((pos[a] - pos[b]) - r_ab) > 0.25 * L, axis=1)))
print(f"paraview_check: {len(snaps)} snapshots; {os.path.basename(snaps[-1])}: {n} particles, {nc} contacts, "
      f"{n_across} across a periodic face")
if n_across == 0:
    fail("the checked snapshot has no contact across a face; the image points are not tested")

xdmf = os.path.join(run, "run.xdmf")
# The reader README.md recommends (named blocks), then the two Xdmf3 readers (blocks in the
# same order, without names).
for reader_name in ["XDMFReader", "Xdmf3ReaderS", "Xdmf3ReaderT"]:
    reader = simple.XDMFReader(FileNames=[xdmf]) if reader_name == "XDMFReader" else getattr(simple, reader_name)(FileName=[xdmf])
    reader.UpdatePipelineInformation()
    times = list(reader.TimestepValues)
    if len(times) != len(snaps):
        fail(f"{reader_name}: {len(times)} time steps, {len(snaps)} snapshots")
    if not np.allclose(times, expected_times, rtol=1e-12, atol=0):
        fail(f"{reader_name}: time steps {times} are not the snapshots' t_tc {expected_times}")
    reader.UpdatePipeline(t_check)
    blocks = leaves(reader.GetClientSideObject().GetOutputDataObject(0))
    if len(blocks) != 3:
        fail(f"{reader_name}: {len(blocks)} blocks, expected particles, contacts, box")
    (pname, particles), (cname, contacts), (bname, box) = blocks
    if reader_name == "XDMFReader" and (pname, cname, bname) != ("particles", "contacts", "box"):
        fail(f"{reader_name}: block names {pname}, {cname}, {bname}")
    # Particles: one vertex per particle with its radius.
    if particles.GetNumberOfPoints() != n or particles.GetNumberOfCells() != n:
        fail(f"{reader_name}: particles block has {particles.GetNumberOfPoints()} points, {particles.GetNumberOfCells()} cells, expected {n}")
    if particles.GetPointData().GetArray("radius") is None:
        fail(f"{reader_name}: no point array radius")
    # Network: one 2-node line per contact, on the particles plus one image point per contact
    # across a face.
    if contacts.GetNumberOfCells() != nc:
        fail(f"{reader_name}: contacts block has {contacts.GetNumberOfCells()} cells, the snapshot {nc} contacts")
    if contacts.GetNumberOfPoints() != n + n_across:
        fail(f"{reader_name}: contacts block has {contacts.GetNumberOfPoints()} points, expected {n} + {n_across}")
    if not cell_types(contacts) <= {VTK_LINE, VTK_POLY_LINE} or any(contacts.GetCell(k).GetNumberOfPoints() != 2 for k in range(nc)):
        fail(f"{reader_name}: contact cells are not 2-point lines: types {cell_types(contacts)}")
    arr = contacts.GetCellData().GetArray("F_jkr")
    if arr is None:
        fail(f"{reader_name}: F_jkr is not a cell array of the contacts block")
    if not np.array_equal(vtk_to_numpy(arr), F_jkr):
        fail(f"{reader_name}: F_jkr differs from the snapshot's")
    for name in ["F_damp", "x", "phi_twist", "xi_norm", "zeta_norm"]:
        if contacts.GetCellData().GetArray(name) is None:
            fail(f"{reader_name}: no cell array {name}")
    # Each line is the contact's minimum-image vector: true length and direction.
    pts = vtk_to_numpy(contacts.GetPoints().GetData())
    for k in range(nc):
        cell = contacts.GetCell(k)
        p0, p1 = cell.GetPointId(0), cell.GetPointId(1)
        if p0 != a[k] or not np.allclose(pts[p0] - pts[p1], r_ab[k], rtol=0, atol=1e-12 * L):
            fail(f"{reader_name}: contact {k} is drawn as {pts[p0]} - {pts[p1]}, expected x_a - r_ab with r_ab = {r_ab[k]}")
    # Box: the outline of [-L/2, L/2]^3.
    if box.GetNumberOfPoints() != 8 or box.GetNumberOfCells() != 12:
        fail(f"{reader_name}: box block has {box.GetNumberOfPoints()} points, {box.GetNumberOfCells()} cells")
    bpts = vtk_to_numpy(box.GetPoints().GetData())
    if not np.allclose(np.abs(bpts), L / 2, rtol=1e-12):
        fail(f"{reader_name}: box corners are not at +-L/2 = {L / 2}")
    edges = [np.linalg.norm(bpts[box.GetCell(k).GetPointId(0)] - bpts[box.GetCell(k).GetPointId(1)]) for k in range(12)]
    if not np.allclose(edges, L, rtol=1e-12):
        fail(f"{reader_name}: box edges {edges} are not L = {L}")
    print(f"paraview_check: {reader_name}: {len(times)} steps; at t = {t_check:.6g} t_c: {n} particles, "
          f"{nc} contact lines on {n + n_across} points, 12 box edges, F_jkr a cell array")
    simple.Delete(reader)

print("paraview_check: OK")
