# Shared by the benchmark drivers (latency_bench.sh, pipeline_bench.sh); sourced, not run.
# Provides: LOGS, PIDS + stop_pid/cleanup (processes this script started, stopped by PID at exit),
# pick_domain (a DDS domain id nobody on this host uses -> DOM), CYCLONE_XML (ddsperf's Cyclone
# configuration = the facade's for the default DdsConfig), parse_probe, parse_ddsperf, note.
# ---- bookkeeping ---------------------------------------------------------------------------------
# KEEP_LOGS (a directory, or empty: a temporary one removed at exit) and BENCH_NAME are the caller's.
if [[ -n $KEEP_LOGS ]]; then
  mkdir -p "$KEEP_LOGS" && LOGS=$(cd "$KEEP_LOGS" && pwd)
else
  LOGS=$(mktemp -d "/tmp/mimic_${BENCH_NAME}.XXXXXX")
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
  echo "$BENCH_NAME: no free DDS domain id in 100..232" >&2
  exit 1
}
CHANNEL="bench$$"

# Cyclone configuration for ddsperf: what cyclone_xml() (libs/core/src/cyclone_backend.cpp)
# generates for the default DdsConfig.
CYCLONE_XML=$LOGS/cyclone_loopback.xml
cat >"$CYCLONE_XML" <<'EOF'
<CycloneDDS><Domain id="any"><General><Interfaces><NetworkInterface name="lo"/></Interfaces><AllowMulticast>false</AllowMulticast><MaxMessageSize>65500B</MaxMessageSize></General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>15</MaxAutoParticipantIndex><Peers><Peer address="127.0.0.1"/></Peers></Discovery><Internal><SocketReceiveBufferSize min="4194304B"/><SocketSendBufferSize min="4194304B"/></Internal></Domain></CycloneDDS>
EOF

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

