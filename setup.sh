#!/usr/bin/env bash
# Quick start, command 1: installs what mimic needs on Debian 12, builds it, runs the main job.
# MIMIC_SKIP_MAIN_JOB=1: install and build only (the main job: scripts/main_job.sh).
set -euo pipefail
cd "$(dirname "$0")"
scripts/deps.sh
scripts/build.sh release mimic_executables   # the shipped executables; ./test.sh builds tests and benchmarks
if [ "${MIMIC_SKIP_MAIN_JOB:-0}" != "1" ]; then
  scripts/main_job.sh
fi
