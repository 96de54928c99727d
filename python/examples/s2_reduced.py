"""The worked example of docs/python.md: a reduced S2 run (the paper's biaxial RVE run, cut
to l = 80 nm, its times scaled so that the same times mean the same strains) and a plot of
its cut-plane force history.

    pip install ./python matplotlib
    python python/examples/s2_reduced.py docs/python/s2_l80_force.png [OUT_DIR]
"""
import sys
import time

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt

import perinet

L, GRIP = 80.0, 30.0
# Strain = 2 v0 t / (2 l - 2 w): at l = 80 the paper's times shrink by 100/340.
k = (2 * L - 2 * GRIP) / (2 * 200.0 - 2 * GRIP)


def reduced_s2():
    text = perinet.DEFAULT_SCENE_TOML
    for old, new in [
        ("cut_half_width = 200.0", f"cut_half_width = {L}"),
        ("duration = 90.0", f"duration = {90.0 * k}"),
        ("vtk_times = [17.0, 45.0, 62.0, 90.0]",
         "vtk_times = [" + ", ".join(f"{t * k}" for t in (17.0, 45.0, 62.0, 90.0)) + "]"),
        ("checkpoint_every = 10.0", "checkpoint_every = 0.0"),
    ]:
        assert old in text, old
        text = text.replace(old, new)
    return perinet.loads(text, path="s2_l80.toml")


def main(png, out=None):
    scene = reduced_s2()
    d = scene.check()
    print(f"{d['counts']['fibres']} fibres, {d['counts']['nodes']} nodes, "
          f"{d['counts']['bonds']} bonds, dt = {d['dt']:.3e} ns, {d['steps']} steps")

    shown = [0.0]

    def progress(p):
        if p["step"] == p["steps"] or p["time_ns"] >= shown[0]:
            print(f"  t = {p['time_ns']:6.2f} ns  strain {p['strain']:.3f}  "
                  f"F_x {p['force_x_pN']:8.1f} pN  broken {p['broken_bonds']}")
            shown[0] += 2.5

    t0 = time.perf_counter()
    result = scene.run(out=out, progress=progress)
    print(f"ran in {time.perf_counter() - t0:.1f} s")

    h, s = result.history, result.summary
    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=120)
    ax.plot(100 * h["strain"], h["force_x_pN"], label="$F_x$ across $x = 0$")
    ax.plot(100 * h["strain"], h["force_y_pN"], label="$F_y$ across $y = 0$")
    ax.set_xlabel("strain (%)")
    ax.set_ylabel("cut-plane force (pN)")
    ax.set_title(f"S2 reduced to l = {L:g} nm: {d['counts']['nodes']} nodes, "
                 f"peak $F_x$ {s['peak_force_x_pN']:.0f} pN at {s['peak_force_x_time_ns']:.1f} ns")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(png)
    print(f"wrote {png}; {len(result.frames)} frames, work {s['work_end_zJ']:.4g} zJ, "
          f"broken bonds {s['broken_bonds']}")


if __name__ == "__main__":
    main(*sys.argv[1:])
