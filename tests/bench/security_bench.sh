#!/usr/bin/env bash
# security_bench.sh: what DDS-Security costs, measured in one run: round trips of `mimic ping` /
# `mimic pong` (1 KiB and 300 KB, back to back) over every vendor pair, plain vs secure, and the
# one-way delivery of a stream (1 KiB at 1 kHz, 300 KB at 30 Hz, reliable) plain vs secure, with
# the receiver's CPU time. The secure runs use a deployment made by `mimic security init` for this
# run (governance: discovery, liveliness and every topic's submessages encrypted, AES-GCM).
# docs/dds.md ("DDS-Security: cost") records a run.
#
#   tests/bench/security_bench.sh <build-dir> [--quick] [--keep-logs DIR]
#
#   <build-dir>   a build with tools/mimic/mimic and tests/bench/facade_stream
#   --quick       far fewer samples (a smoke run)
#   --keep-logs   keep every process's output in DIR (default: a temp dir, removed at exit)
#
# Goal (issue 16): secure p50 <= 1.5 x plain. A benchmark, not a test: the exit status only says
# whether every measurement produced figures.
set -u -o pipefail

usage() { sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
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
BENCH_NAME=security_bench
# shellcheck source=tests/bench/lib.sh
source "$(dirname "$0")/lib.sh"
MIMIC=$BUILD/tools/mimic/mimic
STREAM=$BUILD/tests/bench/facade_stream
for exe in "$MIMIC" "$STREAM"; do
  [[ -x $exe ]] || { echo "security_bench: missing $exe" >&2; exit 2; }
done

if [[ $QUICK == 1 ]]; then N_SMALL=200 N_LARGE=20 STREAM_S=2; else N_SMALL=3000 N_LARGE=300 STREAM_S=10; fi
SEC=$LOGS/security
"$MIMIC" security init "$SEC" --domains 0-230 --no-identities >/dev/null || exit 1
for v in fast cyclone; do
  for n in ping pong send recv; do
    "$MIMIC" security issue "$SEC" "${n}_$v" --role probe --vendor "$v" >/dev/null || exit 1
  done
done

declare -A RES
sec_args() {  # vendor name mode -> --set args of a mimic node
  [[ $3 == secure ]] || return 0
  printf '%s\n' --set dds.security.enabled=true --set dds.security.directory="$SEC" \
    --set dds.security.identity="$2_$1"
}

# ---- round trips ----------------------------------------------------------------------------------
run_pair() {  # pong-vendor ping-vendor mode
  local gv=$1 pv=$2 mode=$3 key="$1->$2,$3" pong size n out
  pick_domain; while ((DOM > 230)); do pick_domain; done  # the governance's range (Cyclone)
  mapfile -t gs < <(sec_args "$gv" pong "$mode")
  mapfile -t ps < <(sec_args "$pv" ping "$mode")
  "$MIMIC" pong --set dds.vendor="$gv" --set dds.domain_id="$DOM" --set channel="$CHANNEL" \
    "${gs[@]}" --log-level warn >"$LOGS/pong_$gv$pv$mode.log" 2>&1 &
  pong=$!
  PIDS+=("$pong")
  for size in 1024 307200; do
    n=$N_SMALL; [[ $size == 307200 ]] && n=$N_LARGE
    out=$LOGS/ping_${gv}_${pv}_${mode}_$size.log
    timeout 300 "$MIMIC" ping --set dds.vendor="$pv" --set dds.domain_id="$DOM" --set channel="$CHANNEL" \
      "${ps[@]}" --set count="$n" --set warmup=$((n / 10)) --set payload_bytes="$size" \
      --set discovery_timeout_s=30 --log-level warn >"$out" 2>&1 || { note "ping $key $size failed ($out)"; FAILED=1; }
    RES["$key,$size"]=$(parse_probe "$out")
  done
  stop_pid "$pong"
}

# ---- one-way streams --------------------------------------------------------------------------------
run_stream() {  # vendor mode size rate
  local v=$1 mode=$2 size=$3 rate=$4 key="$1,$2,$3" recv out count sa=() ra=() cpu=0
  count=$(awk -v r="$rate" -v s="$STREAM_S" 'BEGIN { print int(r * s) }')
  pick_domain; while ((DOM > 230)); do pick_domain; done
  if [[ $mode == secure ]]; then
    sa=(--security "$SEC" --identity "send_$v") ra=(--security "$SEC" --identity "recv_$v")
  fi
  out=$LOGS/stream_${v}_${mode}_$size.log
  # the receiver's CPU time: bash's `times` after it (children's user and system time)
  bash -c '"$@"; times' _ "$STREAM" recv --vendor "$v" --domain "$DOM" --channel "$CHANNEL" \
    --count "$count" --idle-timeout 5 --discovery-timeout 30 "${ra[@]}" >"$out" 2>&1 &
  recv=$!
  PIDS+=("$recv")
  timeout 300 "$STREAM" send --vendor "$v" --domain "$DOM" --channel "$CHANNEL" --count "$count" \
    --rate "$rate" --size "$size" --discovery-timeout 30 "${sa[@]}" >"$out.send" 2>&1 ||
    { note "stream $key failed ($out.send)"; FAILED=1; }
  wait "$recv" 2>/dev/null
  cpu=$(tail -1 "$out" | awk '{ t = 0; for (i = 1; i <= 2; i++) { split($i, a, /[ms]/); t += a[1] * 60 + a[2] } print int(t * 1000) }')
  PIDS=("${PIDS[@]/$recv/}")
  RES["stream,$key"]=$(awk -v cpu="$cpu" '/stream recv:/ {
      for (i = 1; i <= NF; i++) {
        if ($i == "p50") p50 = $(i + 1); if ($i == "p99") p99 = $(i + 1)
        if ($i ~ /^\(/) { pct = $i; gsub(/[()]/, "", pct) }
      } }
    END { if (p50 == "") print "n/a n/a n/a", cpu; else print p50, p99, pct, cpu }' "$out")
}

note "security_bench: logs in $LOGS"
for pair in "fast fast" "cyclone cyclone" "fast cyclone" "cyclone fast"; do
  read -r gv pv <<<"$pair"
  for mode in plain secure; do
    note "round trips pong $gv <- ping $pv, $mode"
    run_pair "$gv" "$pv" "$mode"
  done
done
for v in fast cyclone; do
  for mode in plain secure; do
    note "stream $v $mode"
    run_stream "$v" "$mode" 1024 1000
    run_stream "$v" "$mode" 307200 30
  done
done

# ---- report -------------------------------------------------------------------------------------------
echo
echo "=== DDS-Security cost: $(nproc) cores, $(uname -r), commit $(git -C "$(dirname "$0")" rev-parse --short HEAD 2>/dev/null)"
echo "round trip (mimic ping -> pong, back to back), us: p50 / p99 (received)"
printf '%-18s %-26s %-26s %-8s %-26s %-26s %-8s\n' pair "1 KiB plain" "1 KiB secure" ratio "300 KB plain" "300 KB secure" ratio
worst=0
for pair in "fast->fast" "cyclone->cyclone" "fast->cyclone" "cyclone->fast"; do
  line=$(printf '%-18s' "$pair")
  for size in 1024 307200; do
    read -r p50a p99a ra _ <<<"${RES["$pair,plain,$size"]:-n/a n/a 0 0}"
    read -r p50b p99b rb _ <<<"${RES["$pair,secure,$size"]:-n/a n/a 0 0}"
    ratio=$(awk -v a="$p50a" -v b="$p50b" 'BEGIN { if (a + 0 > 0 && b + 0 > 0) printf "%.2fx", b / a; else print "n/a" }')
    line+=$(printf ' %-26s %-26s %-8s' "$p50a / $p99a ($ra)" "$p50b / $p99b ($rb)" "$ratio")
    [[ $size == 1024 ]] && worst=$(awk -v w="$worst" -v r="${ratio%x}" 'BEGIN { print (r + 0 > w + 0) ? r : w }')
  done
  echo "$line"
done
echo
echo "one-way stream (facade_stream, reliable): p50 / p99 us, received %, receiver CPU ms"
printf '%-10s %-34s %-34s %-34s %-34s\n' vendor "1 KiB @ 1 kHz plain" "1 KiB @ 1 kHz secure" "300 KB @ 30 Hz plain" "300 KB @ 30 Hz secure"
for v in fast cyclone; do
  line=$(printf '%-10s' "$v")
  for size in 1024 307200; do
    for mode in plain secure; do
      read -r a b c d <<<"${RES["stream,$v,$mode,$size"]:-n/a n/a n/a 0}"
      line+=$(printf ' %-34s' "$a / $b, $c %, ${d} ms")
    done
  done
  echo "$line"
done
echo
echo "goal secure p50 <= 1.5 x plain (1 KiB round trip): worst ${worst}x -> $(awk -v w="$worst" 'BEGIN { print (w + 0 <= 1.5) ? "met" : "NOT met" }')"
exit "$FAILED"
