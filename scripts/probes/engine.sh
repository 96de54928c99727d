# shellcheck shell=bash
# Sourced by the probe scripts (scripts/probe-*.sh): a probe engine, HEAD with one of the
# patches here, built in a git worktree beside HEAD's own engine.
#
#   probe_tree NAME     # WORK=target/probe-NAME; HEAD + scripts/probes/NAME.patch in the
#                       # worktree WORK/tree (a previous one removed first)
#   probe_engine NAME   # probe_tree NAME, built into WORK/target (PROBE: its perinet);
#                       # HEAD's engine built into target/ as usual
#   probe_done          # removes the worktree
#   probe_worktree DIR [NAME]
#                       # HEAD in the worktree DIR (a previous one removed first), with
#                       # scripts/probes/NAME.patch applied when NAME is given
#   probe_test_tree NAME
#                       # HEAD in the worktree WORK/tree with scripts/probes/NAME.rs as its
#                       # test tests/probe_NAME.rs (and the helper module beside it), built
#                       # into WORK/target
#   probe_test NAME [VAR=VALUE...]
#                       # runs that test (ignored unless asked for) with the variables set,
#                       # printing its output
#   probe_checkpoint    # CHECKPOINT: PERINET_PROBE_CHECKPOINT's file, or else the last
#                       # checkpoint (at 80 ns) of the default run on THREADS threads at
#                       # HEAD's engine, run into WORK/run
probe_worktree() {
  if [ -d "$1" ]; then
    git worktree remove --force "$1"
  fi
  git worktree add --detach "$1" HEAD >/dev/null
  if [ $# -gt 1 ]; then
    git -C "$1" apply "$PWD/scripts/probes/$2.patch"
  fi
}
probe_tree() {
  WORK=$(realpath -m "${CARGO_TARGET_DIR:-target}")/probe-$1
  mkdir -p "$WORK"
  probe_worktree "$WORK/tree" "$1"
}
probe_engine() {
  probe_tree "$1"
  (cd "$WORK/tree" && CARGO_TARGET_DIR="$WORK/target" cargo build --release -q --bin perinet)
  cargo build --release -q --bin perinet
  # shellcheck disable=SC2034 # read by the scripts that source this
  PROBE=$WORK/target/release/perinet
}
probe_done() {
  git worktree remove --force "$WORK/tree"
}
probe_test_tree() {
  probe_worktree "$WORK/tree"
  probe_copy_test "$WORK/tree" "$1"
  (cd "$WORK/tree" && CARGO_TARGET_DIR="$WORK/target" cargo test --release -q \
    --test "probe_$1" --no-run)
}
# (probe_copy_test DIR NAME: scripts/probes/NAME.rs into DIR/tests/probe_NAME.rs, with the
# probes' shared module scripts/probes/at_checkpoint.rs as DIR/tests/at_checkpoint/mod.rs)
probe_copy_test() {
  cp "scripts/probes/$2.rs" "$1/tests/probe_$2.rs"
  mkdir -p "$1/tests/at_checkpoint"
  cp scripts/probes/at_checkpoint.rs "$1/tests/at_checkpoint/mod.rs"
}
probe_test() {
  local name=$1
  shift
  (cd "$WORK/tree" && env "$@" CARGO_TARGET_DIR="$WORK/target" cargo test --release -q \
    --test "probe_$name" -- --ignored --nocapture 2>&1)
}
probe_checkpoint() {
  CHECKPOINT=${PERINET_PROBE_CHECKPOINT:-}
  if [ -z "$CHECKPOINT" ]; then
    cargo build --release -q --bin perinet
    rm -rf "$WORK/run"
    echo "the default run at HEAD's engine into $WORK/run, for its last checkpoint"
    ./target/release/perinet run --out "$WORK/run" --quiet --threads "$THREADS" >/dev/null
    CHECKPOINT=$WORK/run/checkpoint.bin
  fi
  CHECKPOINT=$(realpath "$CHECKPOINT")
}
