#!/usr/bin/env bash
# Installs dependencies, builds Semap (Release, ccache when present) and runs the demo:
# a synthetic street through every stage, written to ./out/demo, ending with its report
# (out/demo/report/index.html; drawn offscreen, under xvfb-run when there is no display).
# Extra arguments go to `semap demo` (e.g. --frames 50).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j"$(nproc)" --target semap
if [ -z "${DISPLAY:-}" ] && command -v xvfb-run >/dev/null; then
  exec xvfb-run -a -s "-screen 0 1920x1080x24" build/release/app/semap demo "$@"
fi
build/release/app/semap demo "$@"
