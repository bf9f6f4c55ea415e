#!/usr/bin/env bash
# Installs every Debian package debrislab needs to build, test and run. Idempotent: packages already
# present are skipped, and apt is only called when something is missing. Needs root (or sudo).
set -euo pipefail

packages=(
  # toolchain
  g++ cmake ninja-build pkg-config git clang-format
  # sim
  libeigen3-dev libhdf5-dev hdf5-tools
  # render: Debian's VTK is an X build; the project makes its own EGL / OSMesa context (see docs/rendering.md)
  libvtk9-dev libegl-dev libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1 libosmesa6 libosmesa6-dev
  libcgal-dev zlib1g-dev
  # scene files, command line, formatting, data out
  libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev
  # report (libboost-dev: Boost.Math's t distribution for the claims)
  libboost-dev libcairo2-dev libpango1.0-dev poppler-utils fonts-dejavu-core libjs-three
  # tests
  catch2 chromium libxdmf-dev
  # sweep over MPI ranks (mpirun, srun)
  libopenmpi-dev openmpi-bin
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -q
# --no-install-recommends matters: recommends of some packages (paraview, liggghts) remove libvtk9-dev
$sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
