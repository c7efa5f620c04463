# The force network of one snapshot of a run, rendered by ParaView from RUN_DIR/run.xdmf:
# contacts as tubes coloured by F_jkr / F_c (blue tensile, red compressive), the box outline,
# the particles faint. Needs ParaView's Python (Debian: paraview python3-paraview) and, for
# rendering without a display, Xvfb (Debian: xvfb):
#   xvfb-run -a -s "-screen 0 1920x1080x24" pvbatch tools/render_network.py RUN_DIR --phi 0.3 -o network.png
# (`dustdem export RUN_DIR --xdmf` first for a run written before run.xdmf existed.)
import argparse
import os
import sys

from paraview import simple
from vtkmodules.util.numpy_support import vtk_to_numpy

import numpy as np


def parse():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("run_dir")
    p.add_argument("--phi", type=float, default=None, help="the snapshot nearest this filling factor (default: the last)")
    p.add_argument("-o", "--output", default="force_network.png")
    p.add_argument("--size", type=int, nargs=2, default=[1280, 960], metavar=("W", "H"))
    p.add_argument("--tube", type=float, default=0.22, help="tube radius in r1")
    p.add_argument("--clip", type=float, default=98.0, help="colour range: this percentile of |F_jkr|, symmetric about 0")
    p.add_argument("--no-particles", action="store_true", help="draw the contacts and the box only")
    return p.parse_args()


def field(dataset, name):
    return float(dataset.GetFieldData().GetArray(name).GetValue(0))


def block(reader, name):
    return simple.MergeBlocks(Input=simple.ExtractBlock(Input=reader, Selectors=["/Root/" + name]))


def main():
    a = parse()
    xdmf = os.path.join(a.run_dir, "run.xdmf")
    if not os.path.isfile(xdmf):
        sys.exit(f"render_network: {xdmf} does not exist (make it with: dustdem export {a.run_dir} --xdmf)")
    reader = simple.XDMFReader(FileNames=[xdmf])
    reader.UpdatePipelineInformation()
    times = list(reader.TimestepValues)
    if not times:
        sys.exit(f"render_network: {xdmf} has no time steps")
    particles, contacts, box = block(reader, "particles"), block(reader, "contacts"), block(reader, "box")

    # The step: phi is field data of the particles block.
    def phi_at(t):
        particles.UpdatePipeline(t)
        return field(particles.GetClientSideObject().GetOutputDataObject(0), "phi")

    t = times[-1] if a.phi is None else min(times, key=lambda t: abs(phi_at(t) - a.phi))
    particles.UpdatePipeline(t)
    info = particles.GetClientSideObject().GetOutputDataObject(0)
    phi, L, r1, Fc, t_tc = (field(info, k) for k in ("phi", "L", "r1", "Fc", "t_tc"))
    n = info.GetNumberOfPoints()
    contacts.UpdatePipeline(t)
    F = vtk_to_numpy(contacts.GetClientSideObject().GetOutputDataObject(0).GetCellData().GetArray("F_jkr")) / Fc
    f_range = float(np.percentile(np.abs(F), a.clip)) if len(F) else 1.0

    view = simple.CreateView("RenderView")
    view.ViewSize = a.size
    view.ViewTime = t
    view.Background = [1, 1, 1]
    view.OrientationAxesVisibility = 0
    try:  # ParaView ≥ 5.10 keeps a palette background unless told otherwise
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass

    force = simple.Calculator(Input=contacts, AttributeType="Cell Data", ResultArrayName="F_over_Fc", Function=f"F_jkr/{Fc!r}")
    tubes = simple.Tube(Input=simple.ExtractSurface(Input=force), Radius=a.tube * r1, NumberofSides=16, Capping=1)
    td = simple.Show(tubes, view)
    simple.ColorBy(td, ("CELLS", "F_over_Fc"))
    lut = simple.GetColorTransferFunction("F_over_Fc")
    lut.ApplyPreset("Cool to Warm", True)
    lut.RescaleTransferFunction(-f_range, f_range)
    lut.AutomaticRescaleRangeMode = "Never"
    td.SetScalarBarVisibility(view, True)
    bar = simple.GetScalarBar(lut, view)
    bar.Title = "F_jkr / F_c"
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = [0, 0, 0]
    bar.TitleFontSize = bar.LabelFontSize = 20
    bar.ScalarBarLength = 0.5
    bar.RangeLabelFormat = "%-#6.2g"

    outline = simple.Tube(Input=simple.ExtractSurface(Input=box), Radius=0.12 * r1, NumberofSides=8)
    od = simple.Show(outline, view)
    od.ColorArrayName = ["POINTS", ""]
    od.AmbientColor = od.DiffuseColor = [0.1, 0.1, 0.1]

    if not a.no_particles:
        spheres = simple.Glyph(Input=particles, GlyphType="Sphere", ScaleArray=["POINTS", "radius"], ScaleFactor=2.0,
                               GlyphMode="All Points")
        spheres.GlyphType.ThetaResolution = spheres.GlyphType.PhiResolution = 12
        sd = simple.Show(spheres, view)
        sd.ColorArrayName = ["POINTS", ""]
        sd.AmbientColor = sd.DiffuseColor = [0.75, 0.75, 0.75]
        sd.Opacity = 0.12

    label = simple.Text(Text=f"N = {n},  phi = {phi:.3f},  t = {t_tc:.4g} t_c,  L = {L / r1:.1f} r1\n"
                             f"{len(F)} contacts, red compressive, blue tensile; colour range ±{f_range:.2g} F_c "
                             f"(the {a.clip:g}th percentile of the force magnitudes)")
    ld = simple.Show(label, view)
    ld.Color = [0, 0, 0]
    ld.FontSize = 22
    ld.WindowLocation = "Upper Left Corner"
    ld.Justification = "Left"  # ASCII only above: the text renderer drops some non-ASCII glyphs

    view.CameraPosition = [2.2 * L, -2.9 * L, 1.7 * L]
    view.CameraFocalPoint = [0, 0, 0]
    view.CameraViewUp = [0, 0, 1]
    view.ResetCamera()
    view.CameraParallelProjection = 0
    simple.Render(view)
    simple.SaveScreenshot(a.output, view, ImageResolution=a.size, TransparentBackground=0)
    print(f"render_network: wrote {a.output} (phi = {phi:.4f}, {len(F)} contacts, t = {t_tc:.6g} t_c)")


main()
