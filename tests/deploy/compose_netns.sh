#!/usr/bin/env bash
# The containerised deployment test (issue 7): the unchanged docker/Dockerfile and
# deploy/docker-compose.yml, built and brought up for real on this machine.
#
#   "operator host" = network namespace mimic_dp_op (10.81.0.1): compose profiles operator + replay
#                     (mimic_replay -> mvn_gateway -> retargeter, viewer headless)
#   "robot host"    = network namespace mimic_dp_rb (10.81.0.2): compose profiles robot + monitor
#                     (safety_filter -> robot_adapter MuJoCo NAO with head camera -> video_splitter,
#                     pong, mimic monitor)
#   joined by a veth link; DDS per the site env files (unicast peers by default).
#
# The engine is podman (Debian 12's 4.3, runc) driven by docker-compose 1.29 through podman's
# Docker-compatible API: one `podman system service` per namespace, so a container with host
# networking lives in that namespace. Image storage is the test's own (tests/deploy/storage.conf,
# /var/tmp/mimic-deploy); the debian:bookworm base is made with debootstrap and imported once.
#
#   tests/deploy/compose_netns.sh [--seconds S] [--dds-operator P] [--dds-robot P] [--no-build]
#                                 [--full] [--jobs N] [--from-build DIR] [--out DIR] [--purge]
#     --dds-operator / --dds-robot   a deploy/dds profile per side (default fast-unicast both;
#                                    e.g. --dds-robot cyclone-unicast for mixed vendors)
#     --no-build                     reuse the images already in the test's storage
#     --full                         also build the full image (every executable) and report its size
#     --from-build DIR               take the executables from this CMake build tree (e.g. build/release,
#                                    already built): `cmake --install` + docker/stage-tree.sh on the host,
#                                    given to the Dockerfile as its build stage (--build-context build=);
#                                    the runtime targets are the same, the in-image compile is skipped
#     --purge                        remove the test's image storage and base rootfs, then exit
#
# Success: both compose projects come up; the robot (in its namespace) receives joint commands
# made from the replayed motion in the other namespace and its joints move; 0 limit violations;
# the operator's viewer presents frames of the robot's camera; an e-stop engaged before `kill -9` of
# the safety filter and the robot adapter holds after the restart policy brought them back, and the
# robot moves again only after a reset and an enable; everything it started is gone afterwards
# (containers, volumes, podman services, namespaces, veth). Needs root. Writes a summary to
# out/deploy/result.json with build time and image sizes.
set -euo pipefail
cd "$(dirname "$0")/../.."
ROOT=$(pwd)
# shellcheck source=../../scripts/netns.sh
source scripts/netns.sh
SECONDS_OF_MOTION=20 DDS_OP=fast-unicast DDS_RB=fast-unicast BUILD=1 JOBS=0 FROM_BUILD= OUT=out/deploy PURGE=0 FULL=0
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) SECONDS_OF_MOTION="$2"; shift 2 ;;
    --dds-operator) DDS_OP="$2"; shift 2 ;;
    --dds-robot) DDS_RB="$2"; shift 2 ;;
    --no-build) BUILD=0; shift ;;
    --full) FULL=1; shift ;;
    --jobs) JOBS="$2"; shift 2 ;;
    --from-build) FROM_BUILD="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    --purge) PURGE=1; shift ;;
    -h|--help) sed -n 2,33p "$0"; exit 0 ;;
    *) echo "unknown option $1 (--help)" >&2; exit 2 ;;
  esac
done
[ "$(id -u)" -eq 0 ] || { echo "compose_netns.sh: needs root (ip netns, podman)" >&2; exit 2; }
for tool in podman docker-compose debootstrap ip runc; do
  command -v "$tool" >/dev/null || { echo "compose_netns.sh: $tool missing (scripts/deps.sh installs it)" >&2; exit 2; }
done
for p in "$DDS_OP" "$DDS_RB"; do
  [ -f "deploy/dds/$p.yaml" ] || { echo "compose_netns.sh: no DDS profile deploy/dds/$p.yaml" >&2; exit 2; }
done

# root-owned state, never a shared /tmp or /var/tmp path (docs/security.md, "Files")
WORK=/var/lib/mimic-deploy RUN=/run/mimic-deploy
export CONTAINERS_CONF="$ROOT/tests/deploy/containers.conf" CONTAINERS_STORAGE_CONF="$ROOT/tests/deploy/storage.conf"
# the images the shipped example env files name (MIMIC_IMAGE)
OP_IMAGE=$(sed -n 's/^MIMIC_IMAGE=//p' deploy/operator.env.example) RB_IMAGE=$(sed -n 's/^MIMIC_IMAGE=//p' deploy/robot.env.example)
FULL_IMAGE=localhost/mimic:latest BASE=docker.io/library/debian:bookworm
if [ "$PURGE" = 1 ]; then
  podman system reset --force >/dev/null 2>&1 || true
  rm -rf "$WORK" "$RUN"
  echo "compose_netns.sh: removed $WORK and $RUN"
  exit 0
fi
mkdir -p "$WORK" "$RUN" "$OUT"
OUT="$(cd "$OUT" && pwd)"
rm -rf "$OUT"/op "$OUT"/rb && mkdir -p "$OUT"/op "$OUT"/rb  # owned by the image's user below
log() { printf '[deploy %5.1fs] %s\n' "$(awk -v a="$(date +%s.%N)" -v b="$T0" 'BEGIN{print a-b}')" "$*"; }
T0=$(date +%s.%N)

OP=mimic_dp_op RB=mimic_dp_rb
pids=()
compose() {  # side, compose args...
  local side=$1; shift
  DOCKER_HOST="unix://$RUN/$side.sock" docker-compose -p "mimic-$side" -f "$ROOT/deploy/docker-compose.yml" \
    --env-file "$WORK/$side.env" "$@"
}
cleanup() {
  set +e
  for side in op rb; do
    [ -S "$RUN/$side.sock" ] && compose "$side" --profile operator --profile replay --profile robot --profile monitor \
      down --volumes --timeout 5 >/dev/null 2>&1
  done
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
  # containers the API services could not stop (there should be none)
  left=$(podman ps -a -q --filter label=com.docker.compose.project=mimic-op --filter label=com.docker.compose.project=mimic-rb)
  [ -n "$left" ] && podman rm -f $left >/dev/null 2>&1
  netns_pair_down "$OP" "$RB"
  rm -f "$RUN"/op.sock "$RUN"/rb.sock
}
trap cleanup EXIT
cleanup

# ---- the base image: debian:bookworm from debootstrap (no registry is reachable) ----------
if ! podman image exists "$BASE"; then
  mirror=$(sed -n 's/^URIs: *//p; s/^deb \(http[^ ]*\) bookworm .*/\1/p' /etc/apt/sources.list /etc/apt/sources.list.d/* 2>/dev/null \
           | grep -v security | head -1)
  mirror=${mirror:-http://deb.debian.org/debian}
  log "debootstrap --variant=minbase bookworm from $mirror"
  t=$(date +%s)
  rm -rf "$WORK/rootfs"
  debootstrap --variant=minbase bookworm "$WORK/rootfs" "$mirror" >"$WORK/debootstrap.log" 2>&1 \
    || { tail -20 "$WORK/debootstrap.log"; exit 1; }
  rm -rf "$WORK"/rootfs/var/lib/apt/lists/* "$WORK"/rootfs/var/cache/apt/*
  tar -C "$WORK/rootfs" -c . | podman import -q - "$BASE" >/dev/null
  rm -rf "$WORK/rootfs"
  BASE_SECONDS=$(( $(date +%s) - t ))
  log "base image made in ${BASE_SECONDS} s"
else
  BASE_SECONDS=0
  log "base image $BASE present"
fi

# ---- the images, from the unchanged Dockerfile: one build stage, a runtime target per side ----
BUILD_SECONDS=0 STAGE_SECONDS=0
build_context=()
if [ -n "$FROM_BUILD" ] && { [ "$BUILD" = 1 ] || ! podman image exists "$OP_IMAGE" || ! podman image exists "$RB_IMAGE"; }; then
  [ -x "$FROM_BUILD/tools/mimic/mimic" ] || { echo "compose_netns.sh: $FROM_BUILD has no built mimic (scripts/build.sh release)" >&2; exit 2; }
  t=$(date +%s)
  rm -rf "$WORK/prebuilt"
  cmake --install "$FROM_BUILD" --prefix "$WORK/prebuilt/opt/mimic" --strip >"$OUT/install.log" 2>&1 \
    || { tail -20 "$OUT/install.log"; exit 1; }
  docker/stage-tree.sh "$ROOT" "$WORK/prebuilt/opt/mimic" "$WORK/prebuilt" 2>&1 | sed 's/^/  /'
  build_context=(--build-context "build=$WORK/prebuilt")
  STAGE_SECONDS=$(( $(date +%s) - t ))
  log "staged $FROM_BUILD's install tree in ${STAGE_SECONDS} s (the images' build stage)"
fi
targets=("operator $OP_IMAGE" "robot $RB_IMAGE")
[ "$FULL" = 1 ] && targets+=("full $FULL_IMAGE")
for tt in "${targets[@]}"; do
  read -r target image <<<"$tt"
  if [ "$BUILD" = 1 ] || ! podman image exists "$image"; then
    log "podman build --target $target -t $image (log: $OUT/build-$target.log)"
    t=$(date +%s)
    podman build --network host --build-arg JOBS="$JOBS" "${build_context[@]}" --target "$target" -f docker/Dockerfile -t "$image" . \
      >"$OUT/build-$target.log" 2>&1 || { tail -30 "$OUT/build-$target.log"; exit 1; }
    BUILD_SECONDS=$(( BUILD_SECONDS + $(date +%s) - t ))
    log "$target image built in $(( $(date +%s) - t )) s"
  fi
done
image_mb() { podman image inspect --format '{{.Size}}' "$1" | awk '{printf "%.0f", $1 / 1e6}'; }
OP_MB=$(image_mb "$OP_IMAGE") RB_MB=$(image_mb "$RB_IMAGE") BASE_MB=$(image_mb "$BASE") FULL_MB=0
[ "$FULL" = 1 ] && FULL_MB=$(image_mb "$FULL_IMAGE")
log "images: $OP_IMAGE ${OP_MB} MB, $RB_IMAGE ${RB_MB} MB$([ "$FULL" = 1 ] && echo ", $FULL_IMAGE ${FULL_MB} MB") (base $BASE: ${BASE_MB} MB)"

# the containers run as the image's user: their output directories and their copy of the security
# deployment belong to it (no world-writable directory)
IMAGE_UID=$(podman run --rm --network none --entrypoint id "$RB_IMAGE" -u)
IMAGE_GID=$(podman run --rm --network none --entrypoint id "$RB_IMAGE" -g)
chown "$IMAGE_UID:$IMAGE_GID" "$OUT"/op "$OUT"/rb

# ---- DDS-Security: one deployment, each machine gets public/ and its own processes' identities
# (docs/security.md, "A two-machine site"); made with the image's own `mimic security`
vendor_of() { case "$1" in cyclone-*) echo cyclone ;; *) echo fast ;; esac; }
SECURITY=on
[[ "$DDS_OP$DDS_RB" == *discovery-server* ]] && SECURITY=off  # not a member of a secure domain
rm -rf "$WORK/site" "$WORK/op-security" "$WORK/rb-security"
mkdir -p "$WORK/site" "$WORK/op-security" "$WORK/rb-security"
if [ "$SECURITY" = on ]; then
  mimic_tool() { podman run --rm --network none --user 0 -e MIMIC_DDS_ARGS=0 -v "$WORK/site:/site" "$RB_IMAGE" mimic "$@"; }
  mimic_tool security init /site/d --domains 81 --vendor "$(vendor_of "$DDS_OP")" --days 2 >/dev/null
  for id in safety_filter:safety robot_adapter:robot video_splitter:operator pong:probe safety_estop:estop monitor:observer; do
    mimic_tool security issue /site/d "${id%%:*}" --role "${id##*:}" --vendor "$(vendor_of "$DDS_RB")" --days 2 >/dev/null
  done
  for side in op rb; do
    ids="mvn_gateway retargeter viewer mimic_replay"
    [ "$side" = rb ] && ids="safety_filter robot_adapter video_splitter pong safety_estop monitor"
    cp -a "$WORK/site/d/public" "$WORK/$side-security/"
    mkdir -p "$WORK/$side-security/identities"
    for id in $ids; do cp -a "$WORK/site/d/identities/$id" "$WORK/$side-security/identities/"; done
    chown -R "$IMAGE_UID:$IMAGE_GID" "$WORK/$side-security"
  done
  log "DDS-Security deployment: CAs in $WORK/site/d/ca (not mounted), each side's identities in $WORK/{op,rb}-security"
fi
# ---- two hosts -----------------------------------------------------------------------------
# multicast DDS profiles need a route on the link
netns_pair_up "$OP" "$RB" mdp_op mdp_rb 10.81.0.1 10.81.0.2 multicast

for side in op rb; do
  ns=$OP; [ "$side" = rb ] && ns=$RB
  # nsenter switches only the network namespace (`ip netns exec` also remounts /sys, hiding the
  # cgroup mounts runc needs)
  nsenter --net="/run/netns/$ns" podman system service --time=0 "unix://$RUN/$side.sock" >"$OUT/podman-$side.log" 2>&1 &
  pids+=($!)
done
for side in op rb; do
  for _ in $(seq 100); do [ -S "$RUN/$side.sock" ] && break; sleep 0.1; done
  [ -S "$RUN/$side.sock" ] || { echo "podman service ($side) did not start"; cat "$OUT/podman-$side.log"; exit 1; }
done

# ---- site env files: the shipped examples with this test's addresses -------------------------
# CMU 01_01 has 2752 frames at 120 Hz (22.9 s): longer runs loop the take
frames=$((SECONDS_OF_MOTION * 120 - 1)) loop=false
if [ "$frames" -gt 2751 ]; then frames=-1 loop=true; fi
site() {  # example, out, own ip, profile, out dir, extra lines...
  local example=$1 out=$2 ip=$3 profile=$4 dir=$5; shift 5
  peers=10.81.0.1,10.81.0.2
  case "$profile" in *multicast*|*discovery-server*) peers= ;; esac
  sed -e "s|^MIMIC_HOST_IP=.*|MIMIC_HOST_IP=$ip|" -e "s|^MIMIC_PEERS=.*|MIMIC_PEERS=$peers|" \
      -e "s|^MIMIC_DDS_PROFILE=.*|MIMIC_DDS_PROFILE=$profile|" -e "s|^MIMIC_OUT=.*|MIMIC_OUT=$dir|" \
      -e "s|^MIMIC_DOMAIN=.*|MIMIC_DOMAIN=81|" "$example" >"$out"
  printf '%s\n' MIMIC_RESTART=no "$@" >>"$out"
  case "$profile" in *discovery-server*) echo "MIMIC_DISCOVERY_SERVER=10.81.0.2:11811" >>"$out" ;; esac
}
site deploy/operator.env.example "$WORK/op.env" 10.81.0.1 "$DDS_OP" "$OUT/op" \
  MIMIC_VIEWER_MODE=headless MIMIC_VIEWER_FULLSCREEN=false MIMIC_REPLAY_LOOP="$loop" MIMIC_REPLAY_END_FRAME="$frames" \
  MIMIC_VIEWER_STATS=/var/lib/mimic/out/viewer.json MIMIC_LOG_LEVEL=info
site deploy/robot.env.example "$WORK/rb.env" 10.81.0.2 "$DDS_RB" "$OUT/rb" MIMIC_RESTART=unless-stopped \
  MIMIC_CAMERA_HZ=10 MIMIC_MONITOR_SECONDS=$((SECONDS_OF_MOTION + 25)) MIMIC_MONITOR_IDLE_EXIT_S=4 MIMIC_LOG_LEVEL=info
for side in op rb; do
  sed -i -e "s|^MIMIC_SECURITY=.*|MIMIC_SECURITY=$SECURITY|" \
    -e "s|^MIMIC_SECURITY_DIR=.*|MIMIC_SECURITY_DIR=$WORK/$side-security|" "$WORK/$side.env"
  grep -q "^MIMIC_SECURITY=$SECURITY\$" "$WORK/$side.env" || { echo "no MIMIC_SECURITY in the example env file"; exit 1; }
done
for side in op rb; do compose "$side" config -q; done
# the real-time override merges (it is not brought up here: this machine's engine may not raise the
# rtprio / memlock limits, no CAP_SYS_RESOURCE; tests/realtime checks the settings on processes)
compose rb -f "$ROOT/deploy/docker-compose.realtime.yml" config -q

# ---- bring it up: the robot side first (as a lab would), then the operator side ------------
rb_profiles=(--profile robot --profile monitor)
[[ "$DDS_RB" == *discovery-server* ]] && rb_profiles+=(--profile discovery-server)
log "robot host: compose ${rb_profiles[*]} up (DDS $DDS_RB)"
compose rb "${rb_profiles[@]}" up -d 2>&1 | sed 's/^/  /'
# the safety filter and the robot adapter start disabled: the operator's enable, confirmed by both
log "robot host: the operator's enable (compose run --rm estop safety_estop --set action=enable)"
if ! compose rb --profile tools run --rm -T estop safety_estop --set action=enable --set source=deploy_test \
    --set 'confirm=[safety_filter,robot_adapter]' --set wait_s=120 >"$OUT/enable.log" 2>&1; then
  echo "the operator's enable was not confirmed:"; tail -20 "$OUT/enable.log"; exit 1
fi
log "operator host: compose --profile operator --profile replay up (DDS $DDS_OP, $SECONDS_OF_MOTION s of CMU 01_01)"
T_UP=$(date +%s.%N)
compose op --profile operator --profile replay up -d 2>&1 | sed 's/^/  /'
compose op --profile operator --profile replay ps | sed 's/^/  /'
compose rb "${rb_profiles[@]}" ps | sed 's/^/  /'

# ---- wait for the robot side's monitor to finish the run ----------------------------------------
monitor=$(compose rb --profile monitor ps -q monitor)
log "waiting for the monitor (container ${monitor:0:12})"
podman wait "$monitor" >/dev/null || true
RUN_SECONDS=$(awk -v a="$(date +%s.%N)" -v b="$T_UP" 'BEGIN{printf "%.0f", a-b}')
for side in op rb; do
  compose "$side" --profile operator --profile replay --profile robot --profile monitor logs --no-color >"$OUT/compose-$side.log" 2>&1 || true
done
compose rb --profile monitor logs --no-color monitor | sed 's/^/  /' | tail -30
# ---- an e-stop that nothing forgets (docs/safety.md): with the motion looping, engage; kill -9 the
# safety filter and the robot adapter; `restart: unless-stopped` brings them back, latched from their
# state volume (the engage's writer is gone); nothing moves until a reset AND an enable ----------
estop_tool() {  # ACTION
  compose rb --profile tools run --rm -T estop safety_estop --set action="$1" --set source=deploy_test \
    --set 'confirm=[safety_filter,robot_adapter]' --set wait_s=90 >>"$OUT/estop.log" 2>&1
}
observe() {  # NAME SECONDS: a short monitor run -> "<largest joint motion, rad> <highest safety code>"
  compose rb --profile monitor run --rm -T monitor mimic monitor --set robot=nao_v5 --set duration_s="$2" \
    --set summary_json="/var/lib/mimic/out/$1.json" >>"$OUT/estop.log" 2>&1 || true
  python3 -c 'import json, sys
try:
    s = json.load(open(sys.argv[1])); m = s.get("robot_motion_rad", {})
    print("%.4f %d" % (max(m.values()) if m else -1, s.get("safety_max_code", -1)))
except (OSError, ValueError):
    print("-1 -1")' "$OUT/rb/$1.json"
}
pid_of() { podman inspect --format '{{.State.Pid}}' "$1" 2>/dev/null || echo 0; }
ESTOP_FAIL="" SF=mimic-rb_safety_filter_1 RA=mimic-rb_robot_adapter_1 LOOP=mimic-op-replay-loop
log "e-stop across restarts: motion looping, engage, kill -9 $SF and $RA"
compose op --profile replay run -d --rm --name "$LOOP" replay mimic_replay --set destination_address=127.0.0.1 \
  --set destination_port=9763 --set loop=true >>"$OUT/estop.log" 2>&1 || ESTOP_FAIL+="no looping replay; "
estop_tool engage || ESTOP_FAIL+="engage not confirmed; "
p_sf=$(pid_of $SF) p_ra=$(pid_of $RA)
T_KILL=$(date +%s.%N)
kill -9 "$p_sf" "$p_ra" 2>/dev/null || ESTOP_FAIL+="could not kill the safety filter / robot adapter; "
restarted=0
for _ in $(seq 600); do
  n_sf=$(pid_of $SF) n_ra=$(pid_of $RA)
  if [ "$n_sf" != 0 ] && [ "$n_sf" != "$p_sf" ] && [ "$n_ra" != 0 ] && [ "$n_ra" != "$p_ra" ]; then restarted=1; break; fi
  sleep 0.1
done
RESTART_S=$(awk -v a="$(date +%s.%N)" -v b="$T_KILL" 'BEGIN{printf "%.1f", a-b}')
[ "$restarted" = 1 ] || ESTOP_FAIL+="not restarted within 60 s; "
log "restarted by the restart policy after ${RESTART_S} s; watching 5 s (latched: nothing may move)"
read -r M_LATCHED C_LATCHED <<<"$(observe estop_latched 5)"
estop_tool reset || ESTOP_FAIL+="reset not confirmed; "
read -r M_RESET C_RESET <<<"$(observe estop_reset 3)"
estop_tool enable || ESTOP_FAIL+="enable not confirmed; "
read -r M_ENABLED C_ENABLED <<<"$(observe estop_enabled 6)"
podman rm -f "$LOOP" >/dev/null 2>&1 || true
log "e-stop across restarts: motion latched ${M_LATCHED} rad (code ${C_LATCHED}), after reset ${M_RESET} rad (code ${C_RESET}), after enable ${M_ENABLED} rad"
awk -v m="$M_LATCHED" 'BEGIN{exit !(m >= 0 && m < 0.01)}' || ESTOP_FAIL+="the robot moved ${M_LATCHED} rad while latched after the restart; "
[ "$C_LATCHED" = 6 ] || ESTOP_FAIL+="the restarted safety filter did not report ESTOPPED (code ${C_LATCHED}); "
awk -v m="$M_RESET" 'BEGIN{exit !(m >= 0 && m < 0.01)}' || ESTOP_FAIL+="the robot moved ${M_RESET} rad after a reset without an enable; "
awk -v m="$M_ENABLED" 'BEGIN{exit !(m > 0.2)}' || ESTOP_FAIL+="the robot did not move after reset + enable (${M_ENABLED} rad); "
for side in op rb; do
  compose "$side" --profile operator --profile replay --profile robot --profile monitor logs --no-color >"$OUT/compose-$side-estop.log" 2>&1 || true
done

log "stopping both hosts"
T_DOWN=$(date +%s.%N)
for side in op rb; do
  compose "$side" --profile operator --profile replay --profile robot --profile monitor --profile discovery-server down --volumes --timeout 5 2>&1 | sed 's/^/  /'
done
DOWN_SECONDS=$(awk -v a="$(date +%s.%N)" -v b="$T_DOWN" 'BEGIN{printf "%.1f", a-b}')
left=$(podman ps -a -q --filter label=com.docker.compose.project=mimic-op; podman ps -a -q --filter label=com.docker.compose.project=mimic-rb)

# ---- verdict -------------------------------------------------------------------------------
ESTOP_FAIL="$ESTOP_FAIL" ESTOP_FIG="restart_s=$RESTART_S latched_rad=$M_LATCHED latched_code=$C_LATCHED reset_rad=$M_RESET reset_code=$C_RESET enabled_rad=$M_ENABLED" \
STAGE_SECONDS=$STAGE_SECONDS FROM_BUILD="$FROM_BUILD" SECURITY="$SECURITY" python3 - "$OUT" "$BUILD_SECONDS" "$BASE_SECONDS" "$OP_MB" "$RB_MB" "$FULL_MB" "$BASE_MB" "$RUN_SECONDS" "$DOWN_SECONDS" \
  "$DDS_OP" "$DDS_RB" "${left:-}" <<'PY'
import json, os, sys
out, build_s, base_s, op_mb, rb_mb, full_mb, base_mb, run_s, down_s, dds_op, dds_rb, left = sys.argv[1:13]
fails = []
def load(p):
    try:
        with open(p) as f: return json.load(f)
    except (OSError, ValueError) as e:
        fails.append(f"{p}: {e}"); return {}
s = load(os.path.join(out, "rb", "summary.json"))
stages = {st["topic"]: st for st in s.get("stages", [])}
get = lambda t, k: stages.get(t, {}).get(k, 0)
body, cmds, states = get("operator/body_pose", "samples"), get("robot/joint_command", "samples"), get("robot/joint_state", "samples")
v = s.get("violations", {})
viol = s.get("gated_violations", 0)  # the monitor's gate; velocity / acceleration counts are reported
motion = s.get("robot_motion_rad", {})
moved = max(motion.values()) if motion else 0.0
if body < 100: fails.append(f"robot host saw {body} body samples from the operator host (< 100)")
if cmds < 500: fails.append(f"{cmds} joint commands (< 500)")
if states < 500: fails.append(f"{states} joint states (< 500)")
if viol: fails.append(f"{viol} limit violations")
if moved < 0.2: fails.append(f"the robot's joints moved at most {moved:.3f} rad (< 0.2)")
viewer = load(os.path.join(out, "op", "viewer.json"))
frames = viewer.get("frames_decoded", 0)
if frames < 10: fails.append(f"the operator's viewer decoded {frames} camera frames from the robot host (< 10)")
if left.strip(): fails.append("containers left after down: " + left.replace("\n", " "))
if os.environ.get("ESTOP_FAIL"): fails.append("e-stop across restarts: " + os.environ["ESTOP_FAIL"].strip())
estop = dict(kv.split("=", 1) for kv in os.environ.get("ESTOP_FIG", "").split())
result = {"passed": not fails, "failures": fails, "dds_operator": dds_op, "dds_robot": dds_rb,
          "dds_security": os.environ["SECURITY"],
          "base_image_seconds": int(base_s), "build_seconds": int(build_s),
          "stage_seconds": int(os.environ["STAGE_SECONDS"]), "built_from": os.environ["FROM_BUILD"] or "Dockerfile build stage",
          "image_mb": {"operator": int(op_mb), "robot": int(rb_mb), **({"full": int(full_mb)} if int(full_mb) else {})},
          "base_image_mb": int(base_mb), "run_seconds": int(run_s), "down_seconds": float(down_s),
          "body_samples_at_robot": body, "joint_commands": cmds, "joint_states": states, "violations": viol,
          "max_joint_motion_rad": round(moved, 3), "estop_across_restarts": estop,
          "viewer_frames": frames, "viewer_latency_ms": viewer.get("latency_ms", {}), "stages": s.get("stages", [])}
with open(os.path.join(out, "result.json"), "w") as f: json.dump(result, f, indent=2)
print(json.dumps({k: result[k] for k in result if k != "stages"}, indent=2))
sys.exit(0 if not fails else 1)
PY
