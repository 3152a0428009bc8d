name: ""  # instance name (default: component name)
log_level: info  # trace | debug | info | warn | error | off
health_period_s: 1  # period of the health message
realtime:  # real-time scheduling, CPU affinity, memory locking
  priority: 0  # SCHED_FIFO priority of every thread of the process (1..98; 0 = normal scheduling); needs CAP_SYS_NICE or an rtprio limit
  cpus: []  # CPU affinity: run only on these CPUs (e.g. [1]; empty = any)
  lock_memory: false  # mlockall: the process's memory stays resident (no page faults on the control path); needs CAP_IPC_LOCK or a memlock limit
dds:  # DDS deployment settings (docs/dds.md)
  vendor: auto  # fast | cyclone | auto (= $MIMIC_DDS, else fast)
  domain_id: 0  # DDS domain id
  topic_namespace: ""  # prefix for every topic name (several robots on one domain)
  interfaces: [lo]  # network interfaces (names or IPv4 addresses); empty = all
  multicast: false  # multicast discovery and data
  peers: [127.0.0.1]  # unicast discovery peers (IPv4 addresses or host names)
  max_participants_per_peer: 16  # participant indices probed per peer
  discovery_server: ""  # Fast DDS discovery server ip:port (Fast DDS only)
  shared_memory: true  # Fast DDS shared-memory transport between local processes
  socket_buffer_bytes: 4194304  # UDP socket send/receive buffer size
  max_message_bytes: 65500  # largest RTPS datagram (1472 avoids IP fragmentation)
  lease_duration_s: 5  # a peer that vanishes (killed, link cut) is unmatched after this
  ros2_graph: false  # announce this process as a ROS 2 node (ros_discovery_info), so `ros2 node list` shows it (docs/ros2.md)
  security:  # DDS-Security: authentication, access control, encryption (docs/security.md)
    enabled: false  # authenticate, authorise and encrypt with the vendors' builtin plugins
    directory: /etc/mimic/security  # deployment directory written by `mimic security init` (public/, identities/<name>/)
    identity: ""  # identity name under identities/; empty = this process's node name
robot: nao_v5  # robot profile id (robots/<id>/<id>.yaml)
mapping_file: ""  # per-joint mapping file ("" = robots/<id>/retarget.yaml; docs/retargeting.md)
input: body_pose  # body input that drives full-body mode: body_pose (MVN) | skeleton (3D joints) | none
initial_mode: full_body  # mode at start: idle | gamepad | full_body (gamepad buttons switch later)
blend_time_s: 1  # entering a mode or a posture blends from the robot's state over this time
rate_hz: 50  # publishing rate when no body input drives it (gamepad mode, postures, headset only)
state_stale_s: 0.5  # robot/joint_state older than this is not used as a blend start
input_gap_s: 0.5  # body input resuming after a gap this long blends again from the robot's state
step_thread: dds  # where a body sample's step runs: dds = on the DDS delivery thread that brought it (no wake-up hand-off; the step is bounded and never blocks), node = the listener wakes the node's thread (docs/latency.md)
headset:  # operator/headset
  enabled: true  # drive the head joints from operator/headset when it is fresh (overrides body_pose)
  stale_s: 0.5  # a headset sample older than this is ignored
  relative_yaw: true  # yaw relative to where the operator faced when the mode started
gamepad:  # operator/gamepad
  enabled: true  # read operator/gamepad: mode buttons, walking sticks, postures, wrists and hands
  stale_s: 0.5  # a pad silent this long is released (sticks 0, no buttons)
  pad_id: -1  # GamepadState.pad_id to follow (-1 = the most recently active connected pad)
