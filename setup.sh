#!/usr/bin/env bash
# Quick start, command 1: installs what mimic needs on Debian 12, builds it, runs the main job.
set -euo pipefail
cd "$(dirname "$0")"
scripts/deps.sh
scripts/build.sh release
if [ "${MIMIC_SKIP_MAIN_JOB:-0}" != "1" ]; then
  scripts/main_job.sh
fi
