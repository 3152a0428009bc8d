#!/bin/sh
# Runtime stage of docker/Dockerfile: installs the Debian packages docker/stage.sh listed for this
# image target (no recommends), then drops apt's lists and caches and the package docs.
set -eu
list=/opt/mimic/share/mimic/runtime-packages.txt
apt-get update -qq
xargs -a "$list" apt-get install -y -qq --no-install-recommends
rm -rf /var/lib/apt/lists/* /var/cache/apt/*.bin /usr/share/doc/* /usr/share/man/*
echo "install-runtime.sh: $(wc -l < "$list") packages from $list"
