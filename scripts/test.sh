#!/usr/bin/env bash
# The whole test suite, as a new user and CI run it. Installs what the tests need when it is
# missing (Debian packages: lammps for the LAMMPS validation suite, python3-vtk9 for the VTK
# readback tests, openmpi-bin for the MPI run, python3-venv for the Python package's
# virtualenv), then runs every Rust test of the workspace in release mode (the engine and the
# studies crate, whose reduced studies take about a minute) and the Python package's tests:
# a virtualenv under the target folder (maturin, numpy, pytest, pandas from PyPI, nothing
# installed globally), `pip install ./python` into it, pytest.
set -euo pipefail
cd "$(dirname "$0")/.."

need=()
command -v lmp >/dev/null 2>&1 || need+=(lammps)
command -v mpirun >/dev/null 2>&1 || need+=(openmpi-bin)
/usr/bin/python3 -c "import vtk" >/dev/null 2>&1 || need+=(python3-vtk9)
python3 -c "import ensurepip, venv" >/dev/null 2>&1 || need+=(python3-venv)
if [ ${#need[@]} -gt 0 ]; then
  echo "installing: ${need[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need[@]}" >/dev/null
fi

cargo test --release --workspace --exclude perinet-python "$@"

# The Python package. The wheel builds with the workspace's Cargo.lock into the same target
# folder, so it reuses the engine's compiled dependencies.
target="$(realpath -m "${CARGO_TARGET_DIR:-target}")"
venv="$target/pyenv"
if ! "$venv/bin/python" -c "import maturin, numpy, pytest, pandas" >/dev/null 2>&1; then
  echo "creating $venv (maturin, numpy, pytest, pandas)"
  rm -rf "$venv"
  python3 -m venv "$venv"
  "$venv/bin/python" -m pip install -q --upgrade pip
  "$venv/bin/python" -m pip install -q "maturin>=1.9.4,<2" numpy pytest pandas
fi
PATH="$venv/bin:$PATH" CARGO_TARGET_DIR="$target" \
  "$venv/bin/python" -m pip install -q --no-build-isolation --force-reinstall --no-deps ./python
PERINET_BIN="$target/release/perinet" CARGO_TARGET_DIR="$target" \
  "$venv/bin/python" -m pytest -q python/tests
