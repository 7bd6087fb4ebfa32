#!/usr/bin/env bash
# Installs the Debian packages hudor needs, only those missing. Sourced by demo.sh and test.sh.
set -euo pipefail

hudor_packages=(
  cmake ninja-build g++ pkg-config ccache
  libeigen3-dev                      # core: linear algebra
  liburdfdom-dev liburdfdom-tools libtinyxml2-dev  # codegen: URDF parsing (tinyxml2 for element order)
  catch2                             # tests
  libbenchmark-dev                   # bench/
  liborocos-kdl-dev libkdl-parser-dev  # reference kinematics for tests and benchmarks
  libfcl-dev                         # hudor::collision
  libopencv-dev libopencv-contrib-dev  # hudor::vision: ArUco, optical flow, video I/O
  libopencv-dnn-dev                  # hudor::dnn: the ResNet-18 of Image-OT from an ONNX file
  libmujoco-dev libqhull-dev libosmesa6-dev  # hudor::mujoco: simulation, offscreen rendering
  nlohmann-json3-dev                 # calibration / task files
  libroscpp-dev libsensor-msgs-dev libstd-msgs-dev libgeometry-msgs-dev  # hudor::ros: the ROS 1 driver bridge
  python3-genmsg python3-gencpp ros-core  # kinova_msgs generation; roscore / rosmaster for the bridge tests
  python3-numpy python3-pot python3-torch  # reference numbers (POT, PyTorch)
  python3-torchvision                # the ResNet-18 exported to ONNX for the encoder's test
  python3-dev pybind11-dev python3-pybind11 python3-pytest  # the hudor Python module and its tests
  python3-venv python3-pip python3-setuptools python3-wheel  # pip install --no-build-isolation . (offline)
  gnuplot-nox                        # PNG plots
  libopenmpi-dev openmpi-bin         # hudor-train --mpi and its mpirun tests
)

hudor_install_deps() {
  local missing=()
  for p in "${hudor_packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    return 0
  fi
  echo "hudor: installing Debian packages: ${missing[*]}"
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

# Configures (once) and builds the project in build/ (or $HUDOR_BUILD_DIR); only the targets of
# $HUDOR_BUILD_TARGETS (space-separated) when it is set.
hudor_build() {
  local root build
  root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
  build="${HUDOR_BUILD_DIR:-$root/build}"
  if [ ! -f "$build/CMakeCache.txt" ]; then
    cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DHUDOR_WERROR=ON \
      -DCMAKE_CXX_COMPILER_LAUNCHER=ccache "$@"
  fi
  local targets=()
  for t in ${HUDOR_BUILD_TARGETS:-}; do targets+=(--target "$t"); done
  cmake --build "$build" -j "${HUDOR_JOBS:-$(nproc)}" "${targets[@]}"
}
