#!/usr/bin/env bash
# What the heap holds at its peak, by the engine's function that allocated it: heaptrack of
# `perinet run SCENE` (or of any perinet command given after the scene), then the peak's
# composition, each allocation charged to the last three `perinet::` functions on its stack
# (closures charged to the function they are in). The stack's order is heaptrack's: calls
# from outer to inner, but functions inlined into one frame can come in either order.
#
#   scripts/memory.sh [SCENE] [-- PERINET ARGS]     # default: scenes/rve_1m.toml, `run`
#   TOP=30 scripts/memory.sh scenes/rve_1m_frames.toml
#   scripts/memory.sh scenes/rve_1m.toml -- bench scenes/rve_1m.toml --steps 1 --repeat 1
#
# The engine is the release build of the working tree (cargo build --release). Printed: the
# peak heap, heaptrack's peak RSS (which includes heaptrack's own memory, so it is above an
# untraced run's; /usr/bin/time -v gives that), the heap's peak per node of the run (nodes
# from its summary.json), and the largest holders at the peak. heaptrack charges each block
# to the call that allocated it, so a vector that grew is charged to the call that last grew
# it (a row search, say, for rows a full build laid out). The run's output and the trace
# stay in target/memory/. Needs heaptrack (Debian: apt-get install heaptrack).
set -euo pipefail
cd "$(dirname "$0")/.."
SCENE=scenes/rve_1m.toml
if [ $# -gt 0 ] && [ "$1" != "--" ]; then
  SCENE=$1
  shift
fi
TOP=${TOP:-20}
if ! command -v heaptrack >/dev/null || ! command -v heaptrack_print >/dev/null; then
  echo "memory.sh: heaptrack not found (Debian: apt-get install heaptrack)" >&2
  exit 1
fi
if [ ! -f "$SCENE" ]; then
  echo "memory.sh: no scene file $SCENE" >&2
  exit 1
fi
WORK=$(realpath -m "${CARGO_TARGET_DIR:-target}")/memory
rm -rf "$WORK"
mkdir -p "$WORK"
cargo build --release -q --bin perinet
BIN=$(realpath -m "${CARGO_TARGET_DIR:-target}")/release/perinet
if [ "${1:-}" = "--" ]; then
  shift
  ARGS=("$@")
else
  ARGS=(run "$SCENE" --out "$WORK/run")
fi
heaptrack -o "$WORK/trace" "$BIN" "${ARGS[@]}" > "$WORK/perinet.log" 2>&1 || {
  echo "memory.sh: the traced run failed; its output: $WORK/perinet.log" >&2
  exit 1
}
TRACE=("$WORK"/trace.*)
heaptrack_print -f "${TRACE[0]}" --print-peaks 0 --print-allocators 0 --print-temporary 0 \
  --print-leaks 0 --print-flamegraph "$WORK/peak.stacks" --flamegraph-cost-type peak \
  > "$WORK/summary.txt" 2>/dev/null
grep -E "peak heap memory consumption|peak RSS" "$WORK/summary.txt"
python3 - "$WORK/peak.stacks" "$WORK/run/summary.json" "$TOP" <<'EOF'
import collections, json, os, re, sys

stacks, summary, top = sys.argv[1], sys.argv[2], int(sys.argv[3])


def name(frame):
    """A frame's function without its hash, closure suffixes or the crate prefix."""
    f = re.sub(r"::h[0-9a-f]{16}( \(.*\))?$", "", frame)
    f = re.sub(r"(::_?\$u7b\$\$u7b\$closure\$u7d\$\$u7d\$)+", "", f)
    f = f.replace("$LT$", "<").replace("$GT$", ">").replace("$u20$", " ")
    f = f.replace("..", "::").replace("_<", "<")
    return f.replace("perinet::", "")


held, total = collections.Counter(), 0
for line in open(stacks):
    stack, cost = line.rsplit(" ", 1)
    total += int(cost)
    ours = [name(f) for f in stack.split(";") if "perinet" in f and "rayon" not in f]
    ours = [f for i, f in enumerate(ours) if i == 0 or f != ours[i - 1]]
    key = " > ".join(ours[-3:]) if ours else "(outside the engine)"
    held[key] += int(cost)
mib = 1 << 20
line = f"peak heap {total / mib:.1f} MiB"
if os.path.exists(summary):
    nodes = json.load(open(summary))["derived"]["counts"]["nodes"]
    line += f", {nodes} nodes: {total / 1024 / nodes:.3f} KiB per node"
print(line)
print(f"{'MiB':>8} {'share':>6}  held by (the last three of the engine's functions on the stack)")
for key, cost in held.most_common(top):
    print(f"{cost / mib:8.1f} {100 * cost / total:5.1f}%  {key}")
rest = total - sum(c for _, c in held.most_common(top))
print(f"{rest / mib:8.1f} {100 * rest / total:5.1f}%  (the rest)")
EOF
