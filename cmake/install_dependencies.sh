#!/usr/bin/env bash
# Installs what sml needs to build and test on Debian 12 (run as root, apt reachable).
# SPDX-License-Identifier: GPL-3.0-or-later
set -euo pipefail
packages=(build-essential cmake ccache libcgal-dev libeigen3-dev libboost-graph-dev libopencv-dev libtbb-dev
          libgtest-dev nlohmann-json3-dev libcli11-dev libtinygltf-dev libzstd-dev
          # The MPI engine (SML_MPI: mpirun -np P sml label) and its tests.
          openmpi-bin libopenmpi-dev
          # The Python module (SML_PYTHON) and its tests; python3-open3d for the test that labels an Open3D
          # mesh from its arrays (Debian 12 packages no python3-trimesh: that test is skipped).
          pybind11-dev python3-dev python3-numpy python3-pytest python3-open3d)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
