#!/usr/bin/env bash
# Prints the Debian packages that provide the shared libraries the executables in DIR link
# directly (ELF NEEDED entries), one per line; apt pulls their own dependencies. The runtime stage
# of docker/Dockerfile installs exactly these (docker/stage.sh adds the ones loaded with dlopen).
#   docker/runtime-packages.sh /opt/mimic/bin
set -euo pipefail
dir="${1:?usage: runtime-packages.sh DIR}"
# ldd resolves the paths; keep only the libraries an executable names itself
libs=$(for f in "$dir"/*; do
  [ "$(head -c 4 "$f" | od -An -c | tr -d ' ')" = '177ELF' ] || continue   # scripts need no libraries
  needed=$(readelf -d "$f" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p')
  ldd "$f" | awk -v n="$needed" 'BEGIN{split(n, a, "\n"); for (i in a) want[a[i]] = 1} ($1 in want) && /=> \//{print $3}'
done | sort -u)
[ -n "$libs" ] || { echo "runtime-packages.sh: no shared libraries found under $dir" >&2; exit 1; }
owner() {  # dpkg records a library under /lib or /usr/lib (merged /usr): try the path as given, then the other
  local p="$1" alt
  case "$p" in /usr/lib/*) alt="${p#/usr}" ;; /lib/*) alt="/usr$p" ;; *) alt="$p" ;; esac
  for q in "$p" "$alt" "$(readlink -f "$p")" "$(readlink -f "$p" | sed 's,^/usr/lib/,/lib/,')"; do
    dpkg -S "$q" 2>/dev/null | head -1 | cut -d: -f1 && return 0
  done
  echo "runtime-packages.sh: no package owns $p" >&2
  return 1
}
missing=0
for l in $libs; do owner "$l" || missing=1; done | sort -u
exit $missing
