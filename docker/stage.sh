#!/usr/bin/env bash
# Stages one image target of docker/Dockerfile: copies the installed tree (SRC, cmake --install
# output) to DEST with only the target's executables, and writes the Debian packages those need
# (docker/runtime-packages.sh + the libraries they dlopen) to DEST/share/mimic/runtime-packages.txt.
#   docker/stage.sh operator|robot|full SRC DEST
# operator: the operator machine's services and tools (suit / replay, retargeter, viewer, RGB-D
#           and pose, headset, gamepads, recording, calibration, training)
# robot:    the robot machine's (safety filter, robot adapter with the simulated robot and its
#           camera, stereo splitter, recording, monitor / pong)
# full:     everything, also camera_gateway (a camera device or video file through OpenCV videoio,
#           which pulls ffmpeg, GStreamer and GDAL: ~330 MB more than the robot image)
set -euo pipefail
target="${1:?usage: stage.sh operator|robot|full SRC DEST}" src="${2:?SRC}" dest="${3:?DEST}"
here="$(cd "$(dirname "$0")" && pwd)"
common=(mimic mimic_record mimic_play fast-discovery-server mimic-entrypoint)
case "$target" in
  operator) bins=("${common[@]}" mvn_gateway mimic_replay retargeter viewer headset_gateway headset_udp_send
                  gamepad_gateway rgbd_gateway pose_estimator virtual_rgbd mimic_sim_operator mimic_train console) ;;
  robot) bins=("${common[@]}" safety_filter safety_estop robot_adapter video_splitter ros2_gateway ros2_control_sim) ;;
  full) bins=() ;;
  *) echo "stage.sh: unknown target '$target' (operator, robot, full)" >&2; exit 2 ;;
esac
rm -rf "$dest"
mkdir -p "$dest/bin"
cp -a "$src/share" "$dest/"
if [ ${#bins[@]} -eq 0 ]; then
  cp -a "$src/bin/." "$dest/bin/"
else
  for b in "${bins[@]}"; do
    [ -e "$src/bin/$b" ] || { echo "stage.sh: $target needs $src/bin/$b, which the build did not install" >&2; exit 1; }
    cp -a "$src/bin/$b" "$dest/bin/"
  done
fi
list="$dest/share/mimic/runtime-packages.txt"
"$here/runtime-packages.sh" "$dest/bin" > "$list"
# dlopen'd, so not in any ELF NEEDED list: the simulated robot's offscreen camera (OSMesa)
[ -e "$dest/bin/robot_adapter" ] && echo libosmesa6 >> "$list"
echo "stage.sh: $target: $(ls "$dest/bin" | wc -l) executables, $(wc -l < "$list") packages" >&2
