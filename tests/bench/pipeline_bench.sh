#!/usr/bin/env bash
# pipeline_bench.sh: the control path's latency on one host, per hop and end to end, for the main
# job and the variants that may not move it (docs/latency.md, "Control path"), next to a raw DDS
# one-way measured in the same run, per vendor.
#
#   tests/bench/pipeline_bench.sh <build-dir> [--seconds S] [--vendors "fast cyclone"]
#                                 [--variants "main kinematic no_monitor camera camera_rt node_thread"]
#                                 [--repeat N] [--quick] [--keep-logs DIR] [--json FILE]
#
#   <build-dir>  a Release build with mimic_executables and bench_tools built
#   --seconds    seconds of replayed motion per run (default 12; --quick: 4)
#   --repeat     runs of every variant, interleaved; each figure is the median over them (default 1)
#   --json       also write every figure to FILE
#
# Every run: mimic_replay (CMU 01_01 as Xsens MVN UDP, 120 Hz) -> mvn_gateway -> retargeter ->
# safety_filter -> robot_adapter, each its own process, enabled like the main job; `mimic latency`
# measures (stages body_pose, joint_target, joint_command, joint_state). Variants:
#   main         MuJoCo NAO, `mimic monitor` attached, camera off, step_thread dds (the main job)
#   kinematic    the kinematic robot backend instead of MuJoCo
#   no_monitor   main without `mimic monitor` (mimic latency still reads the four topics)
#   camera       main with the robot's head camera rendered and published at 30 Hz
#   node_thread  main with step_thread=node in retargeter and safety_filter (one wake-up hand-off
#                per hop: the design before the StepDriver)
#   camera_rt    camera with realtime.priority=RT_PRIORITY (default 20) for mvn_gateway, retargeter
#                and safety_filter (the robot adapter, which renders the camera, stays normal);
#                needs root or an rtprio limit
#   console      main with the browser console attached (components/console), no client
#   console_clients  console with 50 WebSocket clients (25 pages, 25 Foxglove clients subscribed to
#                every channel: tests/console/js/load_clients.mjs, needs the build's npm packages)
# Raw DDS one-way, beside each run at the pipeline's rate (120 Hz, 1 KiB, best effort like the
# control topics): half the round trip of ddsperf -u (Cyclone) or fast_native_pingpong
# --best-effort (Fast DDS) on their own domain. A benchmark: it prints figures and verdicts; its
# exit status only says whether every run produced figures.
set -u -o pipefail

usage() { sed -n '2,/^set -u/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; exit 2; }
[[ $# -ge 1 ]] || usage
[[ $1 == -h || $1 == --help ]] && usage
BUILD=$(cd "$1" && pwd) || usage
shift
SECS=12 REPEAT=1 VENDORS="fast cyclone" VARIANTS="main kinematic no_monitor camera camera_rt node_thread" KEEP_LOGS="" JSON=""
QUICK=0
while [[ $# -gt 0 ]]; do
  case $1 in
    --seconds) SECS=${2:?}; shift ;;
    --vendors) VENDORS=${2:?}; shift ;;
    --variants) VARIANTS=${2:?}; shift ;;
    --repeat) REPEAT=${2:?}; shift ;;
    --quick) QUICK=1 ;;
    --keep-logs) KEEP_LOGS=${2:?--keep-logs needs a directory}; shift ;;
    --json) JSON=${2:?}; shift ;;
    *) usage ;;
  esac
  shift
done
[[ $QUICK == 1 ]] && SECS=4
case "$SECS" in ''|*[!0-9]*|0) echo "pipeline_bench: --seconds must be a whole number > 0" >&2; exit 2 ;; esac

declare -A EXE=(
  [mimic]=$BUILD/tools/mimic/mimic [replay]=$BUILD/tools/replay/mimic_replay
  [mvn_gateway]=$BUILD/components/mvn_gateway/mvn_gateway [retargeter]=$BUILD/components/retargeter/retargeter
  [safety_filter]=$BUILD/components/safety_filter/safety_filter [estop]=$BUILD/components/safety_filter/safety_estop
  [robot_adapter]=$BUILD/components/robot_adapter/robot_adapter [native]=$BUILD/tests/bench/fast_native_pingpong)
for k in "${!EXE[@]}"; do
  [[ -x ${EXE[$k]} ]] || { echo "pipeline_bench: missing ${EXE[$k]} (ninja -C $BUILD mimic_executables bench_tools)" >&2; exit 2; }
done
DDSPERF=$(command -v ddsperf || true)
ROOT=$(cd "$(dirname "$0")/../.." && pwd)

BENCH_NAME=pipeline_bench
# shellcheck source=lib.sh
source "$(dirname "$0")/lib.sh"

RATE_HZ=120
declare -A R  # R[vendor,variant,key] = value

# p50/p99 (us) of one hop of a `mimic latency` summary: "p50 p99 matched"
hop() {
  python3 - "$1" "$2" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
for h in s.get("hops", []):
    if h["name"] == sys.argv[2]:
        l = h["latency_ms"]
        if h["matched"]:
            print(f'{l["p50"] * 1e3:.0f} {l["p99"] * 1e3:.0f} {h["matched"]}')
            sys.exit(0)
print("n/a n/a 0")
PY
}

run_variant() {  # vendor variant repeat
  local v=$1 var=$2 rep=$3 dir=$LOGS/$1_$2_$3 backend=mujoco camera=0 st=dds monitor=1 console=0 ns port pids=() p rt=()
  case $var in
    main) ;;
    kinematic) backend=kinematic ;;
    no_monitor) monitor=0 ;;
    camera) camera=30 ;;
    node_thread) st=node ;;
    camera_rt) camera=30 rt=(--set realtime.priority="${RT_PRIORITY:-20}") ;;
    console) console=1 ;;
    console_clients) console=50 ;;
    *) echo "pipeline_bench: unknown variant $var" >&2; exit 2 ;;
  esac
  mkdir -p "$dir"
  pick_domain
  local dom=$DOM
  pick_domain
  local raw_dom=$DOM
  ns="pbench_$$_$var" port=$((21000 + ($$ + dom) % 20000))
  note "$v $var, run $rep of $REPEAT (domain $dom, raw DDS domain $raw_dom)"
  local common=(--set dds.vendor="$v" --set dds.domain_id="$dom" --set dds.topic_namespace="$ns" --log-level warn)
  export MIMIC_STATE_DIR=$dir/state
  "${EXE[robot_adapter]}" "${common[@]}" --set backend="$backend" --set robot=nao_v5 --set speech_dir="$dir/speech" \
    --set camera_rate_hz="$camera" >"$dir/robot_adapter.log" 2>&1 &
  pids+=($!)
  "${EXE[safety_filter]}" "${common[@]}" "${rt[@]}" --set robot=nao_v5 --set step_thread="$st" >"$dir/safety_filter.log" 2>&1 &
  pids+=($!)
  "${EXE[retargeter]}" "${common[@]}" "${rt[@]}" --set robot=nao_v5 --set step_thread="$st" >"$dir/retargeter.log" 2>&1 &
  pids+=($!)
  "${EXE[mvn_gateway]}" "${common[@]}" "${rt[@]}" --set bind_address=127.0.0.1 --set port="$port" >"$dir/mvn_gateway.log" 2>&1 &
  pids+=($!)
  if [[ $monitor == 1 ]]; then
    "${EXE[mimic]}" monitor "${common[@]}" --set robot=nao_v5 --set duration_s=$((SECS + 60)) \
      --set summary_json="$dir/monitor.json" >"$dir/monitor.txt" 2>&1 &
    pids+=($!)
  fi
  if [[ $console -gt 0 ]]; then
    "$BUILD/components/console/console" "${common[@]}" --set port=0 >"$dir/console.log" 2>&1 &
    pids+=($!)
    if [[ $console -gt 1 ]]; then
      local cport=""
      for _ in $(seq 200); do
        cport=$(sed -n 's|^console: serving http://127.0.0.1:\([0-9]*\)/.*|\1|p' "$dir/console.log")
        [[ -n $cport ]] && break
        sleep 0.1
      done
      if [[ -z $cport ]]; then
        note "  the console did not start (see $dir/console.log)"; FAILED=1
      else
        [[ -d $BUILD/tests/console/js/node_modules ]] ||
          (cd "$BUILD/tests/console/js" && npm ci --no-audit --no-fund >/dev/null 2>&1)
        # at nice 19: the clients stand for browsers on other machines; the console's own cost is
        # what is measured
        nice -n 19 node "$BUILD/tests/console/js/load_clients.mjs" --url "ws://127.0.0.1:$cport/ws" --clients "$console" \
          >"$dir/clients.log" 2>&1 &
        pids+=($!)
      fi
    fi
  fi
  "${EXE[mimic]}" latency "${common[@]}" --set duration_s=0 --set skip_s=1 \
    --set 'stages=[body_pose,joint_target,joint_command,joint_state]' --set clock.probes=0 \
    --set label="${v}_$var" --set summary_json="$dir/latency.json" >"$dir/latency.txt" 2>&1 &
  local lat=$!
  pids+=($lat)
  PIDS+=("${pids[@]}")
  # raw DDS beside the run: the same rate and size, best effort, its own domain
  local raw_pong raw_ping
  if [[ $v == cyclone ]]; then
    if [[ -n $DDSPERF ]]; then
      CYCLONEDDS_URI=file://$CYCLONE_XML "$DDSPERF" -u -i "$raw_dom" pong >"$dir/raw.pong.log" 2>&1 &
      raw_pong=$!
    fi
  else
    "${EXE[native]}" pong --domain "$raw_dom" --best-effort >"$dir/raw.pong.log" 2>&1 &
    raw_pong=$!
  fi
  [[ -n ${raw_pong:-} ]] && PIDS+=("$raw_pong")
  if ! "${EXE[estop]}" "${common[@]}" --set action=enable --set source=pipeline_bench \
      --set 'confirm=[safety_filter,robot_adapter]' --set wait_s=60 >"$dir/enable.log" 2>&1; then
    note "  enable not confirmed (see $dir/enable.log)"; FAILED=1
  fi
  if [[ $v == cyclone && -n ${raw_pong:-} ]]; then
    CYCLONEDDS_URI=file://$CYCLONE_XML timeout $((SECS + 30)) "$DDSPERF" -u -i "$raw_dom" -D $((SECS + 1)) \
      ping "${RATE_HZ}Hz" size 1024 >"$dir/raw.ping.log" 2>&1 &
    raw_ping=$!
  elif [[ $v == fast ]]; then
    timeout $((SECS + 30)) "${EXE[native]}" ping --domain "$raw_dom" --best-effort --rate "$RATE_HZ" \
      --count $((SECS * RATE_HZ)) --warmup 20 --size 1024 >"$dir/raw.ping.log" 2>&1 &
    raw_ping=$!
  fi
  [[ -n ${raw_ping:-} ]] && PIDS+=("$raw_ping")
  local load0
  load0=$(cut -d' ' -f1 /proc/loadavg)
  "${EXE[replay]}" "${common[@]}" --set destination_port="$port" --set end_frame=$((SECS * RATE_HZ - 1)) \
    >"$dir/replay.log" 2>&1 || { note "  replay failed (see $dir/replay.log)"; FAILED=1; }
  R[$v,$var,$rep,load]="$load0-$(cut -d' ' -f1 /proc/loadavg)"
  [[ -n ${raw_ping:-} ]] && { wait "$raw_ping" 2>/dev/null; stop_pid "$raw_ping"; }
  # the replay is over (and the raw ping, which runs as long): mimic latency (duration 0 = until
  # stopped) writes its summary on SIGTERM; then the pipeline stops
  stop_pid "$lat"
  for p in "${pids[@]}" ${raw_pong:-}; do stop_pid "$p"; done
  local raw
  if [[ $v == cyclone ]]; then raw=$(parse_ddsperf "$dir/raw.ping.log" 1024); else raw=$(parse_probe "$dir/raw.ping.log"); fi
  R[$v,$var,$rep,raw]=$(awk -v p="${raw%% *}" 'BEGIN { if (p == "n/a") print "n/a"; else printf "%.0f", p / 2 }')
  R[$v,$var,$rep,gateway]=$(hop "$dir/latency.json" "source -> body_pose")
  R[$v,$var,$rep,retarget]=$(hop "$dir/latency.json" "body_pose -> joint_target")
  R[$v,$var,$rep,safety]=$(hop "$dir/latency.json" "joint_target -> joint_command")
  R[$v,$var,$rep,e2e]=$(hop "$dir/latency.json" "source -> joint_command")
  [[ ${R[$v,$var,$rep,e2e]} == n/a* ]] && { note "  no end-to-end figure (see $dir/latency.txt)"; FAILED=1; }
  if [[ $monitor == 1 && -f $dir/monitor.json ]]; then
    R[$v,$var,$rep,gated]=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["gated_violations"])' "$dir/monitor.json" 2>/dev/null || echo n/a)
  else
    R[$v,$var,$rep,gated]=-
  fi
}

T0=$(date +%s)
echo "mimic pipeline benchmark -- $(date -u '+%Y-%m-%d %H:%M UTC'), commit $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo ?)$(git -C "$ROOT" diff --quiet HEAD 2>/dev/null || echo ' (+ uncommitted changes)'), $(nproc) CPUs, load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "$SECS s of CMU 01_01 at ${RATE_HZ} Hz per run, $REPEAT run(s) per variant; logs: $LOGS$([[ -z $KEEP_LOGS ]] && echo ' (removed at exit; --keep-logs DIR keeps them)')"
# repeats interleave the variants (run 1 of every variant, then run 2...), so that a change in the
# host's load spreads over all of them
for ((rep = 1; rep <= REPEAT; rep++)); do
  for v in $VENDORS; do
    for var in $VARIANTS; do run_variant "$v" "$var" "$rep"; done
  done
done
T1=$(date +%s)
# per cell: the median over the repeats of each figure (p50, p99); load: the range; gated: the sum
median() { tr ' ' '\n' | grep -v '^$' | grep -v 'n/a' | sort -g | awk '{ a[n++] = $1 } END { if (n == 0) print "n/a"; else if (n % 2) print a[int(n / 2)]; else printf "%.0f\n", (a[n / 2 - 1] + a[n / 2]) / 2 }'; }
for v in $VENDORS; do
  for var in $VARIANTS; do
    for k in gateway retarget safety e2e; do
      p50s="" p99s="" m=0
      for ((rep = 1; rep <= REPEAT; rep++)); do
        read -r a b c <<<"${R[$v,$var,$rep,$k]:-n/a n/a 0}"
        p50s+=" $a" p99s+=" $b" m=$((m + ${c:-0}))
      done
      R[$v,$var,$k]="$(echo "$p50s" | median) $(echo "$p99s" | median) $m"
    done
    raws="" loads="" gated=0
    for ((rep = 1; rep <= REPEAT; rep++)); do
      raws+=" ${R[$v,$var,$rep,raw]:-n/a}" loads+=" ${R[$v,$var,$rep,load]:-}"
      g=${R[$v,$var,$rep,gated]:--}
      [[ $g =~ ^[0-9]+$ ]] && gated=$((gated + g)) || gated=$g
    done
    R[$v,$var,raw]=$(echo "$raws" | median)
    R[$v,$var,load]=$(echo "$loads" | tr ' -' '\n\n' | grep -v '^$' | sort -g | sed -n '1p;$p' | paste -sd-)
    R[$v,$var,gated]=$gated
  done
done

f() { local x=${R[$1]:-"n/a n/a 0"}; echo "$x" | cut -d' ' -f"$2"; }
echo
echo "Control path latency, us (p50 / p99$([[ $REPEAT -gt 1 ]] && echo ", each the median of $REPEAT runs"); hops from each stage's publish stamp, source = MVN datagram arrival)"
printf '%-8s %-12s | %-9s | %-11s | %-13s | %-13s | %-13s | %6s | %s\n' vendor variant load "gateway" "retargeter hop" "safety hop" "end to end" "raw 1w" "gated"
printf -- '-%.0s' {1..110}; echo
for v in $VENDORS; do
  for var in $VARIANTS; do
    printf '%-8s %-12s | %-9s | %4s / %4s | %5s / %5s | %5s / %5s | %5s / %5s | %6s | %s\n' "$v" "$var" "${R[$v,$var,load]:-?}" \
      "$(f "$v,$var,gateway" 1)" "$(f "$v,$var,gateway" 2)" "$(f "$v,$var,retarget" 1)" "$(f "$v,$var,retarget" 2)" \
      "$(f "$v,$var,safety" 1)" "$(f "$v,$var,safety" 2)" "$(f "$v,$var,e2e" 1)" "$(f "$v,$var,e2e" 2)" \
      "${R[$v,$var,raw]:-n/a}" "${R[$v,$var,gated]:--}"
  done
done
echo "  gateway = source -> body_pose (decode + publish); retargeter hop = body_pose -> joint_target (DDS + step);"
echo "  safety hop = joint_target -> joint_command (DDS + step); end to end = source -> joint_command;"
echo "  raw 1w = half the p50 round trip of the vendor's own ping-pong at ${RATE_HZ} Hz, 1 KiB, best effort, during the run;"
echo "  gated = the monitor's gated limit violations (- = no monitor)."

verdict() { awk -v a="$1" -v b="$2" 'BEGIN { if (a == "n/a" || b == "n/a" || a == "" || b == "") print "n/a"; else print (a + 0 <= b + 0) ? "met" : "NOT met" }'; }
echo
echo "Goals"
for v in $VENDORS; do
  p50=$(f "$v,main,e2e" 1) p99=$(f "$v,main,e2e" 2) raw=${R[$v,main,raw]:-n/a}
  echo "  $v: main job end to end p50 $p50 us <= 250 ($(verdict "$p50" 250)), p99 $p99 us <= 1000 ($(verdict "$p99" 1000))"
  for hopk in retarget safety; do
    h=$(f "$v,main,$hopk" 1)
    lim=$(awk -v r="$raw" 'BEGIN { if (r == "n/a") print "n/a"; else print 2 * r }')
    echo "    hop $hopk p50 $h us <= 2 x raw one-way ($lim us): $(verdict "$h" "$lim")"
  done
  base=$(f "$v,main,e2e" 2)
  for pair in "kinematic:MuJoCo vs kinematic" "no_monitor:monitor on vs off" "camera:camera on vs off" "camera_rt:camera on vs off, control processes SCHED_FIFO"; do
    other=${pair%%:*} label=${pair#*:}
    [[ " $VARIANTS " == *" $other "* ]] || continue
    o=$(f "$v,$other,e2e" 2)
    # the variant with the extra load vs the one without: main (MuJoCo, monitor) vs kinematic /
    # no_monitor; camera vs main
    if [[ $other == camera* ]]; then with=$o without=$base; else with=$base without=$o; fi
    ratio=$(awk -v a="$with" -v b="$without" 'BEGIN { if (a == "n/a" || b == "n/a" || b + 0 == 0) print "n/a"; else printf "%+.0f %%", (a / b - 1) * 100 }')
    lim=$(awk -v b="$without" 'BEGIN { if (b == "n/a") print "n/a"; else print 1.2 * b }')
    echo "    $label: end-to-end p99 $with vs $without us ($ratio; <= +20 %: $(verdict "$with" "$lim"))"
  done
  if [[ " $VARIANTS " == *" node_thread "* ]]; then
    echo "    step_thread node (hand-off) vs dds: end to end p50 $(f "$v,node_thread,e2e" 1) vs $p50 us, p99 $(f "$v,node_thread,e2e" 2) vs $p99 us"
  fi
done
if [[ -n $JSON ]]; then
  for k in "${!R[@]}"; do printf '%s\t%s\n' "$k" "${R[$k]}"; done | python3 -c '
import json, sys
out = {}
for line in sys.stdin:
    k, v = line.rstrip("\n").split("\t")
    parts = k.split(",")
    node = out.setdefault(parts[0], {}).setdefault(parts[1], {})
    if len(parts) == 4:
        node = node.setdefault("runs", {}).setdefault(parts[2], {})
    node[parts[-1]] = v
json.dump(out, open(sys.argv[1], "w"), indent=1, sort_keys=True)' "$JSON"
fi
echo
echo "total run time $((T1 - T0)) s$([[ $FAILED == 1 ]] && echo '; SOME RUNS FAILED (see the logs)')"
exit $FAILED
