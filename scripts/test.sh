#!/usr/bin/env bash
# Installs dependencies (with the cluster tools, for the workflow test: Snakemake locally and on
# a one-node Slurm cluster), builds everything (Release) and runs the whole test suite with ctest.
# GUI and render tests need an X server, so the suite runs under xvfb-run. Then the readers'
# modules are tested under ASan + UBSan and every reader is fuzzed briefly (scripts/fuzz.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --cluster
cmake --preset release >/dev/null
cmake --build --preset release -j"$(nproc)"
xvfb-run -a -s "-screen 0 1920x1080x24" ctest --preset release -j"$(nproc)"
bash scripts/fuzz.sh --ci
