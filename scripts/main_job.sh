#!/usr/bin/env bash
# The main job. Until the retargeter, safety filter and robot adapter land (issues 4-5), it is the
# best demo that exists: real DDS discovery between separate processes on both vendors, a latency
# probe across them, live introspection, and real recorded human motion (CMU 01_01) replayed as an
# Xsens MVN UDP stream into mvn_gateway, with its drop and latency figures.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=build/release/tools/mimic/mimic
[ -x "$BIN" ] || scripts/build.sh release
DOMAIN="${MIMIC_DOMAIN:-42}"
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; wait "$p" 2>/dev/null || true; done; }
trap cleanup EXIT

echo "== mimic main job: ping (Fast DDS) <-> pong (Cyclone DDS), domain $DOMAIN, loopback only"
MIMIC_DDS=cyclone "$BIN" pong --set dds.domain_id="$DOMAIN" --set name=pong_cyclone --log-level warn &
pids+=($!)
MIMIC_DDS=fast "$BIN" pong --set dds.domain_id="$DOMAIN" --set name=pong_fast --set channel=fast --log-level warn &
pids+=($!)
echo "-- discovered by a third participant:"
"$BIN" topics --set dds.domain_id="$DOMAIN" --set wait_s=1.5 --log-level warn
for pair in "fast:cyclone:" "cyclone:fast:fast"; do
  IFS=: read -r from to channel <<<"$pair"
  echo "-- round trip $from -> $to, 1 KiB x 500:"
  MIMIC_DDS=$from "$BIN" ping --set dds.domain_id="$DOMAIN" --set channel="$channel" --set count=500 \
    --set rate_hz=200 --set payload_bytes=1024 --log-level warn
done
echo "-- round trip fast -> cyclone, 300 KB x 60 at 30 Hz:"
MIMIC_DDS=fast "$BIN" ping --set dds.domain_id="$DOMAIN" --set count=60 --set rate_hz=30 \
  --set payload_bytes=307200 --log-level warn
BENCH=build/release/tests/mvn_gateway/bench/mvn_sustained_bench
if [ -x "$BENCH" ]; then
  for vendor in fast cyclone; do
    echo "-- operator input ($vendor): CMU 01_01 as an MVN stream, 120 Hz real time, 10 s:"
    echo "   mimic_replay -> UDP -> mvn_gateway -> operator/body_pose -> probe"
    "$BENCH" --speed 1 --frames 1200 --vendor "$vendor"
  done
fi
echo "== main job done"
