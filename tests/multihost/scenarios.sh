#!/usr/bin/env bash
# Multi-host scenarios of the control pipeline (docs/deployment.md): two "hosts" are two network
# namespaces joined by a veth link (tests/multihost/lib.sh):
#   operator mimic_pl_op 10.78.0.1: mimic_replay (CMU 01_01 as MVN UDP) -> mvn_gateway -> retargeter
#   robot    mimic_pl_rb 10.78.0.2: safety_filter -> robot_adapter (kinematic NAO), mimic monitor
#
#   tests/multihost/scenarios.sh [--quick] [--build DIR] [--out DIR] [--seconds S]
#       [--backend kinematic|mujoco] SCENARIO... | all
#
# Scenarios (each: objective, setup and success criteria in docs/deployment.md):
#   multicast          discovery by multicast (Fast DDS both sides), no peers
#   multicast_cyclone  the same with Cyclone DDS both sides
#   unicast            discovery by unicast peers (Fast DDS both sides), no multicast
#   discovery_server   Fast DDS discovery server on the robot host, every process its client
#   restart            kill -9 and restart the retargeter (operator), the safety_filter and the
#                      robot_adapter (robot), one after the other: rediscovery time of each
#                      (a restarted filter or adapter starts disabled: the operator enables it)
#   linkcut            the link is cut for 5 s and restored: hold, safe posture, recovery
#   linkcut_cyclone    the same with Cyclone DDS both sides
#   loss2 loss5 loss10 2 / 5 / 10 % random loss on both link ends (iptables statistic)
#   mixed              operator on Fast DDS, robot on Cyclone DDS (unicast peers)
#   mixed_rev          operator on Cyclone DDS, robot on Fast DDS
#   linkcut_secure     linkcut with DDS-Security on (docs/security.md), Fast DDS both sides
#   linkcut_secure_mixed  the same, operator on Fast DDS, robot on Cyclone DDS
#
# --quick: short runs (about 10-20 s of motion each; `--quick all` is the CI entry). Without it the
# runs are 20-30 s. --seconds S overrides the motion time of every chosen scenario.
# Each scenario writes OUT/<scenario>/result.json (figures, criteria, pass) and prints its figures;
# OUT/results.json collects them. Exit status: 0 if every chosen scenario passed, 1 otherwise.
# Needs root. Namespaces, link, iptables rules and processes are removed also on failure.
set -euo pipefail
cd "$(dirname "$0")/../.."
HERE=tests/multihost
QUICK=0 OUT=out/multihost SECONDS_OVERRIDE="" BACKEND=kinematic
ALL=(multicast multicast_cyclone unicast discovery_server restart linkcut linkcut_cyclone loss2 loss5 loss10 mixed
     mixed_rev linkcut_secure linkcut_secure_mixed)
chosen=()
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) QUICK=1; shift ;;
    --build) BUILD="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    --seconds) SECONDS_OVERRIDE="$2"; shift 2 ;;
    --backend) BACKEND="$2"; shift 2 ;;
    -h|--help) awk 'NR > 1 && /^#/ {print; next} NR > 1 {exit}' "$0"; exit 0 ;;
    all) chosen+=("${ALL[@]}"); shift ;;
    -*) echo "unknown option $1" >&2; exit 2 ;;
    *) chosen+=("$1"); shift ;;
  esac
done
[ ${#chosen[@]} -gt 0 ] || { echo "no scenario given (see --help)" >&2; exit 2; }
for s in "${chosen[@]}"; do
  [[ " ${ALL[*]} " == *" $s "* ]] || { echo "unknown scenario $s (one of: ${ALL[*]} all)" >&2; exit 2; }
done
# shellcheck source=tests/multihost/lib.sh
. "$HERE/lib.sh"
mh_require_root
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"
trap mh_cleanup EXIT
trap 'exit 130' INT TERM

# q QUICK FULL: the value for the current mode.
q() { if [ "$QUICK" = 1 ]; then echo "$1"; else echo "$2"; fi; }
since_t0() { awk -v a="$(mh_now)" -v b="$T0" 'BEGIN{printf "%.1f", (a-b)/1e9}'; }
# at S: sleep until S seconds after the replay started.
at() { local d; d=$(awk -v s="$1" -v a="$(mh_now)" -v b="$T0" 'BEGIN{d=s-(a-b)/1e9; if (d<0) d=0; printf "%.3f", d}'); sleep "$d"; }

# run_scenario NAME: the common frame; the scenario's settings are the variables set by conf_NAME.
run_scenario() {
  local name=$1
  MODE=unicast VOP=fast VRB=fast LOSS=0 SECS=$(q 10 20) IDLE=3 ECHO_CMD=0 ECHO_STATE_OP=0 SECURE=0
  "conf_$name"
  [ -n "$SECONDS_OVERRIDE" ] && SECS=$SECONDS_OVERRIDE
  MH_OUT="$OUT/$name"
  rm -rf "$MH_OUT"; mkdir -p "$MH_OUT"
  local t_start; t_start=$(date +%s)
  echo
  echo "== scenario $name: $SECS s of motion, discovery $MODE, operator $VOP, robot $VRB, loss $LOSS"
  mh_net_up
  [ "$LOSS" != 0 ] && mh_loss "$LOSS"
  OPD=$(mh_dds "$VOP" "$MH_OP_IP" "$MODE")
  RBD=$(mh_dds "$VRB" "$MH_RB_IP" "$MODE")
  OPE=$OPD  # the operator side's `mimic echo`
  if [ "$SECURE" = 1 ]; then
    # a deployment for this run: the robot side's identities for its vendor, the operator side's
    # for its own (docs/security.md, "Mixed vendors")
    local sec="$MH_OUT/security" id
    "$BUILD/tools/mimic/mimic" security init "$sec" --domains "$MH_DOMAIN" --vendor "$VRB" --days 2 >/dev/null
    for id in mvn_gateway:operator retargeter:operator mimic_replay:operator safety_estop:estop echo_op:observer; do
      "$BUILD/tools/mimic/mimic" security issue "$sec" "${id%%:*}" --role "${id##*:}" --vendor "$VOP" --days 2 >/dev/null
    done
    OPD="$OPD --set dds.security.enabled=true --set dds.security.directory=$sec"
    RBD="$RBD --set dds.security.enabled=true --set dds.security.directory=$sec"
    OPE="$OPD --set dds.security.identity=echo_op"
  fi
  if [ "$MODE" = ds ]; then
    mh_start discovery_server "$MH_RB" /usr/bin/fast-discovery-server -i 0 -l "$MH_RB_IP" -p "$MH_DS_PORT"
  fi
  mh_event start
  mh_pipeline "$IDLE" $((SECS + 60))
  # robot-side traces: targets arriving across the link, safety status; optional command / state
  mh_echo target "$MH_RB" "$RBD" robot/joint_target mimic::msg::JointTarget
  mh_echo status "$MH_RB" "$RBD" safety/status mimic::msg::SafetyStatus
  [ "$ECHO_CMD" = 1 ] && mh_echo command "$MH_RB" "$RBD" robot/joint_command mimic::msg::JointCommand
  [ "$ECHO_STATE_OP" = 1 ] && mh_echo state_op "$MH_OP" "$OPE" robot/joint_state mimic::msg::JointState
  # discovery across the link: an operator-side reader sees the robot's safety/status
  # shellcheck disable=SC2086
  if ip netns exec "$MH_OP" timeout 30 "$BUILD/tools/mimic/mimic" echo safety/status $OPE \
      --set type=mimic::msg::SafetyStatus --set count=1 >"$MH_OUT/ready.txt" 2>&1; then
    mh_event ready
  else
    mh_log "no discovery across the link within 30 s"
  fi
  mh_enable || true
  sleep 2  # every pair of participants discovers on its own: let the others finish
  T0=$(mh_now)
  mh_replay "$SECS"
  if declare -F "action_$name" >/dev/null; then "action_$name"; fi
  mh_wait replay $((SECS + 30))
  mh_wait monitor $((IDLE + 30))
  mh_stop_all
  mh_net_down
  echo "$(($(date +%s) - t_start))" >"$MH_OUT/wall_s"
  # the analysis can be re-run on the directory: python3 analyse.py NAME DIR $(cat DIR/analyse_args)
  echo "--loss $LOSS --mode $MODE --vop $VOP --vrb $VRB --seconds $SECS --quick $QUICK" >"$MH_OUT/analyse_args"
  # shellcheck disable=SC2046
  python3 "$HERE/analyse.py" "$name" "$MH_OUT" $(cat "$MH_OUT/analyse_args")
}

conf_multicast() { MODE=multicast; }
conf_multicast_cyclone() { MODE=multicast VOP=cyclone VRB=cyclone; }
conf_unicast() { :; }
conf_discovery_server() { MODE=ds; }
conf_mixed() { VOP=fast VRB=cyclone; }
conf_mixed_rev() { VOP=cyclone VRB=fast; }
conf_loss2() { LOSS=0.02 SECS=$(q 10 30); }
conf_loss5() { LOSS=0.05 SECS=$(q 10 30); }
conf_loss10() { LOSS=0.10 SECS=$(q 10 30); }
conf_linkcut() { SECS=$(q 16 20) IDLE=8 ECHO_CMD=1; }
conf_linkcut_cyclone() { conf_linkcut; VOP=cyclone VRB=cyclone; }
conf_linkcut_secure() { conf_linkcut; SECURE=1; }
conf_linkcut_secure_mixed() { conf_linkcut; SECURE=1 VOP=fast VRB=cyclone; }
conf_restart() { SECS=$(q 20 27) ECHO_CMD=1 ECHO_STATE_OP=1; }

action_linkcut() {
  at "$(q 5 8)"; mh_cut; mh_log "link down at $(since_t0) s"
  sleep 5; mh_restore; mh_log "link up at $(since_t0) s"
}
action_linkcut_cyclone() { action_linkcut; }
action_linkcut_secure() { action_linkcut; }
action_linkcut_secure_mixed() { action_linkcut; }
# kill -9 one component, restart it DOWN s later, the next one STEP s after.
action_restart() {
  local first step down=1 k=0 c
  first=$(q 3 4) step=$(q 6 8)
  for c in retargeter safety_filter robot_adapter; do
    at $((first + k * step)); mh_kill9 "$c"; mh_log "killed $c at $(since_t0) s"
    sleep "$down"; mh_event "restart_$c"; "mh_$c"; mh_log "restarted $c at $(since_t0) s"
    # a restarted safety filter or robot adapter starts disabled: the operator enables it again
    if [ "$c" != retargeter ]; then mh_enable || true; fi
    k=$((k + 1))
  done
}

failed=()
for s in "${chosen[@]}"; do
  if ! run_scenario "$s"; then failed+=("$s"); fi
  mh_cleanup
done
python3 - "$OUT" "${chosen[@]}" <<'PY'
import json, sys, os
out, names = sys.argv[1], sys.argv[2:]
res = {}
for n in names:
    p = os.path.join(out, n, "result.json")
    res[n] = json.load(open(p)) if os.path.exists(p) else {"pass": False, "error": "no result"}
json.dump(res, open(os.path.join(out, "results.json"), "w"), indent=1)
print("\n== results (%s/results.json)" % out)
for n, r in res.items():
    print("  %-18s %s" % (n, "PASS" if r.get("pass") else "FAIL " + "; ".join(r.get("failed", [r.get("error", "")]))))
PY
if [ ${#failed[@]} -gt 0 ]; then echo "FAILED: ${failed[*]}"; exit 1; fi
echo "all ${#chosen[@]} scenarios passed"
