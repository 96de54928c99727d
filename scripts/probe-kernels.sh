#!/usr/bin/env bash
# Would a change to the vdW kernel or to the vdW energy pay where the run spends its time,
# after fracture? A probe, not part of the engine: times HEAD's vdW forces and energy, and
# those of HEAD with each of the patches named, at the positions of a checkpoint, in turns.
#
#   scripts/probe-kernels.sh NAME [NAME...]      # patches scripts/probes/NAME.patch
#   ROUNDS=3 THREADS=2 PERINET_PROBE_CHECKPOINT=OUT/checkpoint.bin scripts/probe-kernels.sh sums
#
# The patches:
#   corelane  a block of the kernel with a pair in the capped core is evaluated without a
#             branch too (the core's value found in every lane, the lane's own kept), where
#             HEAD evaluates such a block pair by pair (3.4 % of the blocks at 80 ns)
#   energy    the vdW energy (a pass over the list at every history row) BLOCK pairs at a
#             time, the law without branches, where HEAD goes pair by pair with a branch at
#             the cut-off
#   sums      the kernel keeps one sum per lane of its blocks, added in order at the end,
#             where HEAD adds every pair's force to one sum (a chain of dependent adds):
#             other rounding
#   prefetch  the kernel asks the processor for the partners' positions of the node four
#             ahead of the one it sums
#
# Each engine is HEAD in a git worktree (target/probe-kernels/tree-NAME; the patch applied)
# with scripts/probes/kernels.rs as a test, built in its own target folder. Without
# PERINET_PROBE_CHECKPOINT, HEAD's engine first runs the default scene into
# target/probe-kernels/run, and its last checkpoint (the one at 80 ns) is the one used.
# ROUNDS rounds (default 3), HEAD first in odd rounds and last in even ones, each on 1
# thread and on THREADS (default 2): each test's line with the load at its start and the
# share of CPU time stolen; then per engine and thread count the medians of the vdW forces
# and the energy, and engine / HEAD; and whether the energy and one force pass have HEAD's
# bits (else the largest force difference over the largest force).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -eq 0 ]; then
  echo "usage: scripts/probe-kernels.sh NAME [NAME...] (patches in scripts/probes/)" >&2
  exit 2
fi
for name in "$@"; do
  if [ ! -f "scripts/probes/$name.patch" ]; then
    echo "probe-kernels.sh: no scripts/probes/$name.patch" >&2
    exit 2
  fi
done
ROUNDS=${ROUNDS:-3}
THREADS=${THREADS:-2}
. scripts/load.sh
. scripts/probes/engine.sh
WORK=$(realpath -m "${CARGO_TARGET_DIR:-target}")/probe-kernels
mkdir -p "$WORK"
rm -rf "$WORK/out" && mkdir -p "$WORK/out"

probe_checkpoint

engines=(head "$@")
for who in "${engines[@]}"; do
  tree=$WORK/tree-$who
  if [ "$who" = head ]; then
    probe_worktree "$tree"
  else
    probe_worktree "$tree" "$who"
  fi
  probe_copy_test "$tree" kernels
  (cd "$tree" && CARGO_TARGET_DIR="$WORK/target-$who" cargo test --release -q \
    --test probe_kernels --no-run)
done

echo "probe-kernels (HEAD $(git rev-parse --short HEAD)): ${engines[*]}; positions of $CHECKPOINT"
for ((k = 1; k <= ROUNDS; k++)); do
  order=("${engines[@]}")
  if ((k % 2 == 0)); then
    order=()
    for ((e = ${#engines[@]} - 1; e >= 0; e--)); do order+=("${engines[$e]}"); done
  fi
  for t in 1 "$THREADS"; do
    for who in "${order[@]}"; do
      load_start
      line=$(cd "$WORK/tree-$who" && THREADS=$t PERINET_PROBE_CHECKPOINT="$CHECKPOINT" \
        PERINET_PROBE_FORCES="$WORK/out/$who-t$t-$k.bin" CARGO_TARGET_DIR="$WORK/target-$who" \
        cargo test --release -q --test probe_kernels -- --ignored --nocapture 2>&1 |
        grep "^probe-kernels:")
      echo "round $k, $who, load $LOAD, stolen $(stolen) %: ${line#probe-kernels: }"
      echo "$who $t $k ${line#probe-kernels: }" >>"$WORK/out/lines.txt"
    done
  done
done

python3 - "$WORK/out" "$THREADS" <<'PY'
import re, statistics, struct, sys
root, threads = sys.argv[1], sorted({1, int(sys.argv[2])})
rows = {}
for line in open(f"{root}/lines.txt"):
    who, t, k, rest = line.split(" ", 3)
    m = re.search(r"vdw forces ([0-9.]+) ms, energy ([0-9.]+) ms; energy bits (\w+)", rest)
    rows.setdefault((who, int(t)), []).append((int(k), float(m[1]), float(m[2]), m[3]))
def forces(who, t, k):
    data = open(f"{root}/{who}-t{t}-{k}.bin", "rb").read()
    return struct.unpack(f"<{len(data) // 8}d", data)
for t in threads:
    print(f"{t} thread(s), medians of the rounds (ms): engine, vdW forces, / HEAD, energy, / HEAD")
    head = rows[("head", t)]
    hf, he = statistics.median(r[1] for r in head), statistics.median(r[2] for r in head)
    ref = forces("head", t, 1)
    for who in dict.fromkeys(w for w, _ in rows):
        rs = rows[(who, t)]
        f, e = statistics.median(r[1] for r in rs), statistics.median(r[2] for r in rs)
        same_e = all(r[3] == head[0][3] for r in rs)
        got = forces(who, t, 1)
        if got == ref:
            bits = "the forces' bits HEAD's"
        else:
            big = max(abs(v) for v in ref)
            diff = max(abs(a - b) for a, b in zip(got, ref))
            bits = f"forces differ: largest difference {diff / big:.2e} of the largest force"
        print(f"  {who:<9} {f:8.3f} {f / hf:6.3f} {e:8.3f} {e / he:6.3f}   "
              f"energy bits {'HEAD' if same_e else 'DIFFER'}; {bits}")
PY
for who in "${engines[@]}"; do git worktree remove --force "$WORK/tree-$who"; done
