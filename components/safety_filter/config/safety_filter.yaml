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
robot: nao_v5  # robot profile id (robots/<id>/<id>.yaml); targets for another robot are refused
command_rate_hz: 100  # a command goes out at least this often (holding, ramping, stale, between targets); its period is the dt of 'never more than v_max*dt ahead of the measured position'
command_lifespan_s: 0.1  # DDS lifespan of robot/joint_command: a command not taken within this long after it was written expires in the readers' caches, so a stalled robot adapter never executes it (the adapter also refuses commands older than its max_command_age_s on receipt; clocks in sync; 0 = infinite)
status_rate_hz: 10  # safety/status rate (also sent on every code change)
step_thread: dds  # where a target's step runs: dds = on the DDS delivery thread that brought it (no wake-up hand-off; the step is bounded and never blocks), node = the listener wakes the node's thread (docs/latency.md)
state_dir: ""  # where the e-stop latch is persisted across restarts ("" = $MIMIC_STATE_DIR, else $XDG_STATE_HOME/mimic, else ~/.local/state/mimic)
gate:  # tracking gate (seed 002)
  enabled: true  # refuse targets from low-confidence or multi-person tracking (and hold)
  min_confidence: 0.5  # JointTarget.tracking_confidence below this is refused
  max_persons: 1  # JointTarget.persons_in_view above this is refused (0 = unknown is accepted)
jump:  # jump rejection (seed 003)
  joint_enabled: true  # reject a target in which a joint moved more than its threshold
  joint_threshold_rad: 0.5  # largest joint change between consecutive targets
  joint_overrides: {}  # per-joint thresholds (rad), a map of joint names, e.g. {LHand: 1.0}
  cartesian_enabled: true  # reject a target that moves a chain tip (wrist) too far (KDL FK)
  cartesian_threshold_m: 0.1  # largest tip displacement between consecutive targets (seed 003: 10 cm)
  chains: [left_arm, right_arm]  # profile chains whose tips are checked (chains the profile lacks are skipped)
  settle_frames: 5  # a jump that persists is held; once the new level has lasted this many more targets (each within the thresholds of the one before) it is accepted, through the activation ramp
moving_average:  # moving-average pre-filter (seed 004, eq. 1)
  enabled: true  # moving-average pre-filter on every targeted joint
  input_rate_hz: 30  # rate of robot/joint_target (f_s of eq. 1)
  cutoff_hz: 5  # cut-off frequency (f_co of eq. 1)
  window: 0  # window length N; 0 = from eq. 1 (N = sqrt(0.44294^2 + (fco/fs)^2) / (fco/fs))
kalman:  # constrained-state Kalman filter, minimum-jerk model (seed 004, eqs. 2-5)
  enabled: true  # per-joint Kalman filter (state: angle, velocity, acceleration)
  constrained: true  # project the estimate onto the profile's position/velocity/acceleration bounds (eq. 5)
  measurement_noise_rad: 0.01  # R = this^2: standard deviation of a target angle
  process_noise: 10000  # Q = this * dt on the acceleration state ((rad/s^2)^2 per second)
  max_prediction_s: 0.05  # commands between targets extrapolate the estimate at most this far
limits:  # hard limits relative to the measured state (always on)
  velocity_scale: 1  # fraction of the profile's velocity limits allowed
  acceleration_scale: 1  # fraction of the profile's acceleration limits allowed
  position_margin_rad: 0  # keep commands this far inside the URDF position limits
  loop_delay_s: 0.03  # how far the measured state trails the command (command -> robot cycle -> servo -> joint_state): the measured window grows by |v_meas| times this
  goal_overshoot_rad: 0.02  # while following, a command goes at most this far beyond the range of the targets of the last goal_window_s (no overshoot on reversals: it brakes in time, at a_max)
  goal_window_s: 0.5  # how far back the targets that bound a command's overshoot reach
watchdog:  # stale-input watchdog
  hold_after_s: 0.2  # no fresh joint_target for this long: stop and hold
  safe_after_s: 2  # no fresh joint_target for this long: move to the safe posture (0 = never)
  safe_posture: ""  # profile posture to move to ("" = the profile's neutral posture)
  safe_velocity_scale: 0.25  # fraction of the velocity limits used to reach the safe posture
  joint_state_timeout_s: 0.5  # no robot/joint_state for this long: hold
  startup_hold_s: 0.5  # after start, hold this long before following targets (latched e-stops and gamepads arrive first)
ramp:  # activation ramp
  enabled: true  # blend from the measured state after start and after every recovery
  ramp_time_s: 1  # duration of the blend
deadman:  # deadman button on operator/gamepad
  button: right_shoulder  # button to hold ("" = no deadman): a, b, x, y, back, guide, start, left_stick, right_stick, left_shoulder, right_shoulder, dpad_up, dpad_down, dpad_left, dpad_right, misc1, paddle1..4
  modes: [gamepad]  # operating modes (JointTarget.mode: idle, gamepad, full_body, calibration) in which the button must be held; [] = always
  timeout_s: 0.5  # a gamepad silent for this long no longer holds the deadman
walk:  # walking velocity limits
  max_forward_mps: 0.1  # forward/backward speed limit
  max_side_mps: 0.05  # sideways speed limit
  max_turn_radps: 0.5  # turn rate limit
  max_linear_accel_mps2: 0.5  # forward and side acceleration limit
  max_turn_accel_radps2: 2  # turn acceleration limit
  timeout_s: 0.2  # no fresh walk_target for this long: walk command zero
