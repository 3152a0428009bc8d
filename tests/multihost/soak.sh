#!/usr/bin/env bash
# Soak of the two-host control pipeline (docs/deployment.md, "Soak"): the pipeline of
# tests/multihost/scenarios.sh (operator mimic_pl_op 10.78.0.1, robot mimic_pl_rb 10.78.0.2,
# unicast peers) runs for N minutes with mimic_replay looping CMU 01_01 (loop=true: the sample
# counters keep counting, so the monitor sees every gap across loops).
#
#   tests/multihost/soak.sh [--minutes N (30)] [--interval S (10)] [--warmup S (60)]
#       [--vendor-operator fast|cyclone] [--vendor-robot fast|cyclone] [--build DIR] [--out DIR]
#
# Every S seconds: VmRSS, open fds and threads of every process -> OUT/soak.csv. At the end the
# monitor's per-stage samples/gaps, violations and safety counters -> OUT/soak_summary.json, and
# PASS/FAIL against these criteria (exit 1 on FAIL):
#   - each pipeline process (replay, mvn_gateway, retargeter, safety_filter, robot_adapter):
#     RSS growth from the end of the warm-up to the end < 2048 KB and slope < 32 KB/min
#     (least squares over the samples after the warm-up), open fds unchanged (+-2);
#   - drops: sequence gaps on every stage <= 1 per 10000 samples (the link has no loss);
#   - 0 limit violations.
# mimic monitor keeps every latency sample and the plot traces of the run (by design, for its
# percentiles and plot), so its RSS grows with the run: reported, not judged.
# Needs root; removes its namespaces and processes also on failure. Uses little CPU (~20 % of one core).
set -euo pipefail
cd "$(dirname "$0")/../.."
HERE=tests/multihost
MINUTES=30 INTERVAL=10 WARMUP=60 VOP=fast VRB=fast OUT=out/multihost/soak
while [ $# -gt 0 ]; do
  case "$1" in
    --minutes) MINUTES="$2"; shift 2 ;;
    --interval) INTERVAL="$2"; shift 2 ;;
    --warmup) WARMUP="$2"; shift 2 ;;
    --vendor-operator) VOP="$2"; shift 2 ;;
    --vendor-robot) VRB="$2"; shift 2 ;;
    --build) BUILD="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    -h|--help) awk 'NR > 1 && /^#/ {print; next} NR > 1 {exit}' "$0"; exit 0 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
# shellcheck source=tests/multihost/lib.sh
. "$HERE/lib.sh"
mh_require_root
rm -rf "$OUT"; mkdir -p "$OUT"
MH_OUT="$(cd "$OUT" && pwd)"
trap mh_cleanup EXIT
trap 'exit 130' INT TERM
TOTAL=$((MINUTES * 60))
mh_net_up
OPD=$(mh_dds "$VOP" "$MH_OP_IP" unicast)
RBD=$(mh_dds "$VRB" "$MH_RB_IP" unicast)
mh_log "soak: $MINUTES min, operator $VOP, robot $VRB, sampling every $INTERVAL s, warm-up $WARMUP s -> $MH_OUT"
mh_pipeline 0 $((TOTAL + 60))
sleep 4
mh_enable
# shellcheck disable=SC2086
mh_start replay "$MH_OP" "$BUILD/tools/replay/mimic_replay" $OPD --set destination_port=9763 --set loop=true
PROCS=(replay mvn_gateway retargeter safety_filter robot_adapter monitor)
# the processes' own counters (drops, gaps) over time, from their mimic/health messages
mh_echo health "$MH_RB" "$RBD" mimic/health mimic::msg::Health
TCK=$(getconf CLK_TCK)
echo "t_s,process,pid,rss_kb,fds,threads,cpu_s" >"$MH_OUT/soak.csv"
t0=$(date +%s)
while :; do
  t=$(($(date +%s) - t0))
  for p in "${PROCS[@]}"; do
    pid=${MH_PID[$p]}
    if [ -r "/proc/$pid/status" ]; then
      rss=$(awk '/^VmRSS:/{print $2}' "/proc/$pid/status")
      thr=$(awk '/^Threads:/{print $2}' "/proc/$pid/status")
      fds=$(find "/proc/$pid/fd" -mindepth 1 -maxdepth 1 2>/dev/null | wc -l)
      cpu=$(awk -v t="$TCK" '{sub(/.*\) /, ""); printf "%.2f", ($12 + $13) / t}' "/proc/$pid/stat")
      echo "$t,$p,$pid,$rss,$fds,$thr,$cpu" >>"$MH_OUT/soak.csv"
    else
      echo "$t,$p,$pid,,,," >>"$MH_OUT/soak.csv"
    fi
  done
  [ "$t" -ge "$TOTAL" ] && break
  sleep "$INTERVAL"
done
alive=()
for p in "${PROCS[@]}"; do mh_alive "$p" && alive+=("$p"); done
# stop the source first, then let the monitor see the stream end and write its summary
kill -INT "${MH_PID[replay]}" 2>/dev/null || true
sleep 1
kill -INT "${MH_PID[monitor]}" 2>/dev/null || true
mh_wait monitor 30
mh_stop_all
mh_net_down
python3 - "$MH_OUT" "$WARMUP" "$MINUTES" "${alive[*]}" <<'PY'
import csv, json, os, re, sys
d, warm, minutes, alive = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4].split()
rows = list(csv.DictReader(open(os.path.join(d, "soak.csv"))))
procs = ["replay", "mvn_gateway", "retargeter", "safety_filter", "robot_adapter", "monitor"]
res = {"minutes": minutes, "warmup_s": warm, "processes": {}, "criteria": {}}
crit = res["criteria"]
for p in procs:
    pts = [(float(r["t_s"]), float(r["rss_kb"]), int(r["fds"]), int(r["threads"]), float(r["cpu_s"])) for r in rows
           if r["process"] == p and r["rss_kb"]]
    after = [x for x in pts if x[0] >= warm] or pts[-1:]
    crit["%s ran to the end" % p] = p in alive
    if not after:
        continue
    n = len(after)
    mt = sum(x[0] for x in after) / n
    mr = sum(x[1] for x in after) / n
    var = sum((x[0] - mt) ** 2 for x in after)
    slope = (sum((x[0] - mt) * (x[1] - mr) for x in after) / var * 60.0) if var > 0 else 0.0
    e = {"rss_kb_first": pts[0][1], "rss_kb_start": after[0][1], "rss_kb_end": after[-1][1],
         "rss_kb_max": max(x[1] for x in after), "growth_kb": after[-1][1] - after[0][1],
         "slope_kb_per_min": round(slope, 2), "fds_start": after[0][2], "fds_end": after[-1][2],
         "threads_start": after[0][3], "threads_end": after[-1][3], "samples": n,
         "cpu_percent": round(100.0 * (pts[-1][4] - pts[0][4]) / max(1.0, pts[-1][0] - pts[0][0]), 1)}
    res["processes"][p] = e
    if p != "monitor":
        crit["%s: RSS growth < 2048 KB after the warm-up" % p] = e["growth_kb"] < 2048
        crit["%s: RSS slope < 32 KB/min" % p] = e["slope_kb_per_min"] < 32
        crit["%s: open fds unchanged (+-2)" % p] = abs(e["fds_end"] - e["fds_start"]) <= 2
try:
    s = json.load(open(os.path.join(d, "summary.json")))
except (OSError, ValueError):
    s = None
crit["monitor summary written"] = s is not None
if s:
    res["stages"] = {x["topic"]: {"samples": x["samples"], "gaps": x["gaps"],
                                  "p50_ms": x["latency_p50_us"] and round(x["latency_p50_us"] / 1e3, 2),
                                  "p99_ms": x["latency_p99_us"] and round(x["latency_p99_us"] / 1e3, 2)}
                     for x in s["stages"]}
    v = s["violations"]
    res["violations"] = s["gated_violations"]
    for t, x in res["stages"].items():
        crit["%s: gaps <= 1 per 10000 samples" % t] = x["samples"] > 0 and x["gaps"] * 10000 <= x["samples"]
    crit["0 limit violations"] = res["violations"] == 0
    txt = open(os.path.join(d, "monitor.txt")).read()
    res["safety_counters"] = {m.group(1): int(m.group(2))
                              for m in re.finditer(r"^  (\w+)\s+(\d+)$", txt.split("safety:", 1)[-1].split("drops", 1)[0], re.M)}
    res["drops_reported_by_processes"] = dict(re.findall(r"^  (\S+) = (\d+)$", txt, re.M))
# the processes' own drop counters (*_gaps) over time, from the mimic/health trace
health = {}
cur = None
for line in open(os.path.join(d, "health.txt"), errors="replace"):
    if line.startswith("--- "):
        cur = {"c": {}}
        continue
    if cur is None or ": " not in line:
        continue
    k, v = line.rstrip("\n").split(": ", 1)
    if k == "header.publish_stamp_ns":
        cur["t"] = int(v) / 1e9
    elif k == "instance":
        cur["i"] = v.strip('"')
        health.setdefault(cur["i"], []).append(cur)
    m = re.match(r"counters\[(\d+)\]\.(name|value)$", k)
    if m:
        cur["c"].setdefault(int(m.group(1)), {})[m.group(2)] = v.strip('"')
drops = {}
for inst, hs in health.items():
    hs = [h for h in hs if "t" in h]
    if not hs:
        continue
    t0 = hs[0]["t"]
    for h in hs:
        for c in h["c"].values():
            if "name" in c and "value" in c and (c["name"].endswith("_gaps") or "drop" in c["name"]):
                drops.setdefault("%s.%s" % (inst, c["name"]), []).append((h["t"] - t0, int(c["value"])))
res["process_drops"] = {}
for k, series in drops.items():
    series.sort()
    per_min = {}
    for t, v in series:
        per_min[int(t // 60)] = v
    mins = sorted(per_min)
    inc = [per_min[m] - per_min[mins[i - 1]] for i, m in enumerate(mins) if i > 0]
    res["process_drops"][k] = {"end": series[-1][1], "per_minute": inc}
body = res.get("stages", {}).get("operator/body_pose", {}).get("samples", 0)
skipped = sum(x["end"] for x in res["process_drops"].values())
res["process_drops_total"] = skipped
res["process_drops_fraction"] = round(skipped / body, 5) if body else None
crit["samples skipped inside the processes (their *_gaps counters) <= 1 % of the body samples"] = \
    body > 0 and skipped * 100 <= body
res["failed"] = [k for k, ok in crit.items() if not ok]
res["pass"] = not res["failed"]
json.dump(res, open(os.path.join(d, "soak_summary.json"), "w"), indent=1)
print("== soak %.0f min: RSS (KB) after %.0f s warm-up -> end, slope, fds" % (minutes, warm))
for p, e in res["processes"].items():
    print("  %-14s %7d -> %7d  (%+6d)  %7.1f KB/min  fds %d -> %d  threads %d -> %d  cpu %.1f %%" % (
        p, e["rss_kb_start"], e["rss_kb_end"], e["growth_kb"], e["slope_kb_per_min"], e["fds_start"], e["fds_end"],
        e["threads_start"], e["threads_end"], e["cpu_percent"]))
for t, x in res.get("stages", {}).items():
    print("  %-22s samples %8d gaps %4d  latency p50 %s ms p99 %s ms" % (t, x["samples"], x["gaps"], x["p50_ms"], x["p99_ms"]))
print("  violations %s, safety counters %s, drops reported %s" % (res.get("violations"), res.get("safety_counters"),
                                                                res.get("drops_reported_by_processes")))
for k, x in res["process_drops"].items():
    if x["end"]:
        print("  %-34s %6d  per minute: %s" % (k, x["end"], x["per_minute"]))
print("  skipped inside the processes: %d of %d body samples (%s)" % (skipped, body, res["process_drops_fraction"]))
for k, ok in crit.items():
    if not ok:
        print("  [FAIL] %s" % k)
print("  => soak %s (%s/soak_summary.json, soak.csv)" % ("PASS" if res["pass"] else "FAIL", d))
sys.exit(0 if res["pass"] else 1)
PY
