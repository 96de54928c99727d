#!/usr/bin/env python3
"""What a cluster-pair vdW list would evaluate, frame by frame of a run, against the pair list.

    target/pyenv/bin/python3 scripts/cluster-fill.py OUT [--size 4] [--cutoff 3.0] [--skin 1.0]

A cluster-pair list (as GROMACS keeps its lists) groups the nodes into clusters and lists
pairs of clusters instead of pairs of nodes; its kernel evaluates every node of one cluster
against every node of the other, from contiguous positions, with no gather per pair. Here a
cluster is up to SIZE consecutive nodes of one fibre (in the engine's node order, which runs
along each fibre), cut where two consecutive nodes are more than 2 nm apart (a broken
fibre). Two clusters of different fibres are a listed pair when their bounding boxes are
within cutoff + skin of each other.

For each VTK frame in OUT/vtk/ (a `perinet run --out OUT` with frames) it prints: the node
pairs of other fibres within cutoff + skin (what a full build of the pair list holds, each
pair once) and within the cut-off; the cluster pairs and the node pairs they hold (the
evaluations of a cluster kernel, each pair once); and the evaluations per pair within reach
and per pair within the cut-off. Like scripts/list-fill.py it does not know the crosslinked
pairs the list tags, so it counts them all. The defaults are the built-in S2 scene's. Needs
numpy (the virtualenv scripts/test.sh makes).
"""
import argparse, glob, importlib.util, os, sys
from collections import defaultdict

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cut_pairs import arrays  # noqa: E402  (the frame reader beside this script)
_spec = importlib.util.spec_from_file_location(
    "list_fill", os.path.join(os.path.dirname(os.path.abspath(__file__)), "list-fill.py")
)
_list_fill = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_list_fill)
pair_counts = _list_fill.pair_counts  # the pair list's counts, as scripts/list-fill.py gives them

GAP = 2.0  # nm: consecutive nodes farther apart than this start a new cluster


def clusters(x, fib, size):
    """Start and end (exclusive) of each cluster, in node order."""
    starts = [0]
    for i in range(1, len(x)):
        if (
            i - starts[-1] >= size
            or fib[i] != fib[i - 1]
            or np.sum((x[i] - x[i - 1]) ** 2) > GAP * GAP
        ):
            starts.append(i)
    return np.array(starts), np.array(starts[1:] + [len(x)])


def cluster_pairs(x, fib, size, reach):
    """(cluster pairs of other fibres within reach by bounding box, node pairs they hold)."""
    s, e = clusters(x, fib, size)
    lo = np.array([x[a:b].min(axis=0) for a, b in zip(s, e)])
    hi = np.array([x[a:b].max(axis=0) for a, b in zip(s, e)])
    n = e - s
    f = fib[s]
    centre, half = (lo + hi) / 2, np.linalg.norm(hi - lo, axis=1) / 2
    # Boxes within reach have centres within reach + both half diagonals: cells that wide.
    width = reach + 2 * half.max()
    cells = defaultdict(list)
    for c, k in enumerate(map(tuple, np.floor(centre / width).astype(np.int64))):
        cells[k].append(c)
    pairs = held = 0
    for k, own in cells.items():
        cand = np.array(
            [
                j
                for d in np.ndindex(3, 3, 3)
                for j in cells.get((k[0] + d[0] - 1, k[1] + d[1] - 1, k[2] + d[2] - 1), [])
            ]
        )
        for c in own:
            js = cand[cand > c]
            js = js[f[js] != f[c]]
            gap = np.maximum(0.0, np.maximum(lo[js] - hi[c], lo[c] - hi[js]))
            near = js[np.sum(gap**2, axis=1) <= reach * reach]
            pairs += len(near)
            held += int(n[c] * n[near].sum())
    return len(s), pairs, held


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("--size", type=int, default=4)
    ap.add_argument("--cutoff", type=float, default=3.0)
    ap.add_argument("--skin", type=float, default=1.0)
    o = ap.parse_args()
    if not (o.size >= 1 and o.cutoff > 0 and o.skin >= 0):
        sys.exit(f"--size must be >= 1, --cutoff > 0, --skin >= 0 (got {o.size}, {o.cutoff}, {o.skin})")
    frames = sorted(glob.glob(os.path.join(o.out, "vtk", "frame_*.vtp")))
    if not frames:
        sys.exit(f"{o.out}/vtk: no frame_*.vtp (run with frames: `perinet run --out {o.out}`)")
    reach = o.cutoff + o.skin
    print(
        f"{'step':>8} {'pairs in cut-off':>16} {'pairs in reach':>14} {'clusters':>9} "
        f"{'cluster pairs':>13} {'evaluations':>11} {'per reach pair':>14} {'per cut-off pair':>16}"
    )
    for fr in frames:
        x, _, fib = arrays(fr)
        step = int(os.path.basename(fr)[len("frame_") : -len(".vtp")])
        a, b = pair_counts(x, fib, [o.cutoff, reach])
        nc, cp, held = cluster_pairs(x, fib, o.size, reach)
        per_b = f"{held / b:.2f}" if b else "-"
        per_a = f"{held / a:.2f}" if a else "-"
        print(f"{step:>8} {a:>16} {b:>14} {nc:>9} {cp:>13} {held:>11} {per_b:>14} {per_a:>16}")


if __name__ == "__main__":
    main()
