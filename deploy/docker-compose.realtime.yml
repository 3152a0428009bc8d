# Real-time settings for the control services (docs/latency.md, "Real-time settings"): an override
# that grants what realtime.priority and realtime.lock_memory need, also to the image's unprivileged
# user (the rlimits; the capabilities serve an image run as root). The values come from the env
# file: MIMIC_RT_PRIORITY, MIMIC_RT_ADAPTER_PRIORITY, MIMIC_RT_LOCK_MEMORY, MIMIC_RT_CPUS.
#   docker-compose -f docker-compose.yml -f docker-compose.realtime.yml --env-file robot.env --profile robot up -d
# Podman 4.3 (docker-compose through its compat API): a service that sets ulimits loses the
# engine's default_ulimits and gets nofile 1048576, which fails where the host's hard limit is
# lower ("error setting rlimit type 7"): then add nofile (soft and hard = the host's `ulimit -Hn`).
x-realtime: &realtime
  cap_add: [SYS_NICE, IPC_LOCK]
  ulimits:
    rtprio: 98
    memlock: -1

services:
  mvn_gateway: *realtime
  retargeter: *realtime
  safety_filter: *realtime
  robot_adapter: *realtime
