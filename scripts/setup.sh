#!/usr/bin/env bash
# Installs every Debian 12 package Semap needs to build, test and run. With --cluster, also
# Snakemake and Slurm's tools and daemons (with munge), for `semap workflow` (docs/scale.md);
# the core install does not need them. Quiet and quick when everything is already there; uses
# sudo when not root.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config git
  clang-format clang-tidy
  clang libclang-rt-14-dev libomp-dev  # the sanitize preset: ASan, UBSan and libFuzzer
  libeigen3-dev libopencv-dev libopencv-contrib-dev
  libceres-dev libmaxflow-dev liboctomap-dev libcgal-dev
  libcli11-dev nlohmann-json3-dev libnanoflann-dev zlib1g-dev
  libtorch-dev  # the network unary (CPU)
  libgtest-dev libgmock-dev libbenchmark-dev
  qtbase5-dev libvtk9-dev libvtk9-qt-dev
  xvfb xauth
)
if [ "${1:-}" = "--cluster" ]; then
  packages+=(snakemake slurm-wlm munge)
elif [ $# -gt 0 ]; then
  echo "usage: $0 [--cluster]" >&2
  exit 2
fi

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
