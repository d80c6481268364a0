#!/usr/bin/env bash
# Installs dependencies, builds Semap (Release, ccache when present) and runs the demo:
# a synthetic street through every stage, written to ./out/demo. Extra arguments go to
# `semap demo` (e.g. --frames 50).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j"$(nproc)" --target semap
build/release/app/semap demo "$@"
