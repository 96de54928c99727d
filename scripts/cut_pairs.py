#!/usr/bin/env python3
"""Where the vdW part of the x cut force comes from in one VTK frame of a run.

    target/pyenv/bin/python3 scripts/cut_pairs.py OUT/vtk/frame_NNNNNN.vtp [--a 1.1] [--cutoff 3.0]
        [--core 1.0] [--diameter 1.2] [--spacing 1.0] [--strength 1.0]

The cut-plane force counts pairs by the side of x = 0 their nodes started on (reference
positions, x0 = x - displacement). This lists the pairs of nodes of different fibres, one on
each side, within the cut-off at the frame, and sums the LJ force on the negative-side node
(alpha = beta = 1 zJ/nm^6 times strength, capped core, node volume pi d^2/4 x spacing: the
defaults are the built-in S2 scene's). It reports the repulsive (closer than the zero-force
distance) and attractive parts, and where the pairs sit now (their midpoints' x). It is an
estimate: it does not know which pairs a crosslink bond still excludes. Needs numpy (the
virtualenv scripts/test.sh makes).
"""
import argparse, base64, re, sys
from collections import defaultdict

import numpy as np


def arrays(path):
    txt = open(path).read()

    def decode(kind, b64):
        raw = base64.b64decode(b64.strip())
        dt = {"Float64": "<f8", "Float32": "<f4", "UInt32": "<u4", "Int32": "<i4", "UInt64": "<u8", "Int64": "<i8", "UInt8": "u1"}[kind]
        return np.frombuffer(raw[8:], dtype=dt)  # UInt64 header: the byte count

    m = re.search(r'<Points>\s*<DataArray type="(\w+)"[^>]*>([^<]*)<', txt)
    if not m:
        sys.exit(f"{path}: no binary <Points> array (is it a perinet frame?)")
    x = decode(*m.groups()).reshape(-1, 3).astype(float)
    out = {}
    for name in ("displacement", "fibre"):
        m = re.search(r'<DataArray type="(\w+)" Name="' + name + r'"[^>]*>([^<]*)<', txt)
        if not m:
            sys.exit(f"{path}: no point array `{name}`")
        out[name] = decode(*m.groups())
    return x, out["displacement"].reshape(-1, 3), out["fibre"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("frame")
    for k, v in (("a", 1.1), ("cutoff", 3.0), ("core", 1.0), ("diameter", 1.2), ("spacing", 1.0), ("strength", 1.0)):
        ap.add_argument("--" + k, type=float, default=v)
    o = ap.parse_args()
    x, u, fib = arrays(o.frame)
    x0 = x - u
    neg = x0[:, 0] < 0
    c12, c6 = o.strength * o.a**12, o.strength * o.a**6
    vol = np.pi * o.diameter**2 / 4 * o.spacing
    cells = defaultdict(list)
    for i, k in enumerate(map(tuple, np.floor(x / o.cutoff).astype(np.int64))):
        cells[k].append(i)
    I, J = [], []
    for k, lst in cells.items():
        cand = np.array([j for d in np.ndindex(3, 3, 3) for j in cells.get((k[0] + d[0] - 1, k[1] + d[1] - 1, k[2] + d[2] - 1), [])])
        for i in lst:
            if not neg[i]:
                continue
            c = cand[(~neg[cand]) & (fib[cand] != fib[i])]
            m = np.linalg.norm(x[c] - x[i], axis=1) <= o.cutoff
            I += [i] * int(m.sum())
            J += list(c[m])
    I, J = np.array(I, dtype=int), np.array(J, dtype=int)
    d = x[J] - x[I]
    r = np.linalg.norm(d, axis=1)
    rr = np.maximum(r, o.core)
    fx = d[:, 0] / r * (-12 * c12 * rr**-13 + 6 * c6 * rr**-7) * vol * vol
    r0 = (2 * c12 / c6) ** (1 / 6)
    rep = r < r0
    mid = 0.5 * (x[I] + x[J])[:, 0]
    print(f"{o.frame}: {len(I)} pairs across x0 = 0 within {o.cutoff} nm; LJ force on the negative side, x: {fx.sum():.1f} pN")
    print(f"  repulsive (r < {r0:.3f} nm): {rep.sum()} pairs, {fx[rep].sum():.1f} pN; attractive: {(~rep).sum()} pairs, {fx[~rep].sum():.1f} pN")
    if len(I):
        q = np.percentile(mid, [0, 25, 50, 75, 100])
        print("  pair midpoints, x now (nm): min, quartiles, max: " + ", ".join(f"{v:.1f}" for v in q))
    print(f"  nodes now at x in [{x[:, 0].min():.1f}, {x[:, 0].max():.1f}] nm")


if __name__ == "__main__":
    main()
