# mimic across an operator machine and a robot machine (deploy/README.md).
#   robot machine:     docker-compose --env-file robot.env --profile robot up -d
#   operator machine:  docker-compose --env-file operator.env --profile operator up -d
#   replayed motion instead of a suit (operator machine): add --profile replay
#   a Fast DDS discovery server (robot machine, MIMIC_DDS_PROFILE=fast-discovery-server): add
#     --profile discovery-server
#   a run summary and plot on the robot machine (writes $MIMIC_OUT): add --profile monitor
#   the browser console (operator machine, http://<host>:${MIMIC_CONSOLE_PORT:-8765}/): add --profile
#     console; beyond loopback it needs MIMIC_CONSOLE_TOKEN (>= 16 characters) or prints a
#     generated one (docker-compose logs console)
#   the operator's e-stop actions (robot machine; the safety filter and the robot adapter start
#     disabled, also after a restart, and keep a latched e-stop in the volume `state` across restarts):
#     docker-compose --env-file robot.env run --rm estop safety_estop --set action=enable \
#       --set 'confirm=[safety_filter,robot_adapter]'        (action=engage | reset | enable)
# Every service: the machine's mimic image (MIMIC_IMAGE from its env file: mimic-operator or
# mimic-robot, docker/Dockerfile targets; default the full image), host networking (DDS discovery and the MVN UDP stream need
# the machine's own interfaces; a bridged container's multicast never leaves the machine), DDS
# settings from the env file through docker/entrypoint.sh. There is no depends_on: the processes
# find each other by DDS discovery in any start order, also across the two machines.
# Real-time settings (MIMIC_RT_* in the env file, docs/latency.md): add -f docker-compose.realtime.yml,
# which grants the control services SCHED_FIFO and locked memory.
# DDS-Security (docs/security.md): on by default (MIMIC_SECURITY=on). Every service mounts the
# machine's copy of the deployment made by `mimic security init` (MIMIC_SECURITY_DIR, default
# ./security: public/ + the identities of this machine's processes, owned by the image's user) read
# only at /etc/mimic/security; each process uses the identity named after it. MIMIC_SECURITY=off: a
# trusted network (the directory must still exist, it may be empty). The discovery-server profile
# is not a member of a secure deployment: use unicast or multicast with security.
# Validate without an engine: docker-compose --env-file operator.env config -q

x-mimic: &mimic
  image: ${MIMIC_IMAGE:-localhost/mimic:latest}
  network_mode: host
  restart: ${MIMIC_RESTART:-unless-stopped}
  stop_grace_period: 5s
  environment: &mimic-env
    MIMIC_DDS_CONFIG: /etc/mimic/dds/${MIMIC_DDS_PROFILE:-fast-unicast}.yaml
    MIMIC_DOMAIN: ${MIMIC_DOMAIN:-0}
    MIMIC_HOST_IP: ${MIMIC_HOST_IP:?set MIMIC_HOST_IP to this machine's address on the robot link}
    MIMIC_PEERS: ${MIMIC_PEERS:-}
    MIMIC_DISCOVERY_SERVER: ${MIMIC_DISCOVERY_SERVER:-}
    MIMIC_SECURITY: ${MIMIC_SECURITY:-on}
  volumes:
    - ./dds:/etc/mimic/dds:ro
    - ${MIMIC_OUT:-./out}:/var/lib/mimic/out
    - ${MIMIC_SECURITY_DIR:-./security}:/etc/mimic/security:ro

services:
  # ---- operator machine ------------------------------------------------------------------
  mvn_gateway:
    <<: *mimic
    profiles: [operator]
    command: [mvn_gateway, --set, "realtime.priority=${MIMIC_RT_PRIORITY:-0}", --set, "realtime.lock_memory=${MIMIC_RT_LOCK_MEMORY:-false}",
              --set, "realtime.cpus=${MIMIC_RT_CPUS:-[]}", --set, "bind_address=${MIMIC_MVN_BIND:-0.0.0.0}", --set, "port=${MIMIC_MVN_PORT:-9763}",
              --set, "mvn_host=${MIMIC_MVN_HOST:-}",
              --log-level, "${MIMIC_LOG_LEVEL:-info}"]
  retargeter:
    <<: *mimic
    profiles: [operator]
    command: [retargeter, --set, "realtime.priority=${MIMIC_RT_PRIORITY:-0}", --set, "realtime.lock_memory=${MIMIC_RT_LOCK_MEMORY:-false}",
              --set, "realtime.cpus=${MIMIC_RT_CPUS:-[]}", --set, "robot=${MIMIC_ROBOT:-nao_v5}", --log-level, "${MIMIC_LOG_LEVEL:-info}"]
  viewer:
    <<: *mimic
    profiles: [operator]
    # window mode needs the operator's display: MIMIC_VIEWER_MODE=window, DISPLAY and the X socket
    environment:
      <<: *mimic-env
      DISPLAY: ${DISPLAY:-}
    volumes:
      - ./dds:/etc/mimic/dds:ro
      - ${MIMIC_OUT:-./out}:/var/lib/mimic/out
      - ${MIMIC_SECURITY_DIR:-./security}:/etc/mimic/security:ro
      - /tmp/.X11-unix:/tmp/.X11-unix:ro
    command: [viewer, --set, "display.mode=${MIMIC_VIEWER_MODE:-headless}",
              --set, "display.fullscreen=${MIMIC_VIEWER_FULLSCREEN:-false}", --set, "display.index=${MIMIC_VIEWER_DISPLAY:-0}",
              --set, "stats_file=${MIMIC_VIEWER_STATS:-}", --log-level, "${MIMIC_LOG_LEVEL:-info}"]
  console:
    <<: *mimic
    profiles: [console]
    command: [console, --set, "bind=${MIMIC_CONSOLE_BIND:-127.0.0.1}", --set, "port=${MIMIC_CONSOLE_PORT:-8765}",
              --set, "token=${MIMIC_CONSOLE_TOKEN:-}", --set, "robot=${MIMIC_ROBOT:-nao_v5}",
              --set, "record_dir=/var/lib/mimic/out/recordings", --set, "calibration_dir=/var/lib/mimic/out/calibration",
              --log-level, "${MIMIC_LOG_LEVEL:-info}"]
  replay:
    <<: *mimic
    profiles: [replay]
    # the recorded CMU 01_01 take as an Xsens MVN UDP stream to this machine's mvn_gateway
    command: [mimic_replay, --set, "destination_address=127.0.0.1", --set, "destination_port=${MIMIC_MVN_PORT:-9763}",
              --set, "loop=${MIMIC_REPLAY_LOOP:-true}", --set, "speed=${MIMIC_REPLAY_SPEED:-1}",
              --set, "end_frame=${MIMIC_REPLAY_END_FRAME:--1}", --log-level, "${MIMIC_LOG_LEVEL:-info}"]

  # ---- robot machine ---------------------------------------------------------------------
  safety_filter:
    <<: *mimic
    profiles: [robot]
    volumes: &robot-volumes
      - ./dds:/etc/mimic/dds:ro
      - ${MIMIC_OUT:-./out}:/var/lib/mimic/out
      - ${MIMIC_SECURITY_DIR:-./security}:/etc/mimic/security:ro
      # the persisted e-stop latch of the safety filter and the robot adapter (docs/safety.md): a
      # named volume, kept across restarts and `down` (not `down -v`), owned by the image's user
      - state:/var/lib/mimic/state
    command: [safety_filter, --set, "realtime.priority=${MIMIC_RT_PRIORITY:-0}", --set, "realtime.lock_memory=${MIMIC_RT_LOCK_MEMORY:-false}",
              --set, "realtime.cpus=${MIMIC_RT_CPUS:-[]}", --set, "robot=${MIMIC_ROBOT:-nao_v5}", --log-level, "${MIMIC_LOG_LEVEL:-info}"]
  robot_adapter:
    <<: *mimic
    profiles: [robot]
    volumes: *robot-volumes
    # its own priority: the MuJoCo backend renders the head camera on the adapter's threads
    command: [robot_adapter, --set, "realtime.priority=${MIMIC_RT_ADAPTER_PRIORITY:-0}", --set, "realtime.lock_memory=${MIMIC_RT_LOCK_MEMORY:-false}",
              --set, "realtime.cpus=${MIMIC_RT_CPUS:-[]}", --set, "robot=${MIMIC_ROBOT:-nao_v5}", --set, "backend=${MIMIC_BACKEND:-mujoco}",
              --set, "camera_rate_hz=${MIMIC_CAMERA_HZ:-15}", --set, "speech_dir=/var/lib/mimic/out/speech",
              --log-level, "${MIMIC_LOG_LEVEL:-info}"]
  video_splitter:
    <<: *mimic
    profiles: [robot]
    command: [video_splitter, --log-level, "${MIMIC_LOG_LEVEL:-info}"]
  pong:
    <<: *mimic
    profiles: [robot]
    # answers `mimic ping` / `mimic latency` probes from the operator machine (clock offset, RTT)
    command: [mimic, pong, --log-level, "${MIMIC_LOG_LEVEL:-warn}"]
  estop:
    <<: *mimic
    profiles: [tools]
    volumes: *robot-volumes
    # one-shot: docker-compose run --rm estop safety_estop --set action=engage|reset|enable ...
    restart: "no"
    command: [safety_estop, --set, "action=engage", --set, "source=compose"]
  discovery-server:
    <<: *mimic
    profiles: [discovery-server]
    environment:
      MIMIC_DDS_ARGS: "0"
    command: [fast-discovery-server, -i, "0", -l, "${MIMIC_HOST_IP}", -p, "${MIMIC_DISCOVERY_PORT:-11811}"]
  monitor:
    <<: *mimic
    profiles: [monitor]
    # a run summary (JSON) and a plot of operator targets vs robot joints, in $MIMIC_OUT
    restart: "no"
    command: [mimic, monitor, --set, "robot=${MIMIC_ROBOT:-nao_v5}", --set, "duration_s=${MIMIC_MONITOR_SECONDS:-60}",
              --set, "idle_exit_s=${MIMIC_MONITOR_IDLE_EXIT_S:-0}",
              --set, "summary_json=/var/lib/mimic/out/summary.json", --set, "plot_png=/var/lib/mimic/out/trajectories.png"]

volumes:
  state: {}
