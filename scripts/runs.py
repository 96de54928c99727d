"""Shared by scripts/bench-ab.sh and scripts/probe-ab.sh: a whole run's time by phase (its
summary.json), and the medians of two engines' runs side by side."""
import statistics


def phases(s):
    """The run's wall time and each phase of its time breakdown (s), by name."""
    t = s["timing"]
    out = {"run": s["wall_s"]}
    for e in t["effects"]:
        out[e["name"] + " forces"] = e["forces_s"]
        out[e["name"] + " upkeep"] = e["upkeep_s"]
    for k in ["integrate", "measure", "bound", "output", "relax", "other"]:
        out[k] = t[k + "_s"]
    return out


def print_medians(a, b, names):
    """Prints the median of each phase over the summaries `a` and over `b`, and b / a.
    `names`: the two columns' headings and the ratio's."""
    med = [{k: statistics.median(phases(s)[k] for s in rs) for k in phases(rs[0])} for rs in (a, b)]
    width = max(12, len(names[2]) + 2)
    print(f"{'median (s)':<16}{names[0]:>12}{names[1]:>12}{names[2]:>{width}}")
    for k in med[0]:
        x, y = med[0][k], med[1][k]
        ratio = f"{y / x:{width}.3f}" if x > 0 else f"{'-':>{width}}"
        print(f"{k:<16}{x:12.3f}{y:12.3f}{ratio}")
