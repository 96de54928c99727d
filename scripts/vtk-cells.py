#!/usr/bin/python3
"""What each frame of a perinet run draws, read with the real VTK library: cells, fibre
pieces, crosslink lines, one-node pieces, segments longer than a length and the longest.

Usage: /usr/bin/python3 scripts/vtk-cells.py RUN_DIR/run.pvd [--longer-than NM]

(Debian's python3-vtk9; --longer-than defaults to 3.9 nm, 1.3 x the default horizon: no
intact bond is longer, so a longer segment is a line drawn across a break.)
"""
import argparse
import math
import os
import xml.etree.ElementTree as ET

from vtkmodules.vtkCommonCore import vtkIdList
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader


def frames(pvd):
    base = os.path.dirname(os.path.abspath(pvd))
    for ds in ET.parse(pvd).getroot().iter("DataSet"):
        yield float(ds.get("timestep")), os.path.join(base, ds.get("file"))


def stats(path, longer):
    r = vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    pd = r.GetOutput()
    pts = pd.GetPoints()
    kind = pd.GetCellData().GetArray("kind")
    kinds = [int(kind.GetValue(i)) for i in range(kind.GetNumberOfTuples())] if kind else []
    n_long, longest = 0, 0.0
    lines, ids = pd.GetLines(), vtkIdList()
    lines.InitTraversal()
    while lines.GetNextCell(ids):
        for k in range(ids.GetNumberOfIds() - 1):
            d = math.dist(pts.GetPoint(ids.GetId(k)), pts.GetPoint(ids.GetId(k + 1)))
            longest = max(longest, d)
            n_long += d > longer
    return {
        "cells": pd.GetNumberOfCells(),
        "fibre pieces": kinds.count(0),
        "crosslinks": kinds.count(1),
        "one-node pieces": pd.GetNumberOfVerts(),
        f"segments > {longer} nm": n_long,
        "longest (nm)": round(longest, 3),
    }


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("pvd")
    p.add_argument("--longer-than", type=float, default=3.9)
    a = p.parse_args()
    rows = [(t, stats(f, a.longer_than)) for t, f in frames(a.pvd)]
    if not rows:
        raise SystemExit(f"vtk-cells.py: {a.pvd} lists no frames")
    keys = list(rows[0][1])
    print("| t (ns) | " + " | ".join(keys) + " |")
    print("|---" * (len(keys) + 1) + "|")
    for t, s in rows:
        print(f"| {t:.1f} | " + " | ".join(f"{s[k]:,}" for k in keys) + " |")


if __name__ == "__main__":
    main()
