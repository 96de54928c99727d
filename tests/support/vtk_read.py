#!/usr/bin/python3
"""Read perinet VTK output with the real VTK library and dump it as JSON.

Usage: /usr/bin/python3 vtk_read.py FILE.pvd|FILE.vtp

Used by tests/vtk_readback.rs to check that what perinet writes is what VTK
(and hence ParaView) reads.  VTK 9.1's Python module has no PVD reader
(vtkPVDReader / vtkXMLCollectionReader live in ParaView only), so a .pvd is
parsed with xml.etree and each listed file is read with vtkXMLPolyDataReader,
resolving relative names against the .pvd's directory as ParaView does.

Floating-point values are also given as IEEE-754 bit patterns ("bits") so the
caller can compare exactly without trusting any JSON float parser.  Any
message VTK emits (error or warning) makes the script exit with status 1.
"""
import json
import math
import os
import struct
import sys
import xml.etree.ElementTree as ET

try:
    from vtkmodules.vtkCommonCore import vtkIdList, vtkOutputWindow, vtkStringOutputWindow
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
except ImportError as e:
    sys.exit(f"vtk_read.py: cannot import VTK into {sys.executable}: {e} "
             "(install python3-vtk9)")

# VTK reports problems through the output window instead of raising; capture
# it so that a file VTK only half understands fails loudly.
LOG = vtkStringOutputWindow()
vtkOutputWindow.SetInstance(LOG)


def float_bits(v):
    return struct.unpack("<Q", struct.pack("<d", v))[0]


def dump_array(arr):
    n, nc = arr.GetNumberOfTuples(), arr.GetNumberOfComponents()
    vals = [arr.GetComponent(i, c) for i in range(n) for c in range(nc)]
    out = {"type": arr.GetDataTypeAsString(), "components": nc}
    if arr.GetDataType() in (10, 11):  # VTK_FLOAT, VTK_DOUBLE
        out["values"] = [v if math.isfinite(v) else None for v in vals]
        out["bits"] = [float_bits(v) for v in vals]
    else:
        out["values"] = [int(v) for v in vals]
    return out


def cells(cell_array):
    ids, result = vtkIdList(), []
    cell_array.InitTraversal()
    while cell_array.GetNextCell(ids):
        result.append([ids.GetId(j) for j in range(ids.GetNumberOfIds())])
    return result


def attribute_arrays(data):
    return {data.GetArrayName(i): dump_array(data.GetArray(i))
            for i in range(data.GetNumberOfArrays())}


def read_vtp(path, time):
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(path)
    reader.Update()
    if LOG.GetOutput():
        sys.exit(f"vtk_read.py: VTK reported problems reading {path}:\n{LOG.GetOutput()}")
    pd = reader.GetOutput()
    return {
        "file": path,
        "time": time,
        "time_bits": None if time is None else float_bits(time),
        "num_points": pd.GetNumberOfPoints(),
        "num_lines": pd.GetNumberOfLines(),
        "num_verts": pd.GetNumberOfVerts(),
        "num_polys": pd.GetNumberOfPolys(),
        "num_strips": pd.GetNumberOfStrips(),
        "lines": cells(pd.GetLines()),
        "verts": cells(pd.GetVerts()),
        "points": dump_array(pd.GetPoints().GetData()) if pd.GetPoints() else None,
        "point_arrays": attribute_arrays(pd.GetPointData()),
        "cell_arrays": attribute_arrays(pd.GetCellData()),
    }


def main(argv):
    if len(argv) != 2:
        sys.exit("usage: vtk_read.py FILE.pvd|FILE.vtp")
    path = argv[1]
    if not path.endswith(".pvd"):
        datasets = [read_vtp(path, None)]
    else:
        root = ET.parse(path).getroot()
        if root.get("type") != "Collection":
            sys.exit(f"vtk_read.py: {path} is not a VTK Collection")
        base = os.path.dirname(os.path.abspath(path))
        datasets = [read_vtp(os.path.join(base, ds.get("file")), float(ds.get("timestep")))
                    for ds in root.iter("DataSet")]
    json.dump({"datasets": datasets}, sys.stdout, allow_nan=False)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main(sys.argv)
