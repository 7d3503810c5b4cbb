#!/usr/bin/env bash
# Installs every Debian 12 package that DrawerBench needs to build, test and run its GUI.
# Idempotent and non-interactive; uses sudo when not run as root.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build ccache pkg-config git clang-format clang-tidy
  clang libclang-rt-14-dev  # libFuzzer targets (-DDRAWERBENCH_FUZZ=ON)
  # Qt6 (Widgets, OpenGLWidgets, Concurrent, Test, PrintSupport are in qt6-base-dev / libqt6opengl6-dev;
  # Svg for the force plot's SVG export)
  qt6-base-dev qt6-base-dev-tools libqt6opengl6-dev libqcustomplot-dev qt6-svg-dev
  # 3D, perception, calibration
  libvtk9-dev libpcl-dev libopencv-dev libopencv-contrib-dev libeigen3-dev libceres-dev libembree-dev
  liburdfdom-dev
  # networking, data, CLI, logging
  libasio-dev libmodbus-dev nlohmann-json3-dev libspdlog-dev libfmt-dev libcli11-dev
  libsqlite3-dev sqlite3
  # ROS 1 camera sources (core/camera, DRAWERBENCH_WITH_ROS): Debian's Noetic-era roscpp,
  # rosbag_storage and message headers; rosmaster for the live-topic test
  libroscpp-dev librosbag-storage-dev libsensor-msgs-dev libstd-msgs-dev libgeometry-msgs-dev python3-rosmaster
  # the Debian package (packaging/check-package.sh): shlibdeps, desktop entry, AppStream
  dpkg-dev file desktop-file-utils appstream
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # headless GUI runs
  xvfb xauth libgl1-mesa-dri libglx-mesa0 mesa-utils
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "install-deps.sh: not root and sudo is missing; run it as root" >&2; exit 1
  fi
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps.sh: all ${#packages[@]} packages already installed"
  exit 0
fi

echo "install-deps.sh: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps.sh: done"
