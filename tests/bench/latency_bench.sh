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
if [[ $QUICK == 1 ]]; then
  N_SMALL=300;  W_SMALL=30;  N_LARGE=60;   W_LARGE=10
  DDSPERF_S=3   # ddsperf ping duration; its first 1 s window (discovery, warm-up) is dropped
  STREAM_N=60   # delivery: samples at STREAM_HZ (2 s)
else
  N_SMALL=5000; W_SMALL=200; N_LARGE=1000; W_LARGE=50
  DDSPERF_S=5
  STREAM_N=300  # 10 s at 30 Hz
fi
STREAM_HZ=30
RUN_TIMEOUT=120  # upper bound for any single process (s)

# ---- bookkeeping ---------------------------------------------------------------------------------
if [[ -n $KEEP_LOGS ]]; then
  mkdir -p "$KEEP_LOGS" && LOGS=$(cd "$KEEP_LOGS" && pwd)
else
  LOGS=$(mktemp -d /tmp/mimic_latency_bench.XXXXXX)
fi
PIDS=()      # background processes this script started (killed by PID at exit)
FAILED=0

stop_pid() {  # stop one background process we started: TERM, then KILL after 10 s
  local pid=$1 i
  kill -TERM "$pid" 2>/dev/null || true
  for ((i = 0; i < 100; i++)); do
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.1
  done
  kill -0 "$pid" 2>/dev/null && kill -KILL "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null || true
  local keep=() p
  for p in "${PIDS[@]}"; do [[ $p == "$pid" ]] || keep+=("$p"); done
  PIDS=("${keep[@]+"${keep[@]}"}")
}
cleanup() {
  local p
  for p in "${PIDS[@]+"${PIDS[@]}"}"; do stop_pid "$p"; done
  [[ -z $KEEP_LOGS ]] && rm -rf "$LOGS"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# A DDS domain id nobody on this host uses: no bound UDP port in its RTPS port range
# (7400 + 250*d .. +249). Sets DOM; never returns the same id twice in one run.
NEXT_DOMAIN=${BENCH_DOMAIN_BASE:-$((100 + $$ % 100))}
domain_busy() {
  local lo=$((7400 + 250 * $1)) hi=$((7400 + 250 * $1 + 249)) sl local_addr rest port
  while read -r sl local_addr rest; do
    [[ $local_addr == *:* ]] || continue
    port=$((16#${local_addr##*:}))
    ((port >= lo && port <= hi)) && return 0
  done < <(cat /proc/net/udp /proc/net/udp6 2>/dev/null)
  return 1
}
pick_domain() {
  local tries
  for ((tries = 0; tries < 133; tries++)); do
    DOM=$NEXT_DOMAIN
    NEXT_DOMAIN=$((NEXT_DOMAIN >= 232 ? 100 : NEXT_DOMAIN + 1))
    domain_busy "$DOM" || return 0
  done
  echo "latency_bench: no free DDS domain id in 100..232" >&2
  exit 1
}
CHANNEL="bench$$"

# Cyclone configuration for ddsperf: what cyclone_xml() (libs/core/src/cyclone_backend.cpp)
# generates for the default DdsConfig.
CYCLONE_XML=$LOGS/cyclone_loopback.xml
cat >"$CYCLONE_XML" <<'EOF'
<CycloneDDS><Domain id="any"><General><Interfaces><NetworkInterface name="lo"/></Interfaces><AllowMulticast>false</AllowMulticast><MaxMessageSize>65500B</MaxMessageSize></General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>15</MaxAutoParticipantIndex><Peers><Peer address="127.0.0.1"/></Peers></Discovery><Internal><SocketReceiveBufferSize min="4194304B"/><SocketSendBufferSize min="4194304B"/></Internal></Domain></CycloneDDS>
EOF

# Results: R_<key>_<size>=("p50 p99 received lost")
declare -A RES

# "p50 p99 received lost" from a `mimic ping` / fast_native_pingpong output line.
parse_probe() {
  awk '/round trip us:/ {
         for (i = 1; i <= NF; i++) {
           if ($i == "p50") p50 = $(i + 1); if ($i == "p99") p99 = $(i + 1)
           if ($i == "received") r = $(i + 1); if ($i == "lost") l = $(i + 1)
         }
       }
       END { if (p50 == "") print "n/a n/a 0 0"; else print p50, p99, r, l }' "$1"
}

# ddsperf prints, once a second, latency = (t_pong_received - t_ping_sent) / 2 over that second's
# round trips (its first 20000). Drop the first window (discovery, warm-up); report the median over
# the remaining windows of 2 x the window's 50% and 99% values, and the summed count.
parse_ddsperf() {
  awk -v size="$2" '
    $0 ~ (" size " size " mean ") {
      for (i = 1; i <= NF; i++) {
        if ($i == "50%") p50[n] = 2 * $(i + 1); if ($i == "99%") p99[n] = 2 * $(i + 1)
        if ($i == "cnt") cnt[n] = $(i + 1)
      }
      n++
    }
    function median(a, k, lo,   i, j, t, m, b) {
      m = 0; for (i = lo; i < k; i++) b[m++] = a[i] + 0
      for (i = 1; i < m; i++) { t = b[i]; for (j = i - 1; j >= 0 && b[j] > t; j--) b[j + 1] = b[j]; b[j + 1] = t }
      return (m % 2) ? b[int(m / 2)] : (b[m / 2 - 1] + b[m / 2]) / 2
    }
    END {
      lo = (n > 1) ? 1 : 0
      if (n == 0) { print "n/a n/a 0 0"; exit }
      total = 0; for (i = lo; i < n; i++) total += cnt[i]
      printf "%.1f %.1f %d 0\n", median(p50, n, lo), median(p99, n, lo), total
    }' "$1"
}

note() { printf '  %s\n' "$*" >&2; }

# ---- latency: facade pairs -----------------------------------------------------------------------
# One `mimic pong` per pair; two `mimic ping` runs against it (1 KiB, then 300 KB), back to back
# (rate_hz=0: the next probe leaves as soon as the reply is in), QoS command (reliable).
run_facade_pair() {
  local pv=$1 gv=$2 key="$1->$2" log pong size n w out
  pick_domain
  log=$LOGS/facade_${pv}_${gv}
  note "facade $key (domain $DOM)"
  "$MIMIC" pong --set dds.vendor="$gv" --set dds.domain_id="$DOM" --set channel="$CHANNEL" \
    --set qos=command --log-level warn >"$log.pong.log" 2>&1 &
  pong=$!
  PIDS+=("$pong")
  for size in $SMALL $LARGE; do
    if [[ $size == "$SMALL" ]]; then n=$N_SMALL w=$W_SMALL; else n=$N_LARGE w=$W_LARGE; fi
    out=$log.ping.$size.log
    timeout "$RUN_TIMEOUT" "$MIMIC" ping --set dds.vendor="$pv" --set dds.domain_id="$DOM" \
      --set channel="$CHANNEL" --set qos=command --set rate_hz=0 --set count="$n" --set warmup="$w" \
      --set payload_bytes="$size" --log-level warn >"$out" 2>&1 || { note "  ping $size failed (see $out)"; FAILED=1; }
    RES["$key,$size"]=$(parse_probe "$out")
  done
  stop_pid "$pong"
}

# ---- latency: native Fast DDS --------------------------------------------------------------------
run_native() {  # $1: key, $2: extra flag ("" or --handoff)
  local key=$1 flag=$2 log pong size n w out
  pick_domain
  log=$LOGS/native${flag//-/_}
  note "$key (domain $DOM)"
  "$NATIVE" pong --domain "$DOM" --channel "$CHANNEL" $flag >"$log.pong.log" 2>&1 &
  pong=$!
  PIDS+=("$pong")
  for size in $SMALL $LARGE; do
    if [[ $size == "$SMALL" ]]; then n=$N_SMALL w=$W_SMALL; else n=$N_LARGE w=$W_LARGE; fi
    out=$log.ping.$size.log
    timeout "$RUN_TIMEOUT" "$NATIVE" ping --domain "$DOM" --channel "$CHANNEL" --count "$n" --warmup "$w" \
      --size "$size" $flag >"$out" 2>&1 || { note "  ping $size failed (see $out)"; FAILED=1; }
    RES["$key,$size"]=$(parse_probe "$out")
  done
  stop_pid "$pong"
}

# ---- latency: ddsperf (Cyclone's own tool) --------------------------------------------------------
run_ddsperf() {  # $1: key, $2: listener|waitset
  local key=$1 mode=$2 log pong size out
  if [[ -z $DDSPERF ]]; then
    RES["$key,$SMALL"]="n/a n/a 0 0"; RES["$key,$LARGE"]="n/a n/a 0 0"
    note "$key: ddsperf not found, skipped"
    return
  fi
  pick_domain
  log=$LOGS/ddsperf_$mode
  note "$key (domain $DOM)"
  CYCLONEDDS_URI=file://$CYCLONE_XML "$DDSPERF" -i "$DOM" pong "$mode" >"$log.pong.log" 2>&1 &
  pong=$!
  PIDS+=("$pong")
  for size in $SMALL $LARGE; do
    out=$log.ping.$size.log
    CYCLONEDDS_URI=file://$CYCLONE_XML timeout "$RUN_TIMEOUT" "$DDSPERF" -i "$DOM" -D "$DDSPERF_S" \
      ping size "$size" "$mode" >"$out" 2>&1 || { note "  ddsperf ping $size failed (see $out)"; FAILED=1; }
    RES["$key,$size"]=$(parse_ddsperf "$out" "$size")
  done
  stop_pid "$pong"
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
run_native "native" ""
run_native "native-handoff" "--handoff"
run_facade_pair cyclone cyclone
run_ddsperf "ddsperf" listener
run_ddsperf "ddsperf-waitset" waitset
run_facade_pair fast cyclone
run_facade_pair cyclone fast
for pr in "${PAIRS[@]}"; do run_stream_pair $pr; done
T1=$(date +%s)

# ---- report ---------------------------------------------------------------------------------------
field() { local v=${RES["$1,$2"]:-"n/a n/a 0 0"}; echo "$v" | cut -d' ' -f"$3"; }
pct_over() {  # facade vs baseline median, in %
  awk -v a="$1" -v b="$2" 'BEGIN { if (a == "n/a" || b == "n/a" || b + 0 == 0) print "n/a"; else printf "%+.0f %%\n", (a / b - 1) * 100 }'
}
within() {  # "met" / "NOT met" for facade <= 1.10 * baseline
  awk -v a="$1" -v b="$2" 'BEGIN { if (a == "n/a" || b == "n/a") print "n/a"; else print (a <= 1.10 * b) ? "met" : "NOT met" }'
}

echo
echo "Round trip, us (back-to-back ping-pong, one probe outstanding, reliable; ${N_SMALL} x 1 KiB, ${N_LARGE} x 300 KB)"
printf '%-34s | %9s %9s | %10s %10s | %-16s\n' "row (pinger -> ponger)" "1KiB p50" "1KiB p99" "300KB p50" "300KB p99" "p50 vs native"
printf -- '-%.0s' {1..100}; echo
row() {  # label key baseline-key
  local label=$1 key=$2 base=${3:-} o1="" o2=""
  if [[ -n $base ]]; then
    o1=$(pct_over "$(field "$key" $SMALL 1)" "$(field "$base" $SMALL 1)")
    o2=$(pct_over "$(field "$key" $LARGE 1)" "$(field "$base" $LARGE 1)")
    o1="$o1 / $o2"
  fi
  printf '%-34s | %9s %9s | %10s %10s | %-16s\n' "$label" \
    "$(field "$key" $SMALL 1)" "$(field "$key" $SMALL 2)" "$(field "$key" $LARGE 1)" "$(field "$key" $LARGE 2)" "$o1"
}
row "facade fast -> fast" "fast->fast" native
row "facade fast -> cyclone" "fast->cyclone"
row "facade cyclone -> fast" "cyclone->fast"
row "facade cyclone -> cyclone" "cyclone->cyclone" ddsperf
row "native Fast DDS (listener echo)" native
row "ddsperf (Cyclone, listener)" ddsperf
printf -- '-%.0s' {1..100}; echo
echo "same threading as the facade (the listener only wakes an application thread):"
row "native Fast DDS --handoff" native-handoff
row "ddsperf waitset" ddsperf-waitset
echo "  facade fast->fast vs native --handoff: 1 KiB $(pct_over "$(field fast-\>fast $SMALL 1)" "$(field native-handoff $SMALL 1)"), 300 KB $(pct_over "$(field fast-\>fast $LARGE 1)" "$(field native-handoff $LARGE 1)");" \
     "facade cyclone->cyclone vs ddsperf waitset: 1 KiB $(pct_over "$(field cyclone-\>cyclone $SMALL 1)" "$(field ddsperf-waitset $SMALL 1)"), 300 KB $(pct_over "$(field cyclone-\>cyclone $LARGE 1)" "$(field ddsperf-waitset $LARGE 1)")"
lost_note=""
for k in fast-\>fast fast-\>cyclone cyclone-\>fast cyclone-\>cyclone native native-handoff; do
  for s in $SMALL $LARGE; do
    l=$(field "$k" $s 4)
    [[ $l != 0 ]] && lost_note+=" $k/$s:$l"
  done
done
[[ -n $lost_note ]] && echo "  probes without reply within 1 s:$lost_note"
echo "  ddsperf: its own ping/pong (topic KeyedSeq, keep-last 1), round trip = 2 x its printed latency,"
echo "  median over its 1 s windows (first window dropped); $(field ddsperf $SMALL 3) / $(field ddsperf $LARGE 3) round trips."

echo
echo "Goal: facade median <= native median of its vendor + 10 %"
for spec in "fast->fast native" "cyclone->cyclone ddsperf"; do
  set -- $spec
  echo "  $1 vs $2: 1 KiB $(pct_over "$(field "$1" $SMALL 1)" "$(field "$2" $SMALL 1)") ($(within "$(field "$1" $SMALL 1)" "$(field "$2" $SMALL 1)")), 300 KB $(pct_over "$(field "$1" $LARGE 1)" "$(field "$2" $LARGE 1)") ($(within "$(field "$1" $LARGE 1)" "$(field "$2" $LARGE 1)"))"
done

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
