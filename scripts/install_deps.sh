#!/usr/bin/env bash
# Installs every Debian 12 package pickplace needs to build, test and benchmark.
# Idempotent and non-interactive; run as root (or through sudo).
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build ccache pkg-config clang-format
  # the structure check and the message generators run on Debian's interpreter
  python3
  # libraries
  libeigen3-dev libpcl-dev liboctomap-dev libfcl-dev libompl-dev libopencv-dev
  libyaml-cpp-dev liborocos-kdl-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # pictures
  graphviz
  # ROS 1 (drivers/ros, optional at build time): rosbag recordings and the live node
  ros-core libroscpp-dev librosbag-storage-dev libsensor-msgs-dev libstd-msgs-dev
  libstd-srvs-dev libvisualization-msgs-dev libtrajectory-msgs-dev libtf2-ros-dev libtf2-msgs-dev
  libpcl-conversions-dev python3-rosmaster
  # message packages for the ROS command-line tools (rostopic, rosservice) on our topics
  python3-sensor-msgs python3-std-srvs python3-trajectory-msgs python3-visualization-msgs
  python3-tf2-msgs
  # fuzzing (libFuzzer) and the thread sanitizer run
  clang
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ "${#missing[@]}" -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages already installed"
  exit 0
fi

echo "install_deps: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
