# Sourced by scripts/agreement.sh and scripts/bench-ab.sh: builds the engine at a reference
# commit and the working tree's, for scripts that compare the two.
#
#   build_engines REF WORK    # sets SHA (REF, short), REF_BIN and NEW_BIN
#
# REF is checked out in a git worktree WORK/tree-SHA (kept for the next call) and built in its
# own target folder WORK/target-SHA; the working tree is built in CARGO_TARGET_DIR (default
# target/). NEW_CARGO_ENV (words VAR=value, no spaces within a value) is the environment of
# the working tree's build only, so that a build setting can be compared with the same
# source (give such a build its own CARGO_TARGET_DIR, or cargo rebuilds the default one):
#   NEW_CARGO_ENV="CARGO_PROFILE_RELEASE_CODEGEN_UNITS=1" CARGO_TARGET_DIR=target/cgu1 \
#     scripts/bench-ab.sh HEAD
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
  # shellcheck disable=SC2086 # NEW_CARGO_ENV is a list of words
  env ${NEW_CARGO_ENV:-} cargo build --release -q --bin perinet
  REF_BIN=$work/target-$SHA/release/perinet
  NEW_BIN=$target/release/perinet
}
