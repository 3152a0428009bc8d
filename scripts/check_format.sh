#!/usr/bin/env bash
# Checks the layout of the C/C++ sources against .clang-format (clang-format 14, Debian 12).
#   scripts/check_format.sh            every tracked source (CI; ~1 s)
#   scripts/check_format.sh --changed  only the files changed against HEAD (before a commit)
#   scripts/check_format.sh --fix      rewrite the changed files in place
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-all}
case "$mode" in
  all) files=$(git ls-files '*.cpp' '*.hpp' '*.c' '*.h') ;;
  --changed|--fix) files=$( (git diff --name-only HEAD; git ls-files --others --exclude-standard) |
                            grep -E '\.(cpp|hpp|c|h)$' | sort -u | while read -r f; do [ -f "$f" ] && echo "$f"; done) ;;
  *) echo "usage: $0 [--changed|--fix]" >&2; exit 2 ;;
esac
[ -n "$files" ] || { echo "check_format: no sources to check"; exit 0; }
if [ "$mode" = --fix ]; then
  echo "$files" | xargs clang-format -i
  exit 0
fi
if ! echo "$files" | xargs clang-format --dry-run -Werror; then
  echo "check_format: the files above differ from .clang-format (scripts/check_format.sh --fix)" >&2
  exit 1
fi
echo "check_format: $(echo "$files" | wc -l) files formatted"
