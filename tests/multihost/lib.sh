# shellcheck shell=bash
# Shared functions of the multi-host scripts (sourced by scenarios.sh and soak.sh; not executable).
#
# Two "hosts" are two network namespaces joined by a veth link:
#   operator  mimic_pl_op  10.78.0.1 (mpl_op): mimic_replay -> mvn_gateway -> retargeter
#   robot     mimic_pl_rb  10.78.0.2 (mpl_rb): safety_filter -> robot_adapter, mimic monitor
# Everything (namespaces, the link, iptables rules inside the namespaces, processes) is created
# and removed by name / PID by these functions; mh_cleanup is safe to call at any time.
#
# Variables the caller may set before sourcing: BUILD (default build/release), MH_DOMAIN (77).

# shellcheck source=../../scripts/netns.sh
source "$(dirname "${BASH_SOURCE[0]}")/../../scripts/netns.sh"

BUILD=${BUILD:-build/release}
MH_DOMAIN=${MH_DOMAIN:-77}
MH_OP=mimic_pl_op MH_RB=mimic_pl_rb
MH_OP_IP=10.78.0.1 MH_RB_IP=10.78.0.2
MH_DS_PORT=11811
declare -A MH_PID=()   # name -> PID of every process started by mh_start
MH_OUT=""              # directory of the current run (logs, echo traces, events)

mh_now() { date +%s%N; }
mh_event() { echo "$1 $(mh_now)" >>"$MH_OUT/events.txt"; }
mh_log() { echo "-- [$(date +%T)] $*"; }

mh_require_root() { [ "$(id -u)" -eq 0 ] || { echo "needs root (ip netns, iptables)" >&2; exit 2; }; }

# mh_net_up: namespaces, veth link, addresses (scripts/netns.sh). (No multicast route is needed:
# both vendors set the outgoing multicast interface from dds.interfaces.)
mh_net_up() { netns_pair_up "$MH_OP" "$MH_RB" mpl_op mpl_rb "$MH_OP_IP" "$MH_RB_IP"; }

# Deleting a namespace removes its veth end (and so the peer) and the iptables rules inside it.
mh_net_down() { netns_pair_down "$MH_OP" "$MH_RB"; }

# mh_loss P: drop a random fraction P of the packets arriving on each end of the link.
mh_loss() {
  netns_loss "$MH_RB" mpl_rb "$1"
  netns_loss "$MH_OP" mpl_op "$1"
}
mh_cut() { ip -n "$MH_OP" link set mpl_op down; mh_event link_down; }
mh_restore() { ip -n "$MH_OP" link set mpl_op up; mh_event link_up; }

# mh_dds VENDOR OWN_IP MODE: the dds.* overrides of one side. MODE: unicast (peers on the link),
# multicast (no peers), ds (Fast DDS discovery-server client of the server on the robot host).
# Both sides name only their link address: the facade adds loopback for a discovery-server
# client itself (a client on the server's own host reaches it over localhost; docs/dds.md).
mh_dds() {
  local common="--set dds.vendor=$1 --set dds.domain_id=$MH_DOMAIN --set dds.interfaces=[$2]
    --set dds.shared_memory=false --set dds.lease_duration_s=3 --log-level warn"
  case "$3" in
    unicast) echo "$common --set dds.multicast=false --set dds.peers=[$MH_OP_IP,$MH_RB_IP]" ;;
    multicast) echo "$common --set dds.multicast=true --set dds.peers=[]" ;;
    ds) echo "$common --set dds.multicast=false --set dds.peers=[] --set dds.discovery_server=$MH_RB_IP:$MH_DS_PORT" ;;
    *) echo "mh_dds: unknown mode $3" >&2; return 2 ;;
  esac
}

# mh_start NAME NS CMD...: run CMD in namespace NS, output to $MH_OUT/NAME.log (appended, so a
# restarted process keeps one log). `ip netns exec` execs CMD, so the PID is the process itself.
mh_start() {
  local name=$1 ns=$2; shift 2
  ip netns exec "$ns" "$@" >>"$MH_OUT/$name.log" 2>&1 &
  MH_PID[$name]=$!
}
mh_alive() { [ -n "${MH_PID[$1]:-}" ] && kill -0 "${MH_PID[$1]}" 2>/dev/null; }
mh_kill9() { kill -9 "${MH_PID[$1]}" 2>/dev/null || true; wait "${MH_PID[$1]}" 2>/dev/null || true; mh_event "kill_$1"; }
# mh_wait NAME TIMEOUT_S: wait for a process to end by itself; SIGTERM it after the timeout.
mh_wait() {
  local pid=${MH_PID[$1]} n=0
  while kill -0 "$pid" 2>/dev/null && [ $n -lt $(($2 * 10)) ]; do sleep 0.1; n=$((n + 1)); done
  kill -TERM "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
}
# mh_stop_all: SIGTERM every process still running, SIGKILL what is left after 5 s.
mh_stop_all() {
  local name pid n
  for name in "${!MH_PID[@]}"; do kill -TERM "${MH_PID[$name]}" 2>/dev/null || true; done
  for n in $(seq 50); do
    local alive=0
    for name in "${!MH_PID[@]}"; do kill -0 "${MH_PID[$name]}" 2>/dev/null && alive=1; done
    [ $alive -eq 0 ] && break
    sleep 0.1
  done
  for name in "${!MH_PID[@]}"; do
    pid=${MH_PID[$name]}
    kill -9 "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
  done
  MH_PID=()
}
mh_cleanup() { mh_stop_all; mh_net_down; }

# The components. OPD/RBD (the dds overrides of each side) must be set by the caller.
mh_robot_adapter() {
  # shellcheck disable=SC2086
  mh_start robot_adapter "$MH_RB" "$BUILD/components/robot_adapter/robot_adapter" $RBD \
    --set backend="${BACKEND:-kinematic}" --set camera_rate_hz=0 --set speech_dir="$MH_OUT/speech"
}
mh_safety_filter() {
  # shellcheck disable=SC2086
  mh_start safety_filter "$MH_RB" "$BUILD/components/safety_filter/safety_filter" $RBD
}
mh_retargeter() {
  # shellcheck disable=SC2086
  mh_start retargeter "$MH_OP" "$BUILD/components/retargeter/retargeter" $OPD
}
mh_mvn_gateway() {
  # shellcheck disable=SC2086
  mh_start mvn_gateway "$MH_OP" "$BUILD/components/mvn_gateway/mvn_gateway" $OPD \
    --set bind_address=127.0.0.1 --set port=9763
}
# mh_monitor IDLE_EXIT_S DURATION_S: mimic monitor on the robot host -> summary.json, monitor.txt.
mh_monitor() {
  # shellcheck disable=SC2086
  ip netns exec "$MH_RB" "$BUILD/tools/mimic/mimic" monitor $RBD --set idle_exit_s="$1" --set duration_s="$2" \
    --set summary_json="$MH_OUT/summary.json" --set plot_png="$MH_OUT/trajectories.png" \
    >"$MH_OUT/monitor.txt" 2>"$MH_OUT/monitor.log" &
  MH_PID[monitor]=$!
}
# mh_echo NAME NS DDS_ARGS TOPIC TYPE: a `mimic echo` trace of TOPIC into $MH_OUT/NAME.txt.
mh_echo() {
  local name=$1 ns=$2 dds=$3 topic=$4 type=$5
  # shellcheck disable=SC2086
  ip netns exec "$ns" "$BUILD/tools/mimic/mimic" echo "$topic" $dds --set type="$type" --set max_elements=64 \
    >"$MH_OUT/$name.txt" 2>"$MH_OUT/$name.log" &
  MH_PID[$name]=$!
}
# mh_replay SECONDS [extra --set args]: CMU 01_01 as MVN UDP to the gateway, SECONDS x 120 frames
# (the recording has 2751 frames = 22.9 s; longer plays loop).
mh_replay() {
  local s=$1; shift
  local frames=$((s * 120))
  mh_event replay_start
  echo "$frames" >"$MH_OUT/frames_sent"
  if [ "$frames" -le 2751 ]; then
    # shellcheck disable=SC2086
    mh_start replay "$MH_OP" "$BUILD/tools/replay/mimic_replay" $OPD --set destination_port=9763 \
      --set end_frame=$((frames - 1)) "$@"
  else
    # shellcheck disable=SC2086
    mh_start replay "$MH_OP" timeout -s INT "$s" "$BUILD/tools/replay/mimic_replay" $OPD \
      --set destination_port=9763 --set loop=true "$@"
  fi
}

# mh_enable: the operator's enable from the operator host (the safety filter and the robot
# adapter start disabled, and so does each of them after a restart), confirmed by both.
mh_enable() {
  # shellcheck disable=SC2086
  if ip netns exec "$MH_OP" "$BUILD/components/safety_filter/safety_estop" $OPD --set action=enable \
      --set source=operator --set 'confirm=[safety_filter,robot_adapter]' --set wait_s=30 >>"$MH_OUT/enable.log" 2>&1; then
    mh_event enabled
  else
    mh_log "the operator's enable was not confirmed (enable.log)"
    return 1
  fi
}

# mh_pipeline: the five processes and the monitor, then a settle time for discovery. The robot
# host's e-stop state (persisted latch) lives in the run's directory.
mh_pipeline() {
  local idle=$1 duration=$2
  export MIMIC_STATE_DIR="$MH_OUT/state"
  mh_robot_adapter
  mh_safety_filter
  mh_retargeter
  mh_mvn_gateway
  mh_monitor "$idle" "$duration"
}
