#!/usr/bin/env bash
# clang-tidy with the root .clang-tidy over translation units of the release build (configure and
# build it first: scripts/build.sh release). The build's compile database uses GCC's precompiled
# header, which clang cannot read: a copy without it goes to build/tidy/.
#   scripts/check_tidy.sh                 the .cpp files changed against HEAD
#   scripts/check_tidy.sh FILE...         the given files
#   scripts/check_tidy.sh --all           every translation unit (~10-15 s of CPU each, 215 of them)
set -euo pipefail
cd "$(dirname "$0")/.."
[ -f build/release/compile_commands.json ] || { echo "check_tidy: build/release first" >&2; exit 2; }
mkdir -p build/tidy
python3 - <<'PY'
import json, re
cc = json.load(open("build/release/compile_commands.json"))
out = []
for e in cc:
    f = e["file"]
    if "/build/" in f or "/idl/gen/" in f or "cmake/pch" in f:
        continue
    e["command"] = re.sub(r"-include \S*cmake_pch\.hxx", "", e["command"]).replace("-Winvalid-pch", "")
    out.append(e)
json.dump(out, open("build/tidy/compile_commands.json", "w"), indent=1)
PY
if [ "${1:-}" = --all ]; then
  files=$(python3 -c 'import json; print("\n".join(e["file"] for e in json.load(open("build/tidy/compile_commands.json"))))')
elif [ $# -gt 0 ]; then
  files=$(printf '%s\n' "$@")
else
  files=$( (git diff --name-only HEAD; git ls-files --others --exclude-standard) | grep -E '\.cpp$' | sort -u || true)
fi
[ -n "$files" ] || { echo "check_tidy: nothing to check"; exit 0; }
echo "$files" | xargs -P "$(nproc)" -n 1 clang-tidy -p build/tidy --quiet
echo "check_tidy: $(echo "$files" | wc -l) files clean"
