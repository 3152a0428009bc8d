#!/usr/bin/env bash
# The main job: the full pipeline on one host with a simulated robot and recorded real motion.
#
#   mimic_replay (CMU 01_01 BVH as an Xsens MVN UDP stream, real time)
#     -> mvn_gateway -> retargeter (NAO) -> safety_filter -> robot_adapter (MuJoCo NAO, 100 Hz)
#
# each a separate process finding the others by DDS discovery, watched by `mimic monitor`, which
# prints the summary (samples per stage, drops, latency from the MVN datagram's arrival to each
# stage, limit violations, safety interventions) and writes out/main_job/{summary.json,
# trajectories.png}. Exit status 1 if any command or robot state left the URDF limits.
#
# Environment: MAIN_JOB_SECONDS (default 20 s of motion), MIMIC_DDS (fast | cyclone),
# MIMIC_DOMAIN (default 42), MAIN_JOB_BACKEND (mujoco | kinematic | ros2: the robot adapter drives a
# ROS 2 ros2_control robot over ROS 2's topics - here ros2_control_sim, a simulated one, in the ROS 2
# namespace /<the run's namespace>; docs/ros2.md), MAIN_JOB_OUT, MAIN_JOB_CAMERA_HZ
# (the simulated head camera, default 0 = off: the control path is what is measured here),
# MAIN_JOB_SECURITY=1 (DDS-Security on: a fresh deployment from `mimic security init` in
# $OUT/security, every process authenticated with its own identity, encrypted, access-controlled),
# MAIN_JOB_ROBOT_DDS (fast | cyclone: the robot side - safety_filter, robot_adapter - on this vendor,
# the operator side on MIMIC_DDS: a mixed-vendor deployment), MAIN_JOB_CONSOLE (1 or a TCP port:
# the browser console on http://127.0.0.1:<port>/ for the run, default port 8765; with
# MAIN_JOB_CAMERA_HZ the video splitter too, so the page shows both views; docs/console.md).
set -euo pipefail
cd "$(dirname "$0")/.."
B=build/release
[ -x "$B/tools/mimic/mimic" ] || scripts/build.sh release mimic_executables
SECONDS_OF_MOTION="${MAIN_JOB_SECONDS:-20}"
DOMAIN="${MIMIC_DOMAIN:-42}"
BACKEND="${MAIN_JOB_BACKEND:-mujoco}"
OUT="${MAIN_JOB_OUT:-out/main_job}"
NS="main_job_$$"
PORT=$((20000 + $$ % 20000))
mkdir -p "$OUT"
# A fresh deployment every run: its own e-stop state directory (a persisted latch would otherwise
# carry over from an earlier run; docs/safety.md, "E-stop").
export MIMIC_STATE_DIR="$OUT/state"
rm -rf "$MIMIC_STATE_DIR"
COMMON=(--set dds.domain_id="$DOMAIN" --set dds.topic_namespace="$NS" --log-level warn)
if [ "${MAIN_JOB_SECURITY:-0}" = "1" ]; then
  rm -rf "$OUT/security"
  "$B/tools/mimic/mimic" security init "$OUT/security" --domains "$DOMAIN" --topic-namespace "$NS" \
    --vendor "${MIMIC_DDS:-fast}" --days 2 >/dev/null
  COMMON+=(--set dds.security.enabled=true --set dds.security.directory="$OUT/security")
  if [ -n "${MAIN_JOB_ROBOT_DDS:-}" ]; then  # identities issued for the vendor they run on
    "$B/tools/mimic/mimic" security issue "$OUT/security" robot_adapter --role robot --vendor "$MAIN_JOB_ROBOT_DDS" --days 2 >/dev/null
    "$B/tools/mimic/mimic" security issue "$OUT/security" safety_filter --role safety --vendor "$MAIN_JOB_ROBOT_DDS" --days 2 >/dev/null
  fi
fi
ROBOT=()
[ -n "${MAIN_JOB_ROBOT_DDS:-}" ] && ROBOT=(--set dds.vendor="$MAIN_JOB_ROBOT_DDS")
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
}
trap cleanup EXIT

case "$SECONDS_OF_MOTION" in ''|*[!0-9]*|0) echo "main_job.sh: MAIN_JOB_SECONDS must be a whole number of seconds > 0" >&2; exit 2 ;; esac
# CMU 01_01 has 2752 frames at 120 Hz (22.9 s): a longer run loops the take (the sample counter
# keeps counting up) and is stopped after MAIN_JOB_SECONDS
frames=$((SECONDS_OF_MOTION * 120 - 1)) replay_args=(--set end_frame="$frames") replay_limit=()
if [ "$frames" -gt 2751 ]; then
  replay_args=(--set loop=true) replay_limit=(timeout --signal=TERM "$SECONDS_OF_MOTION")
fi
echo "== mimic main job: ${SECONDS_OF_MOTION} s of CMU 01_01 -> mvn_gateway -> retargeter -> safety_filter -> robot_adapter ($BACKEND NAO$([ "$BACKEND" = ros2 ] && echo ": ros2_control_sim over ROS 2 topics"))"
echo "   DDS ${MIMIC_DDS:-fast}$([ -n "${MAIN_JOB_ROBOT_DDS:-}" ] && echo " (robot side $MAIN_JOB_ROBOT_DDS)")$([ "${MAIN_JOB_SECURITY:-0}" = 1 ] && echo " with DDS-Security ($OUT/security)"), domain $DOMAIN, namespace $NS, MVN UDP port $PORT; logs in $OUT/*.log"
BACKEND_ARGS=()
if [ "$BACKEND" = ros2 ]; then
  COMMON+=(--set dds.ros2_graph=true)  # every process a ROS 2 node too (`ros2 node list`)
  # the ROS 2 robot: joint_state_broadcaster + forward_command_controller, its own joint orders
  "$B/components/robot_adapter/ros2_control_sim" "${COMMON[@]}" "${ROBOT[@]}" --set robot=nao_v5 \
    --set namespace="/$NS" >"$OUT/ros2_control_sim.log" 2>&1 &
  pids+=($!)
  BACKEND_ARGS=(--set ros2.namespace="/$NS")
fi
"$B/components/robot_adapter/robot_adapter" "${COMMON[@]}" "${ROBOT[@]}" --set backend="$BACKEND" "${BACKEND_ARGS[@]}" --set robot=nao_v5 \
  --set speech_dir="$OUT/speech" --set camera_rate_hz="${MAIN_JOB_CAMERA_HZ:-0}" >"$OUT/robot_adapter.log" 2>&1 &
pids+=($!)
"$B/components/safety_filter/safety_filter" "${COMMON[@]}" "${ROBOT[@]}" --set robot=nao_v5 ${MAIN_JOB_SAFETY_ARGS:-} >"$OUT/safety_filter.log" 2>&1 &
pids+=($!)
"$B/components/retargeter/retargeter" "${COMMON[@]}" --set robot=nao_v5 >"$OUT/retargeter.log" 2>&1 &
pids+=($!)
"$B/components/mvn_gateway/mvn_gateway" "${COMMON[@]}" --set bind_address=127.0.0.1 --set port="$PORT" \
  >"$OUT/mvn_gateway.log" 2>&1 &
pids+=($!)
if [ -n "${MAIN_JOB_CONSOLE:-}" ]; then
  console_port="$MAIN_JOB_CONSOLE"
  [ "$console_port" = 1 ] && console_port=8765
  "$B/components/console/console" "${COMMON[@]}" --set port="$console_port" --set robot=nao_v5 \
    --set record_dir="$OUT/recordings" --set calibration_dir="$OUT/calibration" >"$OUT/console.log" 2>&1 &
  pids+=($!)
  if [ "${MAIN_JOB_CAMERA_HZ:-0}" != 0 ]; then
    "$B/components/video_splitter/video_splitter" "${COMMON[@]}" >"$OUT/video_splitter.log" 2>&1 &
    pids+=($!)
  fi
  echo "-- console: http://127.0.0.1:$console_port/ ($OUT/console.log)"
fi
"$B/tools/mimic/mimic" monitor "${COMMON[@]}" --set robot=nao_v5 --set idle_exit_s=2 \
  --set duration_s=$((SECONDS_OF_MOTION + 60)) \
  --set summary_json="$OUT/summary.json" --set plot_png="$OUT/trajectories.png" --set progress_period_s=1 \
  >"$OUT/monitor.txt" 2> >(tee "$OUT/monitor.log" >&2) &
monitor=$!
pids+=($monitor)
# The safety filter and the robot adapter start disabled: the operator's enable (here, this script)
# arms them, once both are up (the robot adapter's model build takes a moment), confirmed by both.
if ! "$B/components/safety_filter/safety_estop" "${COMMON[@]}" --set action=enable --set source=main_job \
    --set 'confirm=[safety_filter,robot_adapter]' --set wait_s=60 >"$OUT/enable.log" 2>&1; then
  echo "main job: FAILED: the operator's enable was not confirmed"; tail -5 "$OUT/enable.log"; exit 1
fi
echo "-- enabled (safety_estop --set action=enable): the safety filter and the robot adapter follow"
echo "-- replaying $((frames + 1)) frames at 120 Hz$([ ${#replay_limit[@]} -gt 0 ] && echo " (the 22.9 s take looped)")"
rc=0
"${replay_limit[@]}" "$B/tools/replay/mimic_replay" "${COMMON[@]}" --set destination_port="$PORT" "${replay_args[@]}" \
  >"$OUT/replay.log" 2>&1 || rc=$?
# timeout's 124: the looped replay was stopped on time
if [ "$rc" -ne 0 ] && ! { [ "$rc" -eq 124 ] && [ ${#replay_limit[@]} -gt 0 ]; }; then
  echo "main job: FAILED: mimic_replay exited with $rc"; tail -5 "$OUT/replay.log"; exit 1
fi
wait "$monitor" || true
cat "$OUT/monitor.txt"
python3 - "$OUT/summary.json" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
v = s["violations"]
bad = s["gated_violations"]  # the monitor's gate (position, NaN, robot state); the rest is reported
stages = {x["topic"]: x for x in s["stages"]}
cmd = stages["robot/joint_command"]
if cmd["samples"] == 0:
    print("main job: FAILED: no joint commands reached the robot"); sys.exit(1)
if bad:
    print(f"main job: FAILED: {bad} limit violations ({', '.join(s['gate'])})"); sys.exit(1)
print(f"main job: ok: {cmd['samples']} commands, MVN datagram -> joint command p50 {cmd['latency_p50_us']:.0f} us, "
      f"p99 {cmd['latency_p99_us']:.0f} us, 0 limit violations ({', '.join(s['gate'])}), "
      f"{s['safety_interventions']} safety interventions; reported: command velocity {v['command_velocity']}, "
      f"acceleration {v['command_acceleration']} (finite differences)")
EOF
echo "== main job done: $OUT/summary.json, $OUT/trajectories.png"
