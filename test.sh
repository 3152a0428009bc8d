#!/usr/bin/env bash
# Quick start, command 2: builds (if needed) and runs the whole test suite.
#   ./test.sh            release build (build/release)
#   ./test.sh asan       the same tests under AddressSanitizer + UBSan (build/asan)
set -euo pipefail
cd "$(dirname "$0")"
preset="${1:-release}"
scripts/deps.sh >/dev/null
scripts/build.sh "$preset"
ctest --preset "$preset" "${@:2}"
