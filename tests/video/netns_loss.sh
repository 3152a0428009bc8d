#!/usr/bin/env bash
# The video path across two network namespaces with random packet loss (docs/video.md).
#
#   robot namespace mimic_vid_robot (10.77.0.1): camera_gateway (pattern) -> video_splitter
#   operator namespace mimic_vid_op (10.77.0.2): viewer (headless, measures)
#   loss: LOSS (default 5 %) of what the operator namespace receives, made with
#     iptables -A INPUT -m statistic --mode random --probability LOSS -j DROP   (inside mimic_vid_op)
#   or, where iptables is not installed, with tests/video/lossy_link (a TUN link that drops the
#   same way: per IP datagram, as the INPUT hook sees reassembled datagrams; --unit packet drops
#   single fragments instead, like radio loss).
#
#   tests/video/netns_loss.sh [--build DIR] [--duration S] [--sizes "640x480 1280x720"]
#       [--loss 0.05] [--configs "reliable_1472 best_effort_65500 ..."] [--vendor fast|cyclone]
#       [--tool auto|iptables|tun] [--unit datagram|packet] [--keep DIR]
#
# A config is <reliability>_<max_message_bytes>: reliability best_effort (Qos video, the default)
# or reliable (splitter and viewer `reliable: true`: lost fragments are repaired), and the largest
# DDS datagram on the operator link (splitter output_max_message_bytes = viewer
# dds.max_message_bytes; the camera -> splitter hop keeps 65500 and shared memory). Needs root (ip netns). Creates and removes (by
# name, also on failure) its namespaces, link and rule. Uses DDS domain 98. Prints figures.
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
# shellcheck source=tests/video/lib.sh
. "$HERE/lib.sh"
# shellcheck source=scripts/netns.sh
. "$ROOT/scripts/netns.sh"
video_defaults
LOSS=0.05
CONFIGS="reliable_1472"
TOOL=auto
UNIT=datagram
WARMUP=5
while [ $# -gt 0 ]; do
  video_option "$@"
  if [ "$VIDEO_SHIFT" -gt 0 ]; then shift "$VIDEO_SHIFT"; continue; fi
  case "$1" in
    --loss) LOSS="$2"; shift 2 ;;
    --configs) CONFIGS="$2"; shift 2 ;;
    --tool) TOOL="$2"; shift 2 ;;
    --unit) UNIT="$2"; shift 2 ;;
    -h|--help) sed -n '2,21p' "$0"; exit 0 ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
done
[ "$(id -u)" = 0 ] || { echo "netns_loss.sh: needs root (ip netns)" >&2; exit 2; }
video_executables
LINK="$BUILD/tests/video/lossy_link"
if [ "$TOOL" = auto ]; then
  if command -v iptables >/dev/null 2>&1 && [ "$UNIT" = datagram ]; then TOOL=iptables; else TOOL=tun; fi
fi
if [ "$TOOL" = iptables ]; then
  command -v iptables >/dev/null 2>&1 || { echo "iptables is not installed (apt-get install iptables), use --tool tun" >&2; exit 2; }
  [ "$UNIT" = datagram ] || { echo "iptables INPUT drops whole datagrams: --unit packet needs --tool tun" >&2; exit 2; }
else
  [ -x "$LINK" ] || { echo "missing $LINK (build the target lossy_link)" >&2; exit 2; }
fi

NSA=mimic_vid_robot
NSB=mimic_vid_op
DEVA=mvid_a
DEVB=mvid_b
IPA=10.77.0.1
IPB=10.77.0.2
WORK="${KEEP:-$(mktemp -d /tmp/mimic_netns.XXXXXX)}"
mkdir -p "$WORK"
PIDS=()
LINKPID=""

cleanup() {
  set +e
  video_stop_pids
  if [ -n "$LINKPID" ]; then kill "$LINKPID" 2>/dev/null; wait "$LINKPID" 2>/dev/null; fi
  netns_pair_down "$NSA" "$NSB"  # the rule and the link go with the namespaces
  [ -z "$KEEP" ] && rm -rf "$WORK"
  return 0
}
trap cleanup EXIT INT TERM

if [ "$TOOL" = iptables ]; then
  # leftovers of an earlier run that was killed hard are removed by name first
  netns_pair_up "$NSA" "$NSB" "$DEVA" "$DEVB" "$IPA" "$IPB"
  netns_loss "$NSB" "$DEVB" "$LOSS"
  LOSSDESC="iptables INPUT statistic random $LOSS in $NSB"
else
  netns_pair_add "$NSA" "$NSB"
  "$LINK" --ns-a "$NSA" --dev-a "$DEVA" --ns-b "$NSB" --dev-b "$DEVB" --loss-ab "$LOSS" --unit "$UNIT" \
    --max-seconds 7200 >"$WORK/lossy_link.out" 2>&1 &
  LINKPID=$!
  for _ in $(seq 50); do grep -q ready "$WORK/lossy_link.out" 2>/dev/null && break; sleep 0.1; done
  grep -q ready "$WORK/lossy_link.out" || { cat "$WORK/lossy_link.out"; exit 1; }
  ip netns exec "$NSA" ip addr add "$IPA" peer "$IPB" dev "$DEVA"
  ip netns exec "$NSB" ip addr add "$IPB" peer "$IPA" dev "$DEVB"
  LOSSDESC="lossy_link (TUN) $LOSS per $UNIT into $NSB (iptables not installed)"
  ip netns exec "$NSA" ip link set "$DEVA" up
  ip netns exec "$NSB" ip link set "$DEVB" up
fi
ip netns exec "$NSA" ip link set "$DEVA" mtu 1500
ip netns exec "$NSB" ip link set "$DEVB" mtu 1500

NS="nl$$"
dds_args() {  # <own address> <max_message_bytes> <shared_memory>
  echo "--set dds.vendor=$VENDOR --set dds.domain_id=98 --set dds.topic_namespace=$NS --set log_level=warn" \
       "--set dds.interfaces=[$1] --set dds.peers=[$IPA,$IPB] --set dds.max_message_bytes=$2" \
       "--set dds.shared_memory=$3"
}
echo "netns: $NSA ($IPA: camera, splitter) -> $NSB ($IPB: viewer), loss: $LOSSDESC"
echo "$SIZES at $RATE fps, ${DURATION} s each after ${WARMUP} s warm-up, DDS $VENDOR, configs: $CONFIGS"
RESULTS=()
for cfg in $CONFIGS; do
  rel="${cfg%_*}"; mmb="${cfg##*_}"
  case "$rel" in reliable) R=true ;; best_effort) R=false ;; *) echo "bad config $cfg" >&2; exit 2 ;; esac
  for size in $SIZES; do
    w="${size%x*}"; h="${size#*x}"
    tag="${cfg}_$size"
    stats="$WORK/viewer_$tag.json"
    # shellcheck disable=SC2046
    ip netns exec "$NSB" "$VIEW" $(dds_args "$IPB" "$mmb" false) --set display.mode=headless --set reliable="$R" \
      --set stats_file="$stats" --set stats_skip_s="$WARMUP" --set duration_s="$DURATION" --set stats_period_s=0 \
      --set first_frame_timeout_s=60 >"$WORK/viewer_$tag.log" 2>&1 &
    vpid=$!; PIDS+=("$vpid")
    # shellcheck disable=SC2046
    ip netns exec "$NSA" "$SPLIT" $(dds_args "$IPA" 65500 true) --set reliable="$R" --set health_period_s=1 \
      --set output_max_message_bytes="$mmb" \
      >"$WORK/splitter_$tag.log" 2>&1 &
    PIDS+=($!)
    # shellcheck disable=SC2046
    ip netns exec "$NSA" "$CAM" $(dds_args "$IPA" 65500 true) --set width="$w" --set height="$h" --set rate_hz="$RATE" \
      >"$WORK/camera_$tag.log" 2>&1 &
    PIDS+=($!)
    video_wait_for "$vpid" $(( (DURATION + WARMUP) * 3 + 60 ))
    video_stop_pids
    if [ ! -s "$stats" ]; then echo "$tag: no statistics"; cat "$WORK/viewer_$tag.log"; exit 1; fi
    RESULTS+=("$cfg|$size|$stats")
  done
done
if [ -n "$LINKPID" ]; then
  kill "$LINKPID" 2>/dev/null || true; wait "$LINKPID" 2>/dev/null || true; LINKPID=""
  echo "lossy_link counters: $(tail -1 "$WORK/lossy_link.out")"
elif [ "$TOOL" = iptables ]; then
  echo "iptables: $(ip netns exec "$NSB" iptables -L INPUT -v -n | grep statistic | awk '{print $1" packets dropped"}')"
fi

python3 - "${RESULTS[@]}" <<'EOF'
import json, sys
print()
print("| config | camera | output | JPEG KB | s | fps | delivered (camera frames) | delivered (stream seq) | p50 ms | p90 ms | p99 ms | max ms |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for arg in sys.argv[1:]:
    cfg, size, path = arg.split("|")
    j = json.load(open(path))
    m = j["marker"]; lat = m["latency_ms"]; lf = j["last_frame"]
    print(f"| {cfg} | {size} | {lf['width']}x{lf['height']} q{lf['quality']} | {lf['jpeg_bytes']/1024:.0f} | "
          f"{j['duration_s']:.0f} | {j['fps']:.1f} | {m.get('delivered_fraction', 0)*100:.1f} % "
          f"({m.get('distinct_frames', 0)}/{m.get('camera_frames', 0)}) | {j['delivered_fraction']*100:.1f} % | "
          f"{lat['p50']:.1f} | {lat['p90']:.1f} | {lat['p99']:.1f} | {lat['max']:.1f} |")
print()
print("goal: >= 90 % of camera frames delivered under 5 % loss")
EOF
