#!/usr/bin/env bash
# Per-hop latency report of a two-host run (docs/latency.md, "Per-hop latency"): regenerates
# docs/latency/report.md and its PNGs with one command. Builds nothing.
#
#   scripts/latency_report.sh [--build DIR] [--seconds S] [--variants "fast cyclone mixed fast_loss5"]
#                             [--out DIR] [--allow-dirty]
#
# The report names the commit it measured: with uncommitted changes in the tree the script refuses
# to write into docs/latency (commit first; --allow-dirty for a scratch run, marked in the report).
# Two "hosts" = two network namespaces joined by a veth link, unicast DDS peers, no multicast, no
# shared memory across them:
#   operator mimic_lat_op (10.79.0.1): mimic_replay (CMU 01_01 as MVN UDP) -> mvn_gateway -> retargeter;
#                                      viewer (headless, publishes operator/view_presented);
#                                      mimic latency (the measurement, ddsperf ping)
#   robot    mimic_lat_rb (10.79.0.2): safety_filter -> robot_adapter (kinematic);
#                                      camera_gateway (pattern) -> video_splitter;
#                                      mimic pong (clock offset), ddsperf pong (raw DDS baseline)
# Variants: fast (Fast DDS both sides), cyclone (Cyclone both), mixed (operator Fast, robot
# Cyclone), fast_loss5 (Fast, 5 % random loss on what each side receives: iptables statistic).
# Needs root. Creates and removes (by name, also on failure) its namespaces, link and rules; starts
# and stops its own processes by PID.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
BUILD=build/release SECS=20 VARIANTS="fast cyclone mixed fast_loss5" OUT=docs/latency DIRTY_OK=0
while [ $# -gt 0 ]; do
  case "$1" in
    --build) BUILD="$2"; shift 2 ;;
    --seconds) SECS="$2"; shift 2 ;;
    --variants) VARIANTS="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    --allow-dirty) DIRTY_OK=1; shift ;;
    -h|--help) sed -n 2,25p "$0"; exit 0 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
[ "$(id -u)" -eq 0 ] || { echo "needs root (ip netns, iptables)" >&2; exit 2; }
if [ "$DIRTY_OK" = 0 ] && ! git -C "$ROOT" diff --quiet HEAD 2>/dev/null; then
  echo "latency_report.sh: the tree has uncommitted changes; the report must name what it measured: commit first (or --allow-dirty)" >&2
  exit 2
fi
# what is measured, before the run rewrites docs/latency
commit=$(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown)
git -C "$ROOT" diff --quiet HEAD 2>/dev/null || commit="$commit (+ uncommitted changes)"
B=$(cd "$BUILD" && pwd) || { echo "no build dir $BUILD" >&2; exit 2; }
declare -A EXE=(
  [mimic]=$B/tools/mimic/mimic [replay]=$B/tools/replay/mimic_replay [mvn_gateway]=$B/components/mvn_gateway/mvn_gateway
  [retargeter]=$B/components/retargeter/retargeter [safety_filter]=$B/components/safety_filter/safety_filter
  [robot_adapter]=$B/components/robot_adapter/robot_adapter [camera_gateway]=$B/components/camera_gateway/camera_gateway
  [video_splitter]=$B/components/video_splitter/video_splitter [viewer]=$B/components/viewer/viewer)
for k in "${!EXE[@]}"; do [ -x "${EXE[$k]}" ] || { echo "missing ${EXE[$k]} (build target $k)" >&2; exit 2; }; done
"${EXE[mimic]}" latency --help >/dev/null 2>&1 || { echo "${EXE[mimic]} has no 'latency' command: rebuild target mimic" >&2; exit 2; }
"${EXE[viewer]}" --print-config | grep -q '^presented_topic:' || { echo "viewer without presented_topic: rebuild target viewer" >&2; exit 2; }
command -v iptables >/dev/null || echo "warning: iptables missing: loss variants run without loss" >&2
DDSPERF=$(command -v ddsperf || true)
[ -n "$DDSPERF" ] || echo "warning: ddsperf missing (cyclonedds-tools): the report says so" >&2

# shellcheck source=netns.sh
source "$(dirname "$0")/netns.sh"
OP=mimic_lat_op RB=mimic_lat_rb OPA=10.79.0.1 RBA=10.79.0.2
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
LOGS=$(mktemp -d /tmp/mimic_latency_report.XXXXXX)
export MIMIC_STATE_DIR="$LOGS/state"  # a fresh deployment: its own e-stop state
pids=()
step() { echo "[$(date +%H:%M:%S)] $*"; }
stop_pids() {
  local p
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null || true
    wait "$p" 2>/dev/null || true
  done
  pids=()
}
rules() {  # add|del
  local f=netns_loss; [ "$1" = del ] && f=netns_loss_clear
  $f "$RB" mlat_rb 0.05 2>/dev/null || true
  $f "$OP" mlat_op 0.05 2>/dev/null || true
}
cleanup() {
  stop_pids
  if ip netns list | grep -qw "$OP"; then rules del; fi
  netns_pair_down "$OP" "$RB"
}
trap 'cleanup; echo "logs: $LOGS"' EXIT
trap 'exit 130' INT TERM
cleanup
step "namespaces $OP ($OPA) and $RB ($RBA), veth mlat_op/mlat_rb"
netns_pair_up "$OP" "$RB" mlat_op mlat_rb "$OPA" "$RBA"

cyclone_xml() {  # own address -> file
  local f=$LOGS/cyclone_$1.xml
  echo "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface address=\"$1\"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>15</MaxAutoParticipantIndex><Peers><Peer address=\"$OPA\"/><Peer address=\"$RBA\"/></Peers></Discovery></Domain></CycloneDDS>" >"$f"
  echo "$f"
}
RB_XML=$(cyclone_xml $RBA)

run_variant() {  # name vendor_operator vendor_robot loss(0|1) domain
  local name=$1 vop=$2 vrb=$3 loss=$4 dom=$5 dpd=$(($5 + 1)) L=$LOGS/$1
  mkdir -p "$L"
  local note="operator $vop, robot $vrb$([ "$loss" = 1 ] && echo ', 5 % loss each way' || true)"
  step "variant $name: $note (domain $dom, ddsperf domain $dpd)"
  dds() {  # vendor, own address
    echo --set dds.vendor="$1" --set dds.domain_id="$dom" --set dds.interfaces=[$2] \
         --set dds.peers=[$OPA,$RBA] --set dds.multicast=false --set dds.shared_memory=false \
         --set dds.lease_duration_s=3 --log-level warn
  }
  local OPD RBD
  OPD=$(dds "$vop" $OPA)
  RBD=$(dds "$vrb" $RBA)
  [ "$loss" = 1 ] && command -v iptables >/dev/null && rules add
  run_ns() { local ns=$1 log=$2; shift 2; ip netns exec "$ns" "$@" >"$L/$log.log" 2>&1 & pids+=($!); }
  # shellcheck disable=SC2086
  {
    run_ns "$RB" robot_adapter "${EXE[robot_adapter]}" $RBD --set backend=kinematic --set camera_rate_hz=0 --set speech_dir="$L/speech"
    run_ns "$RB" safety_filter "${EXE[safety_filter]}" $RBD
    run_ns "$RB" camera_gateway "${EXE[camera_gateway]}" $RBD --set source=pattern --set width=320 --set height=240 --set rate_hz=30
    run_ns "$RB" video_splitter "${EXE[video_splitter]}" $RBD --set eye_width=320 --set eye_height=360
    run_ns "$RB" pong "${EXE[mimic]}" pong $RBD
    run_ns "$OP" retargeter "${EXE[retargeter]}" $OPD
    run_ns "$OP" mvn_gateway "${EXE[mvn_gateway]}" $OPD --set bind_address=127.0.0.1 --set port=9763
    run_ns "$OP" viewer "${EXE[viewer]}" $OPD --set display.mode=headless --set stats_period_s=0
  }
  if [ -n "$DDSPERF" ]; then
    ip netns exec "$RB" env CYCLONEDDS_URI="file://$RB_XML" "$DDSPERF" -i "$dpd" pong >"$L/ddsperf_pong.log" 2>&1 &
    pids+=($!)
  fi
  # the safety filter and the robot adapter start disabled: the operator's enable, confirmed by both
  # shellcheck disable=SC2086
  ip netns exec "$OP" "${EXE[safety_estop]}" $OPD --set action=enable --set source=latency_report \
    --set 'confirm=[safety_filter,robot_adapter]' --set wait_s=30 >"$L/enable.log" 2>&1 ||
    echo "   the operator's enable was not confirmed ($L/enable.log)"
  local lat=$L/latency.txt
  # shellcheck disable=SC2086
  ip netns exec "$OP" "${EXE[mimic]}" latency $OPD --set log_level=info --set duration_s=$((SECS + 2)) --set skip_s=1 \
    --set label="$name" --set note="$note" --set summary_json="$OUT/$name.json" \
    --set cdf_png="$OUT/${name}_cdf.png" --set timeseries_png="$OUT/${name}_timeseries.png" \
    --set clock.discovery_timeout_s=10 --set ddsperf.enabled=true --set ddsperf.exe="${DDSPERF:-ddsperf}" \
    --set ddsperf.domain_id=$dpd --set ddsperf.interfaces=[$OPA] --set ddsperf.peers=[$OPA,$RBA] \
    --set ddsperf.rate_hz=100 --set ddsperf.duration_s="$SECS" >"$lat" 2>"$L/latency.log" &
  local latpid=$!
  pids+=($latpid)
  for _ in $(seq 300); do grep -q '^measuring' "$lat" 2>/dev/null && break; kill -0 $latpid 2>/dev/null || break; sleep 0.1; done
  grep -q '^measuring' "$lat" || { echo "mimic latency did not start:"; cat "$L/latency.log"; return 1; }
  grep -h "clock offset" "$L/latency.log" | tail -1 | sed 's/^/    /' || true
  step "  $SECS s of CMU 01_01 at 120 Hz; 30 fps 320x240 test pattern"
  # shellcheck disable=SC2086
  ip netns exec "$OP" "${EXE[replay]}" $OPD --set destination_port=9763 --set end_frame=$((SECS * 120 - 1)) \
    >"$L/replay.log" 2>&1 &
  local rp=$!
  pids+=($rp)
  wait $rp || true
  wait $latpid || { echo "mimic latency failed:"; tail -20 "$L/latency.log"; }
  sed 's/^/    /' "$lat"
  stop_pids
  [ "$loss" = 1 ] && rules del
  return 0
}

T0=$(date +%s)
i=0 done_json=()
for v in $VARIANTS; do
  case "$v" in
    fast) run_variant fast fast fast 0 $((70 + 2 * i)) ;;
    cyclone) run_variant cyclone cyclone cyclone 0 $((70 + 2 * i)) ;;
    mixed) run_variant mixed fast cyclone 0 $((70 + 2 * i)) ;;
    fast_loss5) run_variant fast_loss5 fast fast 1 $((70 + 2 * i)) ;;
    cyclone_loss5) run_variant cyclone_loss5 cyclone cyclone 1 $((70 + 2 * i)) ;;
    *) echo "unknown variant $v (fast cyclone mixed fast_loss5 cyclone_loss5)" >&2; exit 2 ;;
  esac
  [ -f "$OUT/$v.json" ] && done_json+=("$OUT/$v.json")
  i=$((i + 1))
done
[ ${#done_json[@]} -gt 0 ] || { echo "no variant produced a summary" >&2; exit 1; }
step "compare ${#done_json[@]} runs"
ip netns exec "$OP" "${EXE[mimic]}" latency compare "${done_json[@]}" --log-level warn --set markdown="$LOGS/tables.md" \
  --set cdf_png="$OUT/compare_cdf.png" >"$LOGS/compare.txt"
cat "$LOGS/compare.txt"

# ---- the report ----------------------------------------------------------------------------------
ver() { dpkg-query -W -f='${Version}' "$1" 2>/dev/null || echo "?"; }
{
  echo "# Per-hop latency across two hosts"
  echo
  echo "Generated by \`scripts/latency_report.sh --build $BUILD --seconds $SECS --variants \"$VARIANTS\"\`"
  echo "($(date -u '+%Y-%m-%d %H:%M UTC'), commit $commit, $(( $(date +%s) - T0 )) s). How to read it: [docs/latency.md](../latency.md#per-hop-latency-mimic-latency)."
  echo
  echo "**Machine**: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p' | head -1), kernel $(uname -r), load average at the end $(cut -d' ' -f1-3 /proc/loadavg);"
  echo "Fast DDS $(ver libfastrtps2.9:amd64), Cyclone DDS $(ver libddsc0debian:amd64), ddsperf $(ver cyclonedds-tools)."
  echo
  echo "**Setup**: two network namespaces (\`$OP\` $OPA = operator, \`$RB\` $RBA = robot) joined by a veth"
  echo "pair; DDS unicast peers on the link, no multicast, no shared memory; lease 3 s. Operator: mimic_replay"
  echo "(CMU 01_01 at 120 Hz as MVN UDP) -> mvn_gateway -> retargeter; viewer (headless: presented = decoded);"
  echo "\`mimic latency\` (${SECS} s + 2, first second skipped). Robot: safety_filter -> robot_adapter (kinematic,"
  echo "100 Hz); camera_gateway (test pattern 320x240, 30 fps) -> video_splitter (2 x 320x360 JPEG q80); \`mimic pong\`;"
  echo "\`ddsperf pong\`. Loss variants: \`iptables -A INPUT -i <veth> -m statistic --mode random --probability 0.05 -j DROP\`"
  echo "in both namespaces (whole datagrams, each direction). Namespaces share one kernel clock: the measured clock"
  echo "offset must come out as ~0 within its uncertainty (RTT/2) — that is the check of the method here."
  echo
  echo "## Runs, clock offset, raw DDS baseline"
  echo
  echo "Clock offset = robot clock - operator clock, NTP-style against \`mimic pong\` (mean of the start and"
  echo "end estimates); +- = the bound (RTT/2 of the kept probes, plus half the start/end difference)."
  echo "ddsperf: \`ddsperf ping 100Hz size 1024\` operator -> \`ddsperf pong\` robot, Cyclone, same link, during the run."
  echo
  cat "$LOGS/tables.md"
  echo
  echo "Hops between the namespaces (joint_target -> joint_command, stereo_view -> presented) are corrected by"
  echo "the measured offset. \"count\" = source stamps matched in both stages (first sample of each source stamp);"
  echo "the safety filter runs at 100 Hz on 120 Hz input and the splitter drops nothing, so unmatched counts in"
  echo "the JSON files are mostly rate conversion, not loss."
  echo
  echo "![CDF per hop, all runs](compare_cdf.png)"
  echo
  for v in $VARIANTS; do
    [ -f "$OUT/$v.json" ] || continue
    echo "## $v"
    echo
    echo '```'
    sed "s|$ROOT/||g" "$LOGS/$v/latency.txt"   # paths relative to the repository
    echo '```'
    echo
    echo "![$v CDF](${v}_cdf.png)"
    echo "![$v time series](${v}_timeseries.png)"
    echo
  done
} >"$OUT/report.md"
step "report: $OUT/report.md ($(ls "$OUT" | wc -l) files in $OUT)"
