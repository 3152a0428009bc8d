#!/usr/bin/env bash
# The control pipeline across two "hosts" (network namespaces joined by a veth link), with a link
# cut in the middle of the run (docs/deployment.md, scenario "link cut").
#
#   operator namespace mimic_pl_op (10.78.0.1): mimic_replay (CMU 01_01 as MVN UDP) -> mvn_gateway
#                                               -> retargeter
#   robot namespace mimic_pl_rb (10.78.0.2):    safety_filter -> robot_adapter (kinematic or mujoco),
#                                               mimic monitor (summary, plot)
#   DDS: unicast peers on the link, no multicast, no shared memory across the namespaces.
#
#   tests/multihost/pipeline_netns.sh [--build DIR] [--seconds S] [--cut-at S] [--cut-for S]
#       [--vendor-operator fast|cyclone] [--vendor-robot fast|cyclone] [--backend kinematic|mujoco]
#       [--loss P] [--out DIR]
#
# Objective: the pipeline discovers itself across the link with unicast peers; while the link is
# down the robot holds (safety filter: stale -> holding -> safe posture after 2 s), and when it
# comes back the robot recovers without a jump. Success: commands reach the robot before and after
# the cut, 0 limit violations, the safety filter reports holding/stale during the cut.
# Needs root. Creates and removes (by name, also on failure) its namespaces and link.
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD=build/release SECONDS_OF_MOTION=20 CUT_AT=8 CUT_FOR=5 VOP=fast VRB=fast BACKEND=kinematic LOSS=0
OUT=out/multihost
while [ $# -gt 0 ]; do
  case "$1" in
    --build) BUILD="$2"; shift 2 ;;
    --seconds) SECONDS_OF_MOTION="$2"; shift 2 ;;
    --cut-at) CUT_AT="$2"; shift 2 ;;
    --cut-for) CUT_FOR="$2"; shift 2 ;;
    --vendor-operator) VOP="$2"; shift 2 ;;
    --vendor-robot) VRB="$2"; shift 2 ;;
    --backend) BACKEND="$2"; shift 2 ;;
    --loss) LOSS="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    -h|--help) sed -n 2,20p "$0"; exit 0 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
[ "$(id -u)" -eq 0 ] || { echo "needs root (ip netns)" >&2; exit 2; }
OP=mimic_pl_op RB=mimic_pl_rb
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  ip netns del "$OP" 2>/dev/null || true
  ip netns del "$RB" 2>/dev/null || true
}
trap cleanup EXIT
cleanup
ip netns add "$OP"
ip netns add "$RB"
ip link add mpl_op type veth peer name mpl_rb
ip link set mpl_op netns "$OP"
ip link set mpl_rb netns "$RB"
ip -n "$OP" addr add 10.78.0.1/24 dev mpl_op
ip -n "$RB" addr add 10.78.0.2/24 dev mpl_rb
for ns in "$OP" "$RB"; do ip -n "$ns" link set lo up; done
ip -n "$OP" link set mpl_op up
ip -n "$RB" link set mpl_rb up
if [ "$LOSS" != "0" ]; then
  ip netns exec "$RB" iptables -A INPUT -i mpl_rb -m statistic --mode random --probability "$LOSS" -j DROP
  ip netns exec "$OP" iptables -A INPUT -i mpl_op -m statistic --mode random --probability "$LOSS" -j DROP
fi

dds() {  # vendor, own address
  echo --set dds.vendor="$1" --set dds.domain_id=77 --set dds.interfaces=[$2] \
       --set dds.peers=[10.78.0.1,10.78.0.2] --set dds.multicast=false --set dds.shared_memory=false \
       --set dds.lease_duration_s=3 --log-level warn
}
OPD=$(dds "$VOP" 10.78.0.1)
RBD=$(dds "$VRB" 10.78.0.2)
B="$BUILD"
run_ns() { local ns=$1 log=$2; shift 2; ip netns exec "$ns" "$@" >"$OUT/$log.log" 2>&1 & pids+=($!); }
# shellcheck disable=SC2086
run_ns "$RB" robot_adapter "$B/components/robot_adapter/robot_adapter" $RBD --set backend="$BACKEND" --set camera_rate_hz=0 --set speech_dir="$OUT/speech"
# shellcheck disable=SC2086
run_ns "$RB" safety_filter "$B/components/safety_filter/safety_filter" $RBD
# shellcheck disable=SC2086
run_ns "$OP" retargeter "$B/components/retargeter/retargeter" $OPD
# shellcheck disable=SC2086
run_ns "$OP" mvn_gateway "$B/components/mvn_gateway/mvn_gateway" $OPD --set bind_address=127.0.0.1 --set port=9763
# shellcheck disable=SC2086
ip netns exec "$RB" "$B/tools/mimic/mimic" monitor $RBD --set idle_exit_s=$((CUT_FOR + 3)) --set duration_s=$((SECONDS_OF_MOTION + 60)) \
  --set summary_json="$OUT/summary.json" --set plot_png="$OUT/trajectories.png" >"$OUT/monitor.txt" 2>"$OUT/monitor.log" &
monitor=$!
pids+=($monitor)
# a status trace on the robot side: code changes of safety/status with timestamps
# shellcheck disable=SC2086
ip netns exec "$RB" "$B/tools/mimic/mimic" echo safety/status $RBD --set type=mimic::msg::SafetyStatus >"$OUT/status.txt" 2>&1 &
pids+=($!)
sleep 4
t0=$(date +%s.%N)
echo "-- $SECONDS_OF_MOTION s of motion; link cut at ${CUT_AT} s for ${CUT_FOR} s; operator $VOP, robot $VRB, loss $LOSS"
frames=$((SECONDS_OF_MOTION * 120 - 1))
# shellcheck disable=SC2086
ip netns exec "$OP" "$B/tools/replay/mimic_replay" $OPD --set destination_port=9763 --set end_frame="$frames" \
  >"$OUT/replay.log" 2>&1 &
replay=$!
pids+=($replay)
if [ "$CUT_FOR" != "0" ]; then
  sleep "$CUT_AT"
  ip -n "$OP" link set mpl_op down
  echo "-- link down at $(awk -v a="$(date +%s.%N)" -v b="$t0" "BEGIN{printf \"%.1f\", a-b}") s"
  sleep "$CUT_FOR"
  ip -n "$OP" link set mpl_op up
  echo "-- link up at $(awk -v a="$(date +%s.%N)" -v b="$t0" "BEGIN{printf \"%.1f\", a-b}") s"
fi
wait "$replay" || true
wait "$monitor" || true
cat "$OUT/monitor.txt"
echo "-- safety status codes seen (robot side):"
grep -E "^(code|reason):" "$OUT/status.txt" | paste - - | awk '{c=$2; if (c != last) {print; last=c}}' | head -30 || true
