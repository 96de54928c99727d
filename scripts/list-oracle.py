#!/usr/bin/env python3
"""How long could one full build of the vdW list serve, at best, against the engine's upkeep?

That is the bound no upkeep scheme can beat.

    target/pyenv/bin/python3 scripts/list-oracle.py OUT [--every 3] [--cutoff 3.0] [--skin 1.0]

OUT is a `perinet run --out OUT` whose VTK frames come in windows of consecutive frames
a fixed number of steps apart (scripts/list-oracle.sh writes such a run). In each window,
every `--every`-th frame of its first half is taken as a full build (so that each has at
least half the window after it): the pairs of nodes of other fibres within
cutoff + skin there. The list serves as long as every pair of other fibres within the
cut-off at a later frame is one of those pairs: the *oracle* interval, the steps to the last
frame where it does. It is the longest any upkeep could keep that list exact without
searching a row again, whatever it knows about how the nodes move (per fragment, per
cluster, relative to neighbours). Beside it, the interval of a plain Verlet list (until a
node has moved more than skin/2 since the build), and, from OUT/history.csv, the engine's
own full builds and row searches over the window. It does not know which crosslinked pairs
the engine's list tags, so it counts them all. Needs numpy (the virtualenv scripts/test.sh
makes).
"""
import argparse, csv, glob, os, re, sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cut_pairs import arrays  # noqa: E402  (the frame reader beside this script)


def pair_keys(x, fib, r):
    """Keys i * n + j (i < j) of the pairs of other fibres within r: a sweep along x."""
    n = len(x)
    order = np.argsort(x[:, 0], kind="stable")
    xs = x[order]
    keys = []
    r2 = r * r
    for k in range(1, n):
        d = xs[k:] - xs[:-k]
        near = d[:, 0] <= r
        if not near.any():
            break
        hit = near & (np.einsum("ij,ij->i", d, d) <= r2)
        a, b = order[:-k][hit], order[k:][hit]
        other = fib[a] != fib[b]
        a, b = a[other], b[other]
        keys.append(np.minimum(a, b).astype(np.int64) * n + np.maximum(a, b))
    return np.unique(np.concatenate(keys)) if keys else np.zeros(0, np.int64)


def windows(steps):
    """Runs of more than 10 frames the same number of steps apart: (frame indices, stride)."""
    out, cur = [], [0]
    for k in range(1, len(steps)):
        if len(cur) == 1 or steps[k] - steps[k - 1] == steps[cur[1]] - steps[cur[0]]:
            cur.append(k)
        else:
            if len(cur) > 10:
                out.append(cur)
            cur = [k - 1, k] if len(cur) > 10 else [cur[-1], k]
    if len(cur) > 10:
        out.append(cur)
    return [(w, steps[w[1]] - steps[w[0]]) for w in out]


def summary(a, span):
    """Median and range of the intervals found; those that outlasted the window apart."""
    done = sorted(v for v in a if v is not None)
    beyond = len(a) - len(done)
    if not done:
        return f"all {len(a)} builds served to the window's end ({span} steps in it)"
    text = f"median {np.median(done):g}, range {done[0]}-{done[-1]} steps"
    return text + (f"; {beyond} of {len(a)} served to the window's end" if beyond else f" ({len(a)} builds)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("--every", type=int, default=3)
    ap.add_argument("--cutoff", type=float, default=3.0)
    ap.add_argument("--skin", type=float, default=1.0)
    o = ap.parse_args()
    if not (o.every >= 1 and o.cutoff > 0 and o.skin >= 0):
        sys.exit(f"--every must be >= 1, --cutoff > 0, --skin >= 0 (got {o.every}, {o.cutoff}, {o.skin})")
    files = sorted(glob.glob(os.path.join(o.out, "vtk", "frame_*.vtp")))
    if not files:
        sys.exit(f"{o.out}/vtk: no frames")
    steps = [int(re.search(r"frame_(\d+)", f).group(1)) for f in files]
    hist = {}
    if not os.path.isfile(os.path.join(o.out, "history.csv")):
        sys.exit(f"{o.out}/history.csv: not found (is it a perinet run's folder?)")
    with open(os.path.join(o.out, "history.csv")) as fh:
        for row in csv.DictReader(fh):
            hist[int(row["step"])] = row
    hsteps = np.array(sorted(hist))
    found = windows(steps)
    if not found:
        sys.exit(f"{o.out}/vtk: no window of more than 10 frames the same steps apart")
    print(f"list-oracle: {o.out}, cut-off {o.cutoff} nm, reach {o.cutoff + o.skin} nm")
    for w, stride in found:
        frames = [arrays(files[k]) for k in w]
        x = [f[0] for f in frames]
        fib = frames[0][2].astype(np.int64)
        inside = [pair_keys(p, fib, o.cutoff) for p in x]
        oracle, verlet = [], []
        for b in range(0, len(w) // 2, o.every):
            listed = pair_keys(x[b], fib, o.cutoff + o.skin)
            first = next((k for k in range(b + 1, len(w)) if not np.isin(inside[k], listed).all()), None)
            oracle.append(None if first is None else stride * (first - 1 - b))
            moved = next(
                (k for k in range(b + 1, len(w)) if (np.linalg.norm(x[k] - x[b], axis=1) > o.skin / 2).any()),
                None,
            )
            verlet.append(None if moved is None else stride * (moved - 1 - b))
        s0, s1 = steps[w[0]], steps[w[-1]]
        span = s1 - s0
        t0 = float(hist[min(hsteps, key=lambda s: abs(s - s0))]["time_ns"])
        print(f"window of steps {s0}-{s1} (t = {t0:.1f} ns, frames every {stride} steps):")
        print(f"  oracle, one build serving:      {summary(oracle, span)}")
        print(f"  plain Verlet (a node > skin/2): {summary(verlet, span)}")
        a, b = hsteps[hsteps <= s0].max(initial=hsteps[0]), hsteps[hsteps >= s1].min(initial=hsteps[-1])
        builds = int(hist[b]["neighbour_rebuilds"]) - int(hist[a]["neighbour_rebuilds"])
        searches = int(hist[b]["neighbour_row_searches"]) - int(hist[a]["neighbour_row_searches"])
        per = f"{(b - a) / builds:.1f} steps per full build" if builds else "no full build"
        print(f"  the engine (history rows {a}-{b}): {builds} full builds and {searches} row searches in {b - a} steps, {per}")


if __name__ == "__main__":
    main()
