#!/usr/bin/env bash
# The whole test suite, as a new user and CI run it. Installs what the tests need when it is
# missing (Debian packages: lammps for the LAMMPS validation suite, python3-vtk9 for the VTK
# readback tests, openmpi-bin for the MPI run), then runs every test in release mode.
set -euo pipefail
cd "$(dirname "$0")/.."

need=()
command -v lmp >/dev/null 2>&1 || need+=(lammps)
command -v mpirun >/dev/null 2>&1 || need+=(openmpi-bin)
/usr/bin/python3 -c "import vtk" >/dev/null 2>&1 || need+=(python3-vtk9)
if [ ${#need[@]} -gt 0 ]; then
  echo "installing: ${need[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need[@]}" >/dev/null
fi

cargo test --release "$@"
