#!/usr/bin/env bash
# latency_bench.sh: round-trip latency of the mimic DDS facade over every backend pair, next to the
# vendor baselines measured in the same run, plus the 300 KB @ 30 Hz delivery check.
# docs/latency.md explains the method and records a run.
#
#   tests/bench/latency_bench.sh <build-dir> [--quick] [--keep-logs DIR]
#
#   <build-dir>   a (Release) build with `ninja bench_tools` done: it needs
#                 <build>/tools/mimic/mimic, <build>/tests/bench/fast_native_pingpong and
#                 <build>/tests/bench/facade_stream; `ddsperf` is taken from PATH (optional).
#   --quick       far fewer samples (a smoke run: checks that everything works, figures are noisy)
#   --keep-logs   keep every process's output in DIR (default: a temp dir, removed at exit)
#
# Environment: BENCH_DOMAIN_BASE (first DDS domain id tried, 100..232; default from the PID).
# All traffic stays on loopback (facade defaults: interface lo, no multicast, peers 127.0.0.1).
# Every run gets its own DDS domain id (ids with a bound UDP port are skipped) and topic channel.
#
# This is a benchmark, not a test: it prints figures and states whether the goals were met, but its
# exit status only says whether every measurement produced figures (0) or some run failed (1).
set -u -o pipefail

usage() { sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
[[ $# -ge 1 ]] || usage
[[ $1 == -h || $1 == --help ]] && usage
BUILD=$(cd "$1" && pwd) || usage
shift
QUICK=0
KEEP_LOGS=""
while [[ $# -gt 0 ]]; do
  case $1 in
    --quick) QUICK=1 ;;
    --keep-logs) KEEP_LOGS=${2:?--keep-logs needs a directory}; shift ;;
    *) usage ;;
  esac
  shift
done

MIMIC=$BUILD/tools/mimic/mimic
NATIVE=$BUILD/tests/bench/fast_native_pingpong
STREAM=$BUILD/tests/bench/facade_stream
for exe in "$MIMIC" "$NATIVE" "$STREAM"; do
  [[ -x $exe ]] || { echo "latency_bench: missing $exe (run: ninja -C $BUILD bench_tools)" >&2; exit 2; }
done
DDSPERF=$(command -v ddsperf || true)

# ---- sizes of the run ---------------------------------------------------------------------------
SMALL=1024      # 1 KiB
LARGE=307200    # 300 KB (300 KiB)
RATE_HZ=200     # the paced 1 KiB row: a control stream's rate
if [[ $QUICK == 1 ]]; then
  N_SMALL=300;  W_SMALL=30;  N_LARGE=60;   W_LARGE=10; N_RATE=200; W_RATE=10
  DDSPERF_S=3   # ddsperf ping duration; its first 1 s window (discovery, warm-up) is dropped
  STREAM_N=60   # delivery: samples at STREAM_HZ (2 s)
else
  N_SMALL=5000; W_SMALL=200; N_LARGE=1000; W_LARGE=50; N_RATE=2000; W_RATE=50
  DDSPERF_S=5
  STREAM_N=300  # 10 s at 30 Hz
fi
DDSPERF_RATE_S=$((N_RATE / RATE_HZ + 2))  # ddsperf at RATE_HZ: as many samples, plus the dropped window
# The round-trip columns: payload bytes, rate (0 = back to back), QoS group. Reliable (QoS command:
# e-stops, mode requests) and best effort (QoS sensor_stream: the control path's targets and
# commands); each program restarts its pong per group.
COLS=(b2b_1k b2b_300k rate_1k be_b2b_1k be_rate_1k)
declare -A COL_SIZE=([b2b_1k]=$SMALL [b2b_300k]=$LARGE [rate_1k]=$SMALL [be_b2b_1k]=$SMALL [be_rate_1k]=$SMALL)
declare -A COL_RATE=([b2b_1k]=0 [b2b_300k]=0 [rate_1k]=$RATE_HZ [be_b2b_1k]=0 [be_rate_1k]=$RATE_HZ)
declare -A COL_N=([b2b_1k]=$N_SMALL [b2b_300k]=$N_LARGE [rate_1k]=$N_RATE [be_b2b_1k]=$N_SMALL [be_rate_1k]=$N_RATE)
declare -A COL_W=([b2b_1k]=$W_SMALL [b2b_300k]=$W_LARGE [rate_1k]=$W_RATE [be_b2b_1k]=$W_SMALL [be_rate_1k]=$W_RATE)
GROUPS_=(command sensor_stream)
declare -A GROUP_COLS=([command]="b2b_1k b2b_300k rate_1k" [sensor_stream]="be_b2b_1k be_rate_1k")
STREAM_HZ=30
RUN_TIMEOUT=120  # upper bound for any single process (s)

BENCH_NAME=latency_bench
# shellcheck source=lib.sh
source "$(dirname "$0")/lib.sh"

# Results: R_<key>_<size>=("p50 p99 received lost")
declare -A RES

# ---- latency: facade pairs -----------------------------------------------------------------------
# One `mimic pong` per pair; one `mimic ping` run against it per column (1 KiB and 300 KB back to
# back: the next probe leaves as soon as the reply is in; 1 KiB at RATE_HZ), QoS command (reliable).
# $3 = step_thread of both ends: dds (answer / take on the delivery thread, the default) or node
# (the listener wakes the node's thread: one hand-off per hop).
run_facade_pair() {
  local pv=$1 gv=$2 st=${3:-dds} key="$1->$2" log pong col out q
  [[ $st == dds ]] || key="$key,$st"
  pick_domain
  log=$LOGS/facade_${pv}_${gv}_$st
  note "facade $key (domain $DOM)"
  for q in "${GROUPS_[@]}"; do
    "$MIMIC" pong --set dds.vendor="$gv" --set dds.domain_id="$DOM" --set channel="$CHANNEL" \
      --set qos="$q" --set step_thread="$st" --log-level warn >"$log.pong.$q.log" 2>&1 &
    pong=$!
    PIDS+=("$pong")
    for col in ${GROUP_COLS[$q]}; do
      out=$log.ping.$col.log
      timeout "$RUN_TIMEOUT" "$MIMIC" ping --set dds.vendor="$pv" --set dds.domain_id="$DOM" \
        --set channel="$CHANNEL" --set qos="$q" --set step_thread="$st" --set rate_hz="${COL_RATE[$col]}" \
        --set count="${COL_N[$col]}" --set warmup="${COL_W[$col]}" --set payload_bytes="${COL_SIZE[$col]}" \
        --log-level warn >"$out" 2>&1 || { note "  ping $col failed (see $out)"; FAILED=1; }
      RES["$key,$col"]=$(parse_probe "$out")
    done
    stop_pid "$pong"
  done
}

# ---- latency: native Fast DDS --------------------------------------------------------------------
run_native() {  # $1: key, $2: extra flag ("" or --handoff)
  local key=$1 flag=$2 log pong col out rate q be
  pick_domain
  log=$LOGS/native${flag//-/_}
  note "$key (domain $DOM)"
  for q in "${GROUPS_[@]}"; do
    be=()
    [[ $q == command ]] || be=(--best-effort)
    "$NATIVE" pong --domain "$DOM" --channel "$CHANNEL" $flag "${be[@]}" >"$log.pong.$q.log" 2>&1 &
    pong=$!
    PIDS+=("$pong")
    for col in ${GROUP_COLS[$q]}; do
      out=$log.ping.$col.log
      rate=()
      [[ ${COL_RATE[$col]} == 0 ]] || rate=(--rate "${COL_RATE[$col]}")
      timeout "$RUN_TIMEOUT" "$NATIVE" ping --domain "$DOM" --channel "$CHANNEL" --count "${COL_N[$col]}" \
        --warmup "${COL_W[$col]}" --size "${COL_SIZE[$col]}" "${rate[@]}" "${be[@]}" $flag >"$out" 2>&1 ||
        { note "  ping $col failed (see $out)"; FAILED=1; }
      RES["$key,$col"]=$(parse_probe "$out")
    done
    stop_pid "$pong"
  done
}

# ---- latency: ddsperf (Cyclone's own tool) --------------------------------------------------------
run_ddsperf() {  # $1: key, $2: listener|waitset
  local key=$1 mode=$2 log pong col out rate secs q be
  if [[ -z $DDSPERF ]]; then
    for col in "${COLS[@]}"; do RES["$key,$col"]="n/a n/a 0 0"; done
    note "$key: ddsperf not found, skipped"
    return
  fi
  pick_domain
  log=$LOGS/ddsperf_$mode
  note "$key (domain $DOM)"
  for q in "${GROUPS_[@]}"; do
    be=()
    [[ $q == command ]] || be=(-u)
    CYCLONEDDS_URI=file://$CYCLONE_XML "$DDSPERF" "${be[@]}" -i "$DOM" pong "$mode" >"$log.pong.$q.log" 2>&1 &
    pong=$!
    PIDS+=("$pong")
    for col in ${GROUP_COLS[$q]}; do
      out=$log.ping.$col.log
      rate=() secs=$DDSPERF_S
      [[ ${COL_RATE[$col]} == 0 ]] || { rate=("${COL_RATE[$col]}Hz"); secs=$DDSPERF_RATE_S; }
      CYCLONEDDS_URI=file://$CYCLONE_XML timeout "$RUN_TIMEOUT" "$DDSPERF" "${be[@]}" -i "$DOM" -D "$secs" \
        ping "${rate[@]}" size "${COL_SIZE[$col]}" "$mode" >"$out" 2>&1 ||
        { note "  ddsperf ping $col failed (see $out)"; FAILED=1; }
      RES["$key,$col"]=$(parse_ddsperf "$out" "${COL_SIZE[$col]}")
    done
    stop_pid "$pong"
  done
}

# ---- delivery: 300 KB at 30 Hz, one way ----------------------------------------------------------
declare -A DEL
run_stream_pair() {
  local sv=$1 rv=$2 key="$1->$2" log recv
  pick_domain
  log=$LOGS/stream_${sv}_${rv}
  note "delivery $key (domain $DOM)"
  timeout "$RUN_TIMEOUT" "$STREAM" recv --vendor "$rv" --domain "$DOM" --channel "$CHANNEL" --qos command \
    --count "$STREAM_N" >"$log.recv.log" 2>&1 &
  recv=$!
  PIDS+=("$recv")
  timeout "$RUN_TIMEOUT" "$STREAM" send --vendor "$sv" --domain "$DOM" --channel "$CHANNEL" --qos command \
    --count "$STREAM_N" --rate "$STREAM_HZ" --size "$LARGE" >"$log.send.log" 2>&1 ||
    { note "  sender failed (see $log.send.log)"; FAILED=1; }
  wait "$recv" || { note "  receiver failed (see $log.recv.log)"; FAILED=1; }
  stop_pid "$recv"
  DEL["$key"]=$(awk '
    /stream recv:/ { for (i = 1; i <= NF; i++) {
        if ($i == "expected") e = $(i + 1); if ($i == "received") r = $(i + 1)
        if ($i == "p50") p50 = $(i + 1); if ($i == "p99") p99 = $(i + 1); if ($i == "max") mx = $(i + 1) } }
    END { if (e == "") print "n/a 0 n/a n/a n/a"; else print e, r, p50, p99, mx }' "$log.recv.log")
  local hz
  hz=$(awk '/stream send:/ { for (i = 1; i <= NF; i++) if ($i == "Hz),") print substr($(i - 1), 2) }' "$log.send.log")
  DEL["$key,hz"]=${hz:-n/a}
  local miss
  miss=$(sed -n 's/^stream recv: missing seq //p' "$log.recv.log" | tr ' ' ',')
  DEL["$key,missing"]=${miss:--}
}

# ---- run ------------------------------------------------------------------------------------------
T0=$(date +%s)
echo "mimic latency benchmark ($([[ $QUICK == 1 ]] && echo quick || echo full) mode) -- $(date -u '+%Y-%m-%d %H:%M UTC'), $(nproc) CPUs, load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "logs: $LOGS$([[ -z $KEEP_LOGS ]] && echo ' (removed at exit; --keep-logs DIR keeps them)')"
PAIRS=("fast fast" "fast cyclone" "cyclone fast" "cyclone cyclone")
# Each facade row runs right next to its vendor baselines, so that load changes on the (shared)
# host bias the comparison as little as possible.
run_facade_pair fast fast
run_facade_pair fast fast node
run_native "native" ""
run_native "native-handoff" "--handoff"
run_facade_pair cyclone cyclone
run_facade_pair cyclone cyclone node
run_ddsperf "ddsperf" listener
run_ddsperf "ddsperf-waitset" waitset
run_facade_pair fast cyclone
run_facade_pair cyclone fast
for pr in "${PAIRS[@]}"; do run_stream_pair $pr; done
T1=$(date +%s)

# ---- report ---------------------------------------------------------------------------------------
field() { local v=${RES["$1,$2"]:-"n/a n/a 0 0"}; echo "$v" | cut -d' ' -f"$3"; }
ratio() {  # a / b as "1.23x"
  awk -v a="$1" -v b="$2" 'BEGIN { if (a == "n/a" || b == "n/a" || b + 0 == 0) print "n/a"; else printf "%.2fx\n", a / b }'
}
within() {  # "met" / "NOT met" for a <= f * b
  awk -v a="$1" -v b="$2" -v f="$3" 'BEGIN { if (a == "n/a" || b == "n/a") print "n/a"; else print (a <= f * b) ? "met" : "NOT met" }'
}

echo
echo "Round trip, us (ping-pong, one probe outstanding): back to back ${N_SMALL} x 1 KiB and ${N_LARGE} x 300 KB, ${N_RATE} x 1 KiB at ${RATE_HZ} Hz"
echo "reliable = QoS command (keep-last 16); best effort = QoS sensor_stream (keep-last 4, the control path's targets and commands)"
printf '%-33s|%s|%s|%s|%s|%s\n' "" "   reliable 1 KiB" "  reliable 300 KB" " reliable ${RATE_HZ} Hz" " best effort 1 KiB" " best eff. ${RATE_HZ} Hz"
printf '%-33s|%s|%s|%s|%s|%s\n' "row (pinger -> ponger)" "$(printf ' %7s %8s ' p50 p99)" "$(printf ' %7s %8s ' p50 p99)" "$(printf ' %7s %8s ' p50 p99)" "$(printf ' %7s %8s ' p50 p99)" "$(printf ' %7s %8s ' p50 p99)"
printf -- '-%.0s' {1..120}; echo
row() {  # label key
  local line c
  line=$(printf '%-33s' "$1")
  for c in "${COLS[@]}"; do line+=$(printf '| %7s %8s ' "$(field "$2" "$c" 1)" "$(field "$2" "$c" 2)"); done
  echo "$line"
}
row "facade fast -> fast" "fast->fast"
row "facade fast -> cyclone" "fast->cyclone"
row "facade cyclone -> fast" "cyclone->fast"
row "facade cyclone -> cyclone" "cyclone->cyclone"
row "native Fast DDS (listener echo)" native
row "ddsperf (Cyclone, listener)" ddsperf
printf -- '-%.0s' {1..120}; echo
echo "the listener only wakes an application thread (one hand-off per hop):"
row "facade fast->fast step_thread node" "fast->fast,node"
row "facade cyclone->cyclone node" "cyclone->cyclone,node"
row "native Fast DDS --handoff" native-handoff
row "ddsperf waitset" ddsperf-waitset
lost_note=""
for k in fast-\>fast fast-\>cyclone cyclone-\>fast cyclone-\>cyclone fast-\>fast,node cyclone-\>cyclone,node native native-handoff; do
  for c in "${COLS[@]}"; do
    l=$(field "$k" "$c" 4)
    [[ $l != 0 ]] && lost_note+=" $k/$c:$l"
  done
done
[[ -n $lost_note ]] && echo "  probes without reply within 1 s:$lost_note"
echo "  ddsperf: its own ping/pong (topic KeyedSeq, keep-last 1), round trip = 2 x its printed latency,"
echo "  median over its 1 s windows (first window dropped), -u for best effort; round trips per column:$(for c in "${COLS[@]}"; do printf ' %s' "$(field ddsperf "$c" 3)"; done)."

echo
echo "Goals (p50, 1 KiB): facade <= 1.2x its vendor's own baseline; facade Fast DDS <= 1.5x ddsperf"
for c in b2b_1k rate_1k be_b2b_1k be_rate_1k; do
  case $c in
    b2b_1k) label="reliable, back to back" ;; rate_1k) label="reliable, ${RATE_HZ} Hz" ;;
    be_b2b_1k) label="best effort, back to back" ;; be_rate_1k) label="best effort, ${RATE_HZ} Hz" ;;
  esac
  f=$(field fast-\>fast "$c" 1) n=$(field native "$c" 1) y=$(field cyclone-\>cyclone "$c" 1) d=$(field ddsperf "$c" 1)
  printf '  %-26s fast->fast / native Fast DDS %s (%s); cyclone->cyclone / ddsperf %s (%s); fast->fast / ddsperf %s (%s)\n' \
    "$label:" "$(ratio "$f" "$n")" "$(within "$f" "$n" 1.2)" "$(ratio "$y" "$d")" "$(within "$y" "$d" 1.2)" "$(ratio "$f" "$d")" "$(within "$f" "$d" 1.5)"
done
echo "  (300 KB, reliable, back to back: fast->fast / native $(ratio "$(field fast-\>fast b2b_300k 1)" "$(field native b2b_300k 1)"), cyclone->cyclone / ddsperf $(ratio "$(field cyclone-\>cyclone b2b_300k 1)" "$(field ddsperf b2b_300k 1)"); no goal)"
echo "  the hand-off step_thread dds saves, node / dds, 1 KiB back to back: fast $(ratio "$(field fast-\>fast,node b2b_1k 1)" "$(field fast-\>fast b2b_1k 1)") (best effort $(ratio "$(field fast-\>fast,node be_b2b_1k 1)" "$(field fast-\>fast be_b2b_1k 1)")), cyclone $(ratio "$(field cyclone-\>cyclone,node b2b_1k 1)" "$(field cyclone-\>cyclone b2b_1k 1)") (best effort $(ratio "$(field cyclone-\>cyclone,node be_b2b_1k 1)" "$(field cyclone-\>cyclone be_b2b_1k 1)"))"

echo
echo "Delivery: 300 KB samples at ${STREAM_HZ} Hz for $((STREAM_N / STREAM_HZ)) s, one way, QoS command (reliable, keep-last 16)"
printf '%-26s | %5s %8s %9s | %9s %9s %9s | %7s | %s\n' "pair (sender -> receiver)" "sent" "received" "arrived" "1-way p50" "p99 us" "max us" "send Hz" "missing seq"
printf -- '-%.0s' {1..100}; echo
all_ok=1 only_first=1
for pr in "${PAIRS[@]}"; do
  set -- $pr
  k="$1->$2"
  read -r e r p50 p99 mx <<<"${DEL[$k]:-n/a 0 n/a n/a n/a}"
  frac=$(awk -v e="$e" -v r="$r" 'BEGIN { if (e == "n/a" || e == 0) print "n/a"; else printf "%.1f %%\n", 100 * r / e }')
  if [[ $frac != "100.0 %" ]]; then
    all_ok=0
    [[ ${DEL[$k,missing]} == 1 ]] || only_first=0
  fi
  printf '%-26s | %5s %8s %9s | %9s %9s %9s | %7s | %s\n' "facade $1 -> $2" "$e" "$r" "$frac" "$p50" "$p99" "$mx" "${DEL[$k,hz]}" "${DEL[$k,missing]}"
done
if [[ $all_ok == 1 ]]; then
  verdict=met
elif [[ $only_first == 1 ]]; then
  verdict="NOT met (only seq 1, the first sample after discovery, is missing)"
else
  verdict="NOT met"
fi
echo "Goal: 100 % arrive on every pair: $verdict"
echo
echo "total run time $((T1 - T0)) s$([[ $FAILED == 1 ]] && echo '; SOME RUNS FAILED (see the logs)')"
exit $FAILED
