#!/usr/bin/env bash
# Glass-to-glass latency of the video path on one host (docs/video.md):
#   camera_gateway (time-stamped test pattern, 30 fps) -> video_splitter -> viewer (headless)
# for each camera size, sustained for DURATION seconds after a warm-up. The viewer reads the
# capture stamp back from the decoded pixels (the marker), so the latency is capture -> decoded.
#
#   tests/video/glass_to_glass.sh [--build DIR] [--duration S] [--sizes "640x480 1280x720"]
#                                 [--vendor fast|cyclone] [--window] [--keep DIR]
#
# --window shows the stream in an SDL window on an Xvfb server this script starts (and kills),
# adding the present step. Uses DDS domain 97 and its own topic namespace; starts and stops (by
# PID) only its own processes. Prints figures, never fails on a time (exit 0 unless a run broke).
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
# shellcheck source=tests/video/lib.sh
. "$HERE/lib.sh"
video_defaults
WINDOW=0
WARMUP=3
while [ $# -gt 0 ]; do
  video_option "$@"
  if [ "$VIDEO_SHIFT" -gt 0 ]; then shift "$VIDEO_SHIFT"; continue; fi
  case "$1" in
    --window) WINDOW=1; shift ;;
    -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
done
video_executables
WORK="${KEEP:-$(mktemp -d /tmp/mimic_g2g.XXXXXX)}"
mkdir -p "$WORK"
PIDS=()
XPID=""
cleanup() {
  video_stop_pids
  if [ -n "$XPID" ]; then kill "$XPID" 2>/dev/null || true; wait "$XPID" 2>/dev/null || true; fi
  [ -z "$KEEP" ] && rm -rf "$WORK"
  return 0
}
trap cleanup EXIT INT TERM

VIEW_DISPLAY=(--set display.mode=headless)
if [ "$WINDOW" = 1 ]; then
  command -v Xvfb >/dev/null || { echo "--window needs Xvfb" >&2; exit 2; }
  for n in $(seq 170 190); do
    [ -e "/tmp/.X11-unix/X$n" ] || [ -e "/tmp/.X$n-lock" ] && continue
    Xvfb ":$n" -screen 0 1280x720x24 -nolisten tcp >"$WORK/xvfb.log" 2>&1 &
    XPID=$!
    for _ in $(seq 50); do [ -e "/tmp/.X11-unix/X$n" ] && break; sleep 0.1; done
    if [ -e "/tmp/.X11-unix/X$n" ]; then export DISPLAY=":$n"; break; fi
    kill "$XPID" 2>/dev/null || true; XPID=""
  done
  [ -n "$XPID" ] || { echo "Xvfb did not start" >&2; exit 2; }
  VIEW_DISPLAY=(--set display.mode=window --set display.fullscreen=true --set display.renderer=software)
fi

NS="g2g$$"
COMMON=(--set dds.vendor="$VENDOR" --set dds.domain_id=97 --set dds.topic_namespace="$NS" --set log_level=warn)
echo "glass-to-glass: $SIZES at $RATE fps, ${DURATION} s each after ${WARMUP} s warm-up, DDS $VENDOR, one host ($(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg))"
RESULTS=()
for size in $SIZES; do
  w="${size%x*}"; h="${size#*x}"
  stats="$WORK/viewer_$size.json"
  PIDS=()
  "$VIEW" "${COMMON[@]}" "${VIEW_DISPLAY[@]}" --set stats_file="$stats" --set stats_skip_s="$WARMUP" \
    --set duration_s="$DURATION" --set stats_period_s=0 --set first_frame_timeout_s=60 >"$WORK/viewer_$size.log" 2>&1 &
  vpid=$!; PIDS+=("$vpid")
  "$SPLIT" "${COMMON[@]}" >"$WORK/splitter_$size.log" 2>&1 &
  PIDS+=($!)
  "$CAM" "${COMMON[@]}" --set source=pattern --set width="$w" --set height="$h" --set rate_hz="$RATE" \
    >"$WORK/camera_$size.log" 2>&1 &
  PIDS+=($!)
  # The viewer ends by itself after warm-up + duration (bounded: give up after 3x).
  video_wait_for "$vpid" $(( (DURATION + WARMUP) * 3 + 30 ))
  video_stop_pids
  if [ ! -s "$stats" ]; then echo "$size: no statistics (see $WORK/viewer_$size.log)"; cat "$WORK/viewer_$size.log"; exit 1; fi
  RESULTS+=("$size=$stats")
done

python3 - "${RESULTS[@]}" <<'EOF'
import json, sys
rows = []
print()
print("| camera | output | JPEG KB | s | frames | fps | delivered (camera frames) | delivered (stream seq) | p50 ms | p90 ms | p99 ms | max ms | decode ms p50 |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for arg in sys.argv[1:]:
    size, path = arg.split("=", 1)
    j = json.load(open(path))
    m = j["marker"]
    lat = m["latency_ms"]
    lf = j["last_frame"]
    print(f"| {size} | {lf['width']}x{lf['height']} q{lf['quality']} | {lf['jpeg_bytes']/1024:.0f} | {j['duration_s']:.0f} | "
          f"{j['frames_decoded']} | {j['fps']:.1f} | {m.get('delivered_fraction', 0)*100:.2f} % "
          f"({m.get('distinct_frames', 0)}/{m.get('camera_frames', 0)}) | {j['delivered_fraction']*100:.2f} % | "
          f"{lat['p50']:.1f} | {lat['p90']:.1f} | {lat['p99']:.1f} | {lat['max']:.1f} | {j['decode_ms']['p50']:.2f} |")
    if "present_latency_ms" in j:
        p = j["present_latency_ms"]
        print(f"|  | (window: capture -> presented) | | | | | | | {p['p50']:.1f} | {p['p90']:.1f} | {p['p99']:.1f} | {p['max']:.1f} | |")
    rows.append((size, lat["p99"]))
print()
for size, p99 in rows:
    if size == "1280x720":
        print(f"goal p99 < 30 ms at 720p: {'met' if p99 < 30 else 'NOT met'} ({p99:.1f} ms)")
EOF
