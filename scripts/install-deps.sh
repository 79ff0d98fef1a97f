#!/usr/bin/env bash
# Installs everything sph needs to build, test, benchmark, run and plot, on Debian 12.
# This is the one list of system packages: README and .ci/run both call this script.
set -euo pipefail

PACKAGES=(
  build-essential   # g++ 12, make, libgomp (OpenMP)
  cmake             # >= 3.20
  git
  ca-certificates
  libeigen3-dev     # vectors and small matrices
  doctest-dev       # tests
  libbenchmark-dev  # bench/
  libnanoflann-dev  # k-d tree neighbour search
  libtomlplusplus-dev  # scene files of the dam-break example
  libcli11-dev      # command line of the dam-break example (CLI11, header-only)
  nlohmann-json3-dev  # run.json of the dam-break example (nlohmann/json, header-only)
  python3
  python3-numpy
  python3-vtk9      # reading the VTK output in validation scripts
  xvfb xauth        # rendering snapshots headlessly (examples/dambreak/render_snapshots.py)
  gnuplot-nox       # validation plots
  doxygen           # optional API reference (target sph_doc)
  clang             # fuzz targets (fuzz/, scripts/fuzz.sh): clang++ 14
  libclang-rt-14-dev  # libFuzzer, AddressSanitizer and UBSan runtimes for clang 14
  libfuzzer-14-dev  # libFuzzer's headers and library (as the issue names it)
  libomp-14-dev     # LLVM OpenMP and its Archer tool, for ThreadSanitizer (scripts/tsan.sh)
  libopenmpi-dev openmpi-bin  # the optional distributed layer (SPH_WITH_MPI) and its tests
)

SUDO=()
if [[ "$(id -u)" -ne 0 ]]; then
  SUDO=(sudo)
fi

export DEBIAN_FRONTEND=noninteractive
"${SUDO[@]}" apt-get update
"${SUDO[@]}" apt-get install -y --no-install-recommends "${PACKAGES[@]}"
