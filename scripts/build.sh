#!/usr/bin/env bash
# Configures and builds one CMake preset (default: release); further arguments are targets
# (default: all, i.e. also tests and benchmarks).
#   scripts/build.sh release mimic_executables     the shipped executables only (./setup.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-release}"
targets=()
for t in "${@:2}"; do targets+=(--target "$t"); done
cmake --preset "$preset" >/dev/null
cmake --build --preset "$preset" -j "$(nproc)" "${targets[@]}"
