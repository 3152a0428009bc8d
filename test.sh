#!/usr/bin/env bash
# Quick start, command 2: builds (if needed) and runs the whole test suite.
#   ./test.sh            release build (build/release)
#   ./test.sh asan       the same tests under AddressSanitizer + UBSan (build/asan)
#   ./test.sh release -R record     extra arguments go to ctest
# With CI=true a skipped test fails the run unless tests/skip_allowlist.txt names it with a reason
# (tests/check_skips.py reads ctest's JUnit report, out/ctest-<preset>.xml).
set -euo pipefail
cd "$(dirname "$0")"
preset="${1:-release}"
scripts/deps.sh >/dev/null
scripts/build.sh "$preset"
if [ "${CI:-}" != "true" ]; then
  exec ctest --preset "$preset" "${@:2}"
fi
mkdir -p out
junit="$PWD/out/ctest-$preset.xml"
rc=0
ctest --preset "$preset" --output-junit "$junit" "${@:2}" || rc=$?
tests/check_skips.py "$junit" || rc=1
exit "$rc"
