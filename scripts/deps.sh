#!/usr/bin/env bash
# Installs every Debian 12 package mimic needs to build, test and run. Idempotent.
#   scripts/deps.sh          build + run + test (what setup.sh and test.sh use)
#   MIMIC_DEPS=build scripts/deps.sh
#                            build + run only (docker/Dockerfile's build stage)
set -euo pipefail
PACKAGES=(
  build-essential cmake ninja-build pkg-config python3 git
  # DDS: Fast DDS 2.9 + fastddsgen, Cyclone DDS 0.10 (C API, idlc, ddsperf)
  libfastrtps-dev fastddsgen fastdds-tools libfastcdr-dev cyclonedds-dev cyclonedds-tools
  # DDS-Security files: certificates, CRLs, S/MIME-signed governance and permissions (OpenSSL 3)
  libssl-dev openssl libtinyxml2-dev
  # core libraries
  libyaml-cpp-dev libspdlog-dev libfmt-dev libcli11-dev libexpected-dev
  # math, real recorded human motion (CMU BVH)
  libeigen3-dev assimp-testmodels
  # operator devices: gamepads (SDL2 game controller API), headsets (OpenHMD)
  libsdl2-dev libopenhmd-dev
  # RGB-D: OpenPose JSON, OpenNI2 depth cameras (optional in CMake); PNG (depth images, plots)
  nlohmann-json3-dev libopencv-core-dev libopenni2-dev libpng-dev
  # robot models and kinematics
  liburdfdom-dev liborocos-kdl-dev
  # learned mapping models and datasets (protobuf), plots (OpenCV imgproc drawing)
  protobuf-compiler libprotobuf-dev libopencv-imgproc-dev
  # simulated robot: MuJoCo 2.2 with offscreen rendering (OSMesa / EGL), speech
  libmujoco-dev libosmesa6-dev libegl-dev libgl-dev espeak-ng libespeak-ng-dev
  # video: JPEG (libjpeg-turbo), capture and files (OpenCV videoio), viewer window
  libturbojpeg0-dev libopencv-videoio-dev libopencv-highgui-dev
  # the browser console: HTTP + WebSocket (Boost.Beast, header-only; TLS with OpenSSL above)
  libboost1.74-dev
)
TEST_PACKAGES=(
  # headless display for viewer tests and screenshots
  xvfb x11-utils x11-apps xauth
  # multi-host tests: network namespaces and packet loss
  iptables
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev iproute2 procps
  # libFuzzer (preset fuzz)
  clang-14 libclang-rt-14-dev
  # layout and lint: scripts/check_format.sh (CI), scripts/check_tidy.sh (.clang-format, .clang-tidy)
  clang-format clang-tidy
  # camera_gateway's default file source in tests (vtest.avi); tests read PNGs with OpenCV too
  opencv-doc libopencv-imgcodecs-dev
  # the browser console's tests: Debian's chromium, headless, driven by puppeteer-core (pinned by
  # tests/console/js/package-lock.json); fonts for its text
  chromium fonts-dejavu-core
  # the containerised deployment test (tests/deploy): podman + runc, compose v1, a local base image
  podman runc docker-compose debootstrap
)
# Node.js + npm: tests/record decodes recordings with Foxglove's npm libraries (pinned by
# tests/record/foxglove/package-lock.json). A Node.js that is already there (e.g. NodeSource's,
# which bundles npm) is used as it is; Debian's packages otherwise.
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  TEST_PACKAGES+=(nodejs npm)
fi
case "${MIMIC_DEPS:-all}" in
  build) ;;
  all) PACKAGES+=("${TEST_PACKAGES[@]}") ;;
  *) echo "deps.sh: MIMIC_DEPS must be 'all' or 'build'" >&2; exit 2 ;;
esac
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "deps.sh: run as root or install sudo" >&2; exit 1; }
  SUDO=sudo
fi
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "deps.sh: all ${#PACKAGES[@]} packages present"
  exit 0
fi
echo "deps.sh: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
