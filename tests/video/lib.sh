# shellcheck shell=bash
# Shared by tests/video/glass_to_glass.sh and tests/video/netns_loss.sh (sourced): the options
# both take, the video executables of a build, and stopping the processes a script started (by
# PID, from the array PIDS). Network namespaces come from scripts/netns.sh.
#   video_defaults                 BUILD DURATION SIZES VENDOR KEEP RATE (ROOT must be set)
#   video_option "$@"              one common option: --build --duration --sizes --vendor --keep;
#                                  sets VIDEO_SHIFT to the words it took (0: not a common option)
#   video_executables              CAM SPLIT VIEW of $BUILD; exits 2 naming a missing one
#   video_wait_for PID LIMIT_S     waits until PID ends (at most LIMIT_S seconds)
#   video_stop_pids                ends every PID in PIDS and empties it
video_defaults() {
  BUILD="$ROOT/build/h-video"
  DURATION=60
  SIZES="640x480 1280x720"
  VENDOR=fast
  KEEP=""
  RATE=30
}

video_option() {
  VIDEO_SHIFT=2
  case "$1" in
    --build) BUILD="$2" ;;
    --duration) DURATION="$2" ;;
    --sizes) SIZES="$2" ;;
    --vendor) VENDOR="$2" ;;
    --keep) KEEP="$2" ;;
    *) VIDEO_SHIFT=0 ;;
  esac
}

video_executables() {
  CAM="$BUILD/components/camera_gateway/camera_gateway"
  SPLIT="$BUILD/components/video_splitter/video_splitter"
  VIEW="$BUILD/components/viewer/viewer"
  local x
  for x in "$CAM" "$SPLIT" "$VIEW"; do
    [ -x "$x" ] || { echo "missing $x (build the targets camera_gateway video_splitter viewer)" >&2; exit 2; }
  done
}

video_wait_for() {
  local _
  for _ in $(seq "$2"); do kill -0 "$1" 2>/dev/null || return 0; sleep 1; done
}

video_stop_pids() {
  local p
  for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${PIDS[@]}"; do wait "$p" 2>/dev/null || true; done
  PIDS=()
}
