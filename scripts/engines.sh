# Sourced by scripts/agreement.sh and scripts/bench-ab.sh: builds the engine at a reference
# commit and the working tree's, for scripts that compare the two.
#
#   build_engines REF WORK    # sets SHA (REF, short), REF_BIN and NEW_BIN
#
# REF is checked out in a git worktree WORK/tree-SHA (kept for the next call) and built in its
# own target folder WORK/target-SHA; the working tree is built in CARGO_TARGET_DIR (default
# target/).
build_engines() {
  local ref=$1 work=$2 target tree
  target=$(realpath -m "${CARGO_TARGET_DIR:-target}")
  mkdir -p "$work"
  SHA=$(git rev-parse --short "$ref")
  tree=$work/tree-$SHA
  if [ ! -d "$tree" ]; then
    git worktree add --detach "$tree" "$SHA" >/dev/null
  fi
  (cd "$tree" && CARGO_TARGET_DIR="$work/target-$SHA" cargo build --release -q --bin perinet)
  cargo build --release -q --bin perinet
  REF_BIN=$work/target-$SHA/release/perinet
  NEW_BIN=$target/release/perinet
}
