#!/usr/bin/env bash
# Completes an installed mimic tree (`cmake --install` into PREFIX) with what every image needs and
# stages the three image targets under OUT/stage/{operator,robot,full} (docker/stage.sh each).
# Run by docker/Dockerfile's build stage (OUT=/), and on a host that already has a Release build:
# tests/deploy/compose_netns.sh --from-build, which hands OUT to `podman build --build-context
# build=OUT`, so the runtime targets copy the host's staged trees instead of compiling again.
#   docker/stage-tree.sh SRC PREFIX OUT
#     SRC     the repository (docker/ scripts)       PREFIX  the installed tree (bin/, share/)
set -euo pipefail
src="${1:?usage: stage-tree.sh SRC PREFIX OUT}" prefix="${2:?PREFIX}" out="${3:?OUT}"
[ -d "$prefix/bin" ] || { echo "stage-tree.sh: $prefix/bin missing (cmake --install first)" >&2; exit 1; }
cp /usr/bin/fast-discovery-server "$prefix/bin/"
install -m 0755 "$src/docker/entrypoint.sh" "$prefix/bin/mimic-entrypoint"
install -D -m 0755 "$src/docker/install-runtime.sh" "$prefix/share/mimic/install-runtime.sh"
mkdir -p "$prefix/share/mimic/motion"
cp /usr/share/assimp/models/BVH/01_01.bvh /usr/share/assimp/models/BVH/01_nn.bvh.source.txt \
   "$prefix/share/mimic/motion/"
for t in operator robot full; do "$src/docker/stage.sh" "$t" "$prefix" "$out/stage/$t"; done
