#!/usr/bin/env bash
# Installs the Debian 12 packages pfem_cut needs, only those that are missing.
set -euo pipefail
# libopenblas0-serial replaces the reference BLAS under UMFPACK (about 25% faster
# linear solves, doc/performance.md); the results agree to 1e-9.
# python3-h5py, paraview with python3-paraview (pvbatch, and VTK 9.2's Python modules) and xvfb
# run the readers_* tests (tests/readers/): the outputs read back by VTK, h5py and ParaView.
# openmpi-bin: mpiexec for the runs and tests on several MPI ranks (libdeal.ii-dev brings
# Open MPI's libraries; the launcher is named here so that it is there).
# Not python3-vtk9: Debian 12 lets it and python3-paraview not be installed together (each
# removes the other), and python3-paraview brings VTK's XML readers too.
packages="libdeal.ii-dev libcgal-dev libeigen3-dev libopenblas0-serial numdiff python3-matplotlib cmake g++ make
  python3-h5py paraview python3-paraview xvfb openmpi-bin"
missing=""
for p in $packages; do
  dpkg -s "$p" >/dev/null 2>&1 || missing="$missing $p"
done
if [ -n "$missing" ]; then
  echo "Installing:$missing"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $missing
fi
