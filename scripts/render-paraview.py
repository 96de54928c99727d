"""Render one frame of a perinet run with ParaView: a top view of the intact material,
coloured by damage, broken fibres showing as gaps.

Usage (ParaView's Python; no display needed under xvfb-run):

    xvfb-run -a pvpython scripts/render-paraview.py RUN_DIR/run.pvd OUT.png --time 45

Options:
    --time T        simulated time (ns); the frame nearest to it is drawn (default: the last)
    --colour NAME   point array to colour by (default: damage; also fibre, displacement, ...)
    --range LO HI   colour range (default for damage: 0 1; otherwise the frame's range)
    --size W H      image size in pixels (default 1600 1200)
    --line-width W  line width in pixels of the fibre and crosslink cells (default 2)
    --half-width L  show [-L, L]^2 nm around the origin (default: the bulk of the nodes,
                    the 0.5-99.5 % range in x and y, so that a few fragments flung far
                    away do not shrink the specimen to a corner)

Needs ParaView (Debian: apt-get install -y paraview xvfb); the test suite does not.
"""
import argparse
import csv
import os
import sys

import numpy as np
from paraview import servermanager
from paraview.simple import (
    ColorBy,
    GetActiveViewOrCreate,
    GetColorTransferFunction,
    GetScalarBar,
    PVDReader,
    SaveScreenshot,
    Show,
    Text,
)


def parse(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("pvd")
    p.add_argument("out")
    p.add_argument("--time", type=float, default=None)
    p.add_argument("--colour", default="damage")
    p.add_argument("--range", type=float, nargs=2, default=None)
    p.add_argument("--size", type=int, nargs=2, default=[1400, 1200])
    p.add_argument("--line-width", type=float, default=2.0)
    p.add_argument("--half-width", type=float, default=None)
    return p.parse_args(argv)


def strain_at(pvd, t):
    """The strain of the history row nearest to t, from history.csv beside the .pvd."""
    path = os.path.join(os.path.dirname(os.path.abspath(pvd)), "history.csv")
    try:
        with open(path, newline="") as f:
            rows = [(float(r["time_ns"]), float(r["strain"])) for r in csv.DictReader(f)]
    except (OSError, KeyError, ValueError):
        return None
    return min(rows, key=lambda r: abs(r[0] - t))[1] if rows else None


def bulk_window(reader):
    """Centre and half-size (nm) of the square holding the 0.5-99.5 % range of x and y."""
    from vtkmodules.util.numpy_support import vtk_to_numpy

    data = servermanager.Fetch(reader)
    if data.IsA("vtkMultiBlockDataSet"):
        data = data.GetBlock(0)
    xy = vtk_to_numpy(data.GetPoints().GetData())[:, :2]
    lo = np.percentile(xy, 0.5, axis=0)
    hi = np.percentile(xy, 99.5, axis=0)
    centre = (lo + hi) / 2
    return centre, 0.6 * float(np.max(hi - lo))


def main(argv):
    a = parse(argv)
    reader = PVDReader(FileName=a.pvd)
    times = list(reader.TimestepValues or [])
    if not times:
        sys.exit(f"render-paraview.py: {a.pvd} lists no frames")
    t = times[-1] if a.time is None else min(times, key=lambda x: abs(x - a.time))
    reader.UpdatePipeline(t)

    view = GetActiveViewOrCreate("RenderView")
    view.ViewSize = a.size
    view.ViewTime = t
    view.Background = [1.0, 1.0, 1.0]
    try:  # ParaView >= 5.10 keeps a palette background unless told otherwise
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass
    view.OrientationAxesVisibility = 0

    shown = Show(reader, view)
    shown.SetRepresentationType("Surface")
    shown.LineWidth = a.line_width
    shown.RenderLinesAsTubes = 1
    point_arrays = reader.PointData.keys()
    if a.colour not in point_arrays:
        sys.exit(f"render-paraview.py: no point array {a.colour!r}; the frame has {point_arrays}")
    ColorBy(shown, ("POINTS", a.colour))
    lut = GetColorTransferFunction(a.colour)
    # Dark blue (intact) to dark red (all bonds broken): both ends show on white.
    if not lut.ApplyPreset("Turbo", True):
        lut.ApplyPreset("Jet", True)
    lo_hi = a.range or ([0.0, 1.0] if a.colour == "damage" else None)
    if lo_hi:
        lut.RescaleTransferFunction(lo_hi[0], lo_hi[1])
        lut.AutomaticRescaleRangeMode = "Never"
    else:
        shown.RescaleTransferFunctionToDataRange(False, True)
    bar = GetScalarBar(lut, view)
    bar.Title = a.colour
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = [0.0, 0.0, 0.0]
    bar.Visibility = 1
    shown.SetScalarBarVisibility(view, True)

    strain = strain_at(a.pvd, t)
    caption = f"t = {t:.1f} ns" + ("" if strain is None else f", strain {100 * strain:.1f} %")
    label = Text(Text=caption)
    lab = Show(label, view)
    lab.Color = [0.0, 0.0, 0.0]
    lab.WindowLocation = "Upper Left Corner"
    lab.FontSize = 28

    # Top view, parallel projection: the network is a thin mat in the x-y plane.
    if a.half_width:
        centre, half = np.zeros(2), a.half_width
    else:
        centre, half = bulk_window(reader)
    view.CameraFocalPoint = [centre[0], centre[1], 0.0]
    view.CameraPosition = [centre[0], centre[1], 1000.0]
    view.CameraViewUp = [0.0, 1.0, 0.0]
    view.CameraParallelProjection = 1
    view.CameraParallelScale = half
    SaveScreenshot(a.out, view, ImageResolution=a.size)
    print(f"wrote {a.out}: frame at t = {t} ns of {a.pvd}, coloured by {a.colour}")


if __name__ == "__main__":
    main(sys.argv[1:])
