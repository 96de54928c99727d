#!/usr/bin/env python3
"""How much of the vdW Verlet list lies within the cut-off, frame by frame of a run.

    target/pyenv/bin/python3 scripts/list-fill.py OUT [--cutoff 3.0] [--skin 1.0]

For each VTK frame in OUT/vtk/ (a `perinet run --out OUT` with frames), counts the pairs of
nodes of different fibres within the cut-off and within cutoff + skin, the reach the list is
built to, at the frame's positions. The second count is about the list a full build at the
frame would give (the list itself was built at earlier positions, so it differs a little;
where history.csv has a row at the frame's step, its `vdw_pairs` is printed beside it). The
share within the cut-off is the part of the list whose pairs the force kernel does not give
zero. It does not know which crosslinked pairs the list tags, so it counts them all. The
defaults are the built-in S2 scene's. Needs numpy (the virtualenv scripts/test.sh makes).
"""
import argparse, csv, glob, os, sys
from collections import defaultdict

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cut_pairs import arrays  # noqa: E402  (the frame reader beside this script)


def pair_counts(x, fib, radii):
    """Pairs i < j of other fibres within each radius (increasing), via cells of the largest."""
    reach = radii[-1]
    cells = defaultdict(list)
    for i, k in enumerate(map(tuple, np.floor(x / reach).astype(np.int64))):
        cells[k].append(i)
    counts = [0] * len(radii)
    r2 = np.array(radii) ** 2
    for k, own in cells.items():
        cand = np.array(
            [j for d in np.ndindex(3, 3, 3) for j in cells.get((k[0] + d[0] - 1, k[1] + d[1] - 1, k[2] + d[2] - 1), [])]
        )
        for i in own:
            js = cand[cand > i]
            js = js[fib[js] != fib[i]]
            d2 = np.sum((x[js] - x[i]) ** 2, axis=1)
            for n, r in enumerate(r2):
                counts[n] += int(np.count_nonzero(d2 <= r))
    return counts


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("--cutoff", type=float, default=3.0)
    ap.add_argument("--skin", type=float, default=1.0)
    o = ap.parse_args()
    if not (o.cutoff > 0 and o.skin >= 0):
        sys.exit(f"--cutoff must be > 0 and --skin >= 0 (got {o.cutoff}, {o.skin})")
    frames = sorted(glob.glob(os.path.join(o.out, "vtk", "frame_*.vtp")))
    if not frames:
        sys.exit(f"{o.out}/vtk: no frame_*.vtp (run with frames: `perinet run --out {o.out}`)")
    listed = {}
    hist = os.path.join(o.out, "history.csv")
    if os.path.exists(hist):
        with open(hist) as fh:
            listed = {int(r["step"]): r.get("vdw_pairs") for r in csv.DictReader(fh)}
    print(f"{'step':>8} {'within cut-off':>15} {'within reach':>13} {'share':>6} {'list (history)':>15}")
    for f in frames:
        x, _, fib = arrays(f)
        step = int(os.path.basename(f)[len("frame_") : -len(".vtp")])
        a, b = pair_counts(x, fib, [o.cutoff, o.cutoff + o.skin])
        share = f"{a / b:.3f}" if b else "-"
        print(f"{step:>8} {a:>15} {b:>13} {share:>6} {listed.get(step) or '-':>15}")


if __name__ == "__main__":
    main()
