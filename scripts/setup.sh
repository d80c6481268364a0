#!/usr/bin/env bash
# Installs every Debian 12 package Semap needs to build, test and run.
# Quiet and quick when everything is already there; uses sudo when not root.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config git
  clang-format clang-tidy
  clang libclang-rt-14-dev libomp-dev  # the sanitize preset: ASan, UBSan and libFuzzer
  libeigen3-dev libopencv-dev libopencv-contrib-dev
  libceres-dev libmaxflow-dev liboctomap-dev libcgal-dev
  libcli11-dev nlohmann-json3-dev libnanoflann-dev zlib1g-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  qtbase5-dev libvtk9-dev libvtk9-qt-dev
  xvfb xauth
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then
  sudo="sudo"
fi

echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "setup: done"
