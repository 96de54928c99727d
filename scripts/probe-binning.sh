#!/usr/bin/env bash
# Where a full build of the vdW list spends its time as a run goes on: the two binnings of a
# build timed at each VTK frame of a run (the node cells left for the row searches, and the
# cluster search that starts the build), with the working tree's engine as a library. A
# probe, not part of the engine: scripts/probes/binning.rs is built in its own folder
# (target/probe-binning), against the working tree.
#
#   scripts/probe-binning.sh OUT          # OUT: the folder of a `perinet run --out OUT`
#   THREADS=1 scripts/probe-binning.sh OUT
#
# Printed per frame: the nodes, the cells of the reach's width their box spans (the cell list
# counts the nodes into a dense table up to 16 a node, else sorts them), the medians of 7
# rounds of 40 binnings of each kind (ms), and the clusters and cluster pairs the search
# finds. The frames' points are the nodes' positions then (needs Debian's python3-vtk9 to
# read them).
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:?usage: scripts/probe-binning.sh OUT}
[ -d "$OUT/vtk" ] || { echo "probe-binning.sh: $OUT/vtk: no VTK frames (perinet run --out $OUT writes them)" >&2; exit 1; }
WORK=$(realpath -m "${CARGO_TARGET_DIR:-target}")/probe-binning
rm -rf "$WORK/frames" && mkdir -p "$WORK/src" "$WORK/frames"
/usr/bin/python3 - "$OUT/vtk" "$WORK/frames" <<'PY'
import glob, os, sys
import numpy as np
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
from vtkmodules.util.numpy_support import vtk_to_numpy
src, dst = sys.argv[1:]
for f in sorted(glob.glob(os.path.join(src, "*.vtp"))):
    r = vtkXMLPolyDataReader()
    r.SetFileName(f)
    r.Update()
    o = r.GetOutput()
    base = os.path.join(dst, os.path.splitext(os.path.basename(f))[0])
    vtk_to_numpy(o.GetPoints().GetData()).astype("<f8").tofile(base + ".pos")
    vtk_to_numpy(o.GetPointData().GetArray("fibre")).astype("<u4").tofile(base + ".fib")
PY
cp scripts/probes/binning.rs "$WORK/src/main.rs"
cat >"$WORK/Cargo.toml" <<TOML
[package]
name = "binning"
version = "0.1.0"
edition = "2021"

[dependencies]
perinet = { path = "$PWD" }
nalgebra = "0.33"
rayon = "1.10"

# The engine's own release profile (Cargo.toml), so that the probe times the build users run.
[profile.release]
codegen-units = 1

[workspace]
TOML
cp Cargo.lock "$WORK/Cargo.lock"
CARGO_TARGET_DIR="$WORK/target" cargo build --release -q --manifest-path "$WORK/Cargo.toml"
frames=$(find "$WORK/frames" -name "*.pos" | sort | sed "s/\.pos$//")
# shellcheck disable=SC2086 # one word per frame
"$WORK/target/release/binning" $frames
