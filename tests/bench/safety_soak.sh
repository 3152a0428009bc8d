#!/usr/bin/env bash
# safety_soak.sh: the adversarial soak at scale (docs/safety.md, "Proof at scale"). Real processes
# on loopback: safety_filter, robot_adapter (kinematic NAO), `mimic monitor` (the oracle: finite
# differences of robot/joint_command and robot/joint_state against the profile's limits) and
# safety_soak (the adversarial operator, tests/pipeline/safety_soak.cpp). Prints what was sent, the
# monitor's summary (violations, stops at e-stops, interventions by kind) and the filter's counters.
# Soak.* in pipeline_test is the same with 12000 targets, with assertions.
#
#   tests/bench/safety_soak.sh <build-dir> [targets] [rate_hz]     (default 1000000 at 2000 Hz)
#
# A benchmark: its exit status says whether every process ran and wrote its summary (0) or not (1);
# the figures are for the reader (and the note that records a run).
set -u -o pipefail
[[ $# -ge 1 && $1 != -h && $1 != --help ]] || { sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
BUILD=$(cd "$1" && pwd) || exit 2
TARGETS=${2:-1000000}
RATE=${3:-2000}
MIMIC=$BUILD/tools/mimic/mimic
FILTER=$BUILD/components/safety_filter/safety_filter
ADAPTER=$BUILD/components/robot_adapter/robot_adapter
SOAK=$BUILD/tests/pipeline/safety_soak
for exe in "$MIMIC" "$FILTER" "$ADAPTER" "$SOAK"; do
  [[ -x $exe ]] || { echo "safety_soak: missing $exe (build the tree first)" >&2; exit 2; }
done
WORK=$(mktemp -d /tmp/mimic-soak.XXXXXX)
export MIMIC_STATE_DIR=$WORK/state  # a fresh e-stop latch: nothing persisted from other runs
mkdir -p "$MIMIC_STATE_DIR"
DOMAIN=${SOAK_DOMAIN:-230}  # outside the test allocator's 150..229 (tests/support/domain.hpp)
NS="soak$$_"
common=(--set "dds.domain_id=$DOMAIN" --set "dds.topic_namespace=$NS" --set robot=nao_v5)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  wait 2>/dev/null
  rm -rf "$WORK"
}
trap cleanup EXIT

"$MIMIC" monitor "${common[@]}" --set "summary_json=$WORK/monitor.json" --set progress_period_s=30 \
  --set 'gate=[command_position, command_velocity, command_acceleration, nan_commands, robot_state, state_velocity, state_acceleration]' \
  >"$WORK/monitor.log" 2>&1 &
MON=$!
pids+=("$MON")
"$ADAPTER" "${common[@]}" --set backend=kinematic --set speech.output=off >"$WORK/adapter.log" 2>&1 &
pids+=($!)
"$FILTER" "${common[@]}" >"$WORK/filter.log" 2>&1 &
pids+=($!)
t0=$(date +%s)
echo "soak: $TARGETS targets at $RATE Hz, domain $DOMAIN (logs: $WORK until the end)"
if ! "$SOAK" "${common[@]}" --set "targets=$TARGETS" --set "rate_hz=$RATE" --set "summary_json=$WORK/sent.json"; then
  echo "safety_soak: the soak driver failed" >&2
  tail -20 "$WORK/filter.log" "$WORK/adapter.log" >&2
  exit 1
fi
sleep 1  # the last commands reach the monitor (a benchmark's pause, not a test's wait)
kill -TERM "$MON"
wait "$MON"
for p in "${pids[@]:1}"; do kill -0 "$p" 2>/dev/null || { echo "safety_soak: a process exited early" >&2; exit 1; }; done
echo "=== wall time $(( $(date +%s) - t0 )) s; machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2), commit $(git -C "$(dirname "$0")" rev-parse --short HEAD 2>/dev/null)"
echo "=== mimic monitor"
sed -n '/== pipeline summary/,$p' "$WORK/monitor.log"
[[ -s $WORK/monitor.json ]] || { echo "safety_soak: no monitor summary" >&2; exit 1; }
python3 - "$WORK/monitor.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
print("=== violations (gated: all seven checks):", m["gated_violations"], m["violations"])
print("    stops at e-stops (not violations):", m["estop"])
print("    worst observed/allowed:", {k: v for k, v in m["finite_differences"].items() if "worst" in k})
for e in m.get("violation_examples", [])[:10]: print("    example:", e)
PY
exit 0
