#!/usr/bin/env python3
"""Figures and success criteria of one multi-host scenario run (tests/multihost/scenarios.sh).

Reads the run directory: summary.json + monitor.txt (mimic monitor on the robot host), events.txt
("name epoch_ns" lines written by the script), frames_sent, and the `mimic echo` traces
target.txt (robot/joint_target at the robot), status.txt (safety/status at the robot),
command.txt (robot/joint_command at the robot), state_op.txt (robot/joint_state at the operator).
Writes result.json ({"scenario", "figures", "criteria": {text: bool}, "failed", "pass"}), prints
a short table, exits 1 if a criterion failed.
"""
import argparse
import datetime
import json
import os
import re
import sys

P99_MAX_MS = 50.0  # generous: a 2-core VM shared with builds


def read_events(d):
    ev = {}
    p = os.path.join(d, "events.txt")
    if os.path.exists(p):
        for line in open(p):
            k, v = line.split()
            ev.setdefault(k, int(v))
    return ev


def read_echo(d, name):
    """Samples of a `mimic echo` trace: list of dicts (publish ns, code, reason, positions)."""
    p = os.path.join(d, name + ".txt")
    out = []
    if not os.path.exists(p):
        return out
    cur = None
    for line in open(p, errors="replace"):
        if line.startswith("--- "):
            cur = {"pos": {}}
            out.append(cur)
            continue
        if cur is None or ": " not in line:
            continue
        k, v = line.rstrip("\n").split(": ", 1)
        if k == "header.publish_stamp_ns":
            cur["t"] = int(v)
        elif k == "header.source_stamp_ns":
            cur["src"] = int(v)
        elif k == "code":
            cur["code"] = int(v)
        elif k == "reason":
            cur["reason"] = v.strip('"')
        else:
            m = re.match(r"positions\[(\d+)\]$", k)
            if m:
                cur["pos"][int(m.group(1))] = float(v)
    return [s for s in out if "t" in s]


def safety_counters(d):
    """Per-kind intervention counts from monitor.txt (the lines after 'safety:')."""
    c = {}
    p = os.path.join(d, "monitor.txt")
    if not os.path.exists(p):
        return c
    on = False
    for line in open(p):
        if line.startswith("safety:"):
            on = True
            continue
        if on:
            m = re.match(r"^\s+(\w+)\s+(\d+)$", line)
            if not m:
                break
            c[m.group(1)] = int(m.group(2))
    return c


def first_after(samples, t, pred=lambda s: True):
    for s in samples:
        if s["t"] > t and pred(s):
            return s
    return None


def last_before(samples, t):
    r = None
    for s in samples:
        if s["t"] < t:
            r = s
    return r


def sec(a, b):
    return None if a is None or b is None else round((a - b) / 1e9, 3)


def timeline(status, t_from, t_to):
    """Distinct consecutive (code, reason without figures) of the safety status in [t_from, t_to]."""
    seq = []
    for s in status:
        if t_from <= s["t"] <= t_to and "code" in s:
            r = s.get("reason", "")
            for short in ("limited", "rejected", "activation ramp", "starting", "waiting for"):
                if r.startswith(short):
                    r = short
            r = re.sub(r"[0-9.]+ s", "_ s", r)
            item = "%d %s" % (s["code"], r)
            if not seq or seq[-1][1] != item:
                seq.append((round((s["t"] - t_from) / 1e9, 2), item))
    return seq


def max_step(cmds, t_from, t_to):
    """Largest per-joint change between consecutive commands (100 Hz) in [t_from, t_to], rad."""
    best = 0.0
    prev = None
    for s in cmds:
        if not (t_from <= s["t"] <= t_to) or not s["pos"]:
            continue
        if prev is not None:
            for j, q in s["pos"].items():
                if j in prev["pos"]:
                    best = max(best, abs(q - prev["pos"][j]))
        prev = s
    return round(best, 4)


def process_drops(d):
    """'drops reported by the processes' of monitor.txt: {"retargeter.body_pose_gaps": n, ...}."""
    p = os.path.join(d, "monitor.txt")
    if not os.path.exists(p):
        return {}
    txt = open(p).read().split("drops reported by the processes:", 1)
    return {k: int(v) for k, v in re.findall(r"^  (\S+) = (\d+)$", txt[1], re.M)} if len(txt) > 1 else {}


def adapter_hold_after(d, t_kill):
    """Seconds from t_kill to the robot_adapter's 'command source lost ... holding' warning."""
    p = os.path.join(d, "robot_adapter.log")
    if not os.path.exists(p):
        return None
    kill = datetime.datetime.fromtimestamp(t_kill / 1e9)
    for line in open(p, errors="replace"):
        m = re.match(r"\[(\d+):(\d+):(\d+\.\d+)\].*command source lost", line)
        if m:
            t = kill.replace(hour=int(m.group(1)), minute=int(m.group(2)), second=0, microsecond=0) + \
                datetime.timedelta(seconds=float(m.group(3)))
            dt = (t - kill).total_seconds()
            if 0 <= dt < 10:
                return round(dt, 3)
    return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scenario")
    ap.add_argument("dir")
    ap.add_argument("--loss", type=float, default=0.0)
    ap.add_argument("--mode", default="unicast")
    ap.add_argument("--vop", default="fast")
    ap.add_argument("--vrb", default="fast")
    ap.add_argument("--seconds", type=float, default=0)
    ap.add_argument("--quick", default="0")
    a = ap.parse_args()
    d = a.dir
    fig, crit = {}, {}
    fig["setup"] = {"discovery": a.mode, "operator": a.vop, "robot": a.vrb, "loss": a.loss,
                    "motion_s": a.seconds, "quick": a.quick == "1"}
    ev = read_events(d)
    try:
        summ = json.load(open(os.path.join(d, "summary.json")))
    except (OSError, ValueError):
        summ = None
    sent = int(open(os.path.join(d, "frames_sent")).read()) if os.path.exists(os.path.join(d, "frames_sent")) else 0
    fig["body_samples_sent"] = sent
    if "ready" in ev:
        fig["discovery_s"] = sec(ev["ready"], ev["start"])
    crit["discovery across the link within 30 s of start"] = "ready" in ev
    crit["monitor summary written"] = summ is not None
    if summ is None:
        return finish(a.scenario, d, fig, crit)
    st = {s["topic"]: s for s in summ["stages"]}
    tgt = st.get("robot/joint_target", {"samples": 0, "gaps": 0})
    cmd = st.get("robot/joint_command", {"samples": 0})
    bp = st.get("operator/body_pose", {"samples": 0, "gaps": 0})
    js = st.get("robot/joint_state", {"samples": 0})
    fig["body_pose_at_robot"] = bp["samples"]
    fig["joint_targets_at_robot"] = tgt["samples"]
    fig["joint_target_gaps_at_robot"] = tgt["gaps"]
    fig["delivered_fraction"] = round(tgt["samples"] / sent, 4) if sent else 0.0
    # across the link only: joint_target sequence numbers are consecutive at the retargeter
    n = tgt["samples"] + tgt["gaps"]
    fig["link_delivered_fraction"] = round(tgt["samples"] / n, 4) if n else 0.0
    fig["process_drops"] = process_drops(d)
    fig["joint_commands"] = cmd["samples"]
    fig["joint_states"] = js["samples"]
    for k, s in (("command", cmd), ("state", js)):
        if s.get("latency_p50_us") is not None:
            fig["%s_latency_ms" % k] = {"p50": round(s["latency_p50_us"] / 1e3, 2),
                                        "p99": round(s["latency_p99_us"] / 1e3, 2),
                                        "max": round(s["latency_max_us"] / 1e3, 2)}
    nviol = summ["gated_violations"]  # the monitor's gate (docs/latency.md, "Limit violations")
    fig["violations"] = nviol
    sc = safety_counters(d)
    fig["safety_counters"] = sc
    fig["finite_difference_violations"] = {k: summ["violations"][k] for k in
                                           ("command_velocity", "command_acceleration", "state_velocity", "state_acceleration")}
    crit["0 limit violations (%s)" % ", ".join(summ["gate"])] = nviol == 0
    crit["commands reached the robot"] = cmd["samples"] > 0 and tgt["samples"] > 0
    p99 = fig.get("command_latency_ms", {}).get("p99", 1e9)
    crit["MVN sample -> joint command p99 < %g ms" % P99_MAX_MS] = p99 < P99_MAX_MS

    target = read_echo(d, "target")
    status = read_echo(d, "status")
    sc_name = a.scenario
    if sc_name.startswith("loss"):
        lo = 1.0 - 2.0 * a.loss
        crit["delivered fraction >= 1 - 2 x loss (%.2f)" % lo] = fig["delivered_fraction"] >= lo
        fig["expected_fraction"] = round(1 - a.loss, 3)
        crit["no stale hold while streaming (stale_hold <= 1: the end)"] = sc.get("stale_hold", 0) <= 1
    elif sc_name.startswith("linkcut"):
        down, up = ev.get("link_down"), ev.get("link_up")
        last = last_before(target, down) if down else None
        first = first_after(target, up) if up else None
        fig["cut_s"] = sec(up, down)
        fig["body_samples_lost"] = sent - tgt["samples"]
        fig["lost_equivalent_s"] = round((sent - tgt["samples"]) / 120.0, 2)
        hold = first_after(status, last["t"], lambda s: s.get("code") == 3) if last else None
        safe = first_after(status, last["t"], lambda s: s.get("code") == 4) if last else None
        fig["hold_after_last_target_s"] = sec(hold and hold["t"], last and last["t"])
        fig["safe_posture_after_last_target_s"] = sec(safe and safe["t"], last and last["t"])
        fig["recovery_after_link_up_s"] = sec(first and first["t"], up)
        follow = first_after(status, first["t"], lambda s: s.get("code", 9) <= 2) if first else None
        fig["following_after_link_up_s"] = sec(follow and follow["t"], up)
        if down and up:
            fig["status_timeline_from_cut"] = timeline(status, down, (follow or first or {"t": up})["t"] + 1_500_000_000)
            cmds = read_echo(d, "command")
            if first:
                fig["max_command_step_after_recovery_rad"] = max_step(cmds, first["t"], first["t"] + 3_000_000_000)
        crit["targets before the cut and after the restore"] = last is not None and first is not None
        crit["holding within 0.5 s of the last target"] = hold is not None and fig["hold_after_last_target_s"] < 0.5
        crit["safe posture during the cut"] = safe is not None and safe["t"] < up
        crit["targets flow again within 15 s of the restore"] = first is not None and fig["recovery_after_link_up_s"] < 15
        crit["following again after the restore"] = follow is not None
    elif sc_name == "restart":
        cmds = read_echo(d, "command")
        states = read_echo(d, "state_op")
        rs = {}
        for comp, trace, what in (("retargeter", target, "joint_target at the robot"),
                                  ("safety_filter", cmds, "joint_command at the robot"),
                                  ("robot_adapter", states, "joint_state at the operator")):
            k, r = ev.get("kill_" + comp), ev.get("restart_" + comp)
            if k is None or r is None:
                crit["%s killed and restarted" % comp] = False
                continue
            f = first_after(trace, r)
            follow = first_after(status, f["t"] if f else r, lambda s: s.get("code", 9) <= 2)
            e = {"flow": what, "down_s": sec(r, k), "first_after_restart_s": sec(f and f["t"], r),
                 "following_after_restart_s": sec(follow and follow["t"], r)}
            end = (follow or f or {"t": r})["t"]
            e["status_timeline_from_kill"] = timeline(status, k, end + 500_000_000)
            if f:
                e["max_command_step_after_rad"] = max_step(cmds, f["t"], f["t"] + 3_000_000_000)
            if comp == "safety_filter":
                # what the robot did without commands: the adapter's warning (local time of day)
                held = adapter_hold_after(d, k)
                e["robot_adapter_holds_after_s"] = held
                crit["safety_filter down: the robot_adapter holds its position"] = held is not None
            rs[comp] = e
            crit["%s: %s again within 10 s of its restart" % (comp, what)] = f is not None and e["first_after_restart_s"] < 10
            crit["%s: filter following again after the restart" % comp] = follow is not None
            if comp == "retargeter":
                held = any(s.get("code", 0) >= 3 for s in status if k < s["t"] < (f["t"] if f else r))
                crit["retargeter down: the filter holds"] = held
            if comp == "robot_adapter":
                stale = any("joint_state stale" in s.get("reason", "") for s in status if k < s["t"] < (f["t"] if f else r + 10**10))
                crit["robot_adapter down: the filter reports joint_state stale"] = stale
        fig["restarts"] = rs
    else:  # discovery and vendor scenarios: the whole stream arrives
        crit["delivered fraction >= 0.98"] = fig["delivered_fraction"] >= 0.98
        crit["no stale hold while streaming (stale_hold <= 1: the end)"] = sc.get("stale_hold", 0) <= 1
    if os.path.exists(os.path.join(d, "wall_s")):
        fig["wall_s"] = int(open(os.path.join(d, "wall_s")).read())
    return finish(a.scenario, d, fig, crit)


def finish(name, d, fig, crit):
    failed = [k for k, ok in crit.items() if not ok]
    res = {"scenario": name, "figures": fig, "criteria": crit, "failed": failed, "pass": not failed}
    json.dump(res, open(os.path.join(d, "result.json"), "w"), indent=1)
    keys = ["discovery_s", "body_samples_sent", "joint_targets_at_robot", "delivered_fraction", "joint_commands",
            "command_latency_ms", "violations"]
    for k in keys:
        if k in fig:
            print("  %-28s %s" % (k, fig[k]))
    for k in fig:
        if k not in keys and k not in ("setup", "safety_counters"):
            if k == "restarts":
                for c, e in fig[k].items():
                    print("  restart %-20s %s" % (c, {x: y for x, y in e.items() if x != "status_timeline_from_kill"}))
                    print("    status: %s" % " -> ".join("%s@%.2f" % (i, t) for t, i in e["status_timeline_from_kill"]))
            elif k == "status_timeline_from_cut":
                print("  status from the cut: %s" % " -> ".join("%s@%.2f" % (i, t) for t, i in fig[k]))
            else:
                print("  %-28s %s" % (k, fig[k]))
    print("  safety counters: %s" % fig.get("safety_counters"))
    for k, ok in crit.items():
        print("  [%s] %s" % ("ok" if ok else "FAIL", k))
    print("  => %s %s" % (name, "PASS" if not failed else "FAIL"))
    return 0 if not failed else 1


if __name__ == "__main__":
    sys.exit(main())
