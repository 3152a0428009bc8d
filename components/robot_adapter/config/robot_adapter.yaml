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
backend: mujoco  # mujoco (physics, camera) | kinematic (first-order tracking, no physics) | ros2 (a ROS 2 ros2_control robot over DDS: section ros2, docs/ros2.md)
robot: nao_v5  # robot profile id (robots/<id>/)
rate_hz: 100  # control loop and robot/joint_state rate
command_timeout_s: 0.2  # no valid joint_command for this long (after one arrived) = command source lost: hold
max_command_age_s: 0.1  # a joint_command whose publish stamp is older than this on receipt (or missing) is refused, not executed (clocks of both machines synchronised; 0 = no age check, e.g. to drive the robot from an old recording)
startup_hold_s: 1  # joint commands are ignored this long after start, so a latched e-stop arrives before any motion
velocity_scale: 1  # fraction of the profile's velocity limits the adapter allows
acceleration_scale: 1  # fraction of the profile's acceleration limits the adapter allows
tracking_window_rad: 0.35  # the setpoint brakes instead of running further than this ahead of the measured position (a blocked or lagging joint does not wind up a lurch)
state_dir: ""  # where the e-stop latch is persisted across restarts ("" = $MIMIC_STATE_DIR, else $XDG_STATE_HOME/mimic, else ~/.local/state/mimic)
camera_rate_hz: 15  # head camera frames per second on robot/camera (mujoco; 0 = off)
speech_dir: ""  # where speech WAV files go when there is no audio device ("" = <state dir>/speech: $MIMIC_STATE_DIR, $XDG_STATE_HOME/mimic or ~/.local/state/mimic); created 0700, never through a symbolic link
walk:  # base velocity from robot/walk_command
  timeout_s: 0.2  # no walk_command for this long -> base velocity zero
  max_forward_mps: 0.3  # forward/backward speed limit
  max_side_mps: 0.2  # sideways speed limit
  max_turn_radps: 1  # turn rate limit
kinematic:  # backend kinematic
  time_constant_s: 0.02  # first-order tracking time constant (0 = none; still velocity-limited)
mujoco:  # backend mujoco
  timestep_s: 0.002  # physics step; substeps per control cycle = cycle / timestep
  servo_bandwidth_hz: 12  # joint position servos: bandwidth; gains from each joint's inertia in the start posture
  damping_ratio: 1  # joint position servos: damping ratio (1 = critical)
  armature: 0.01  # joint armature: reflected rotor inertia (kg m^2)
  gravity_compensation: true  # joints hold against gravity ideally (geared servos)
  effort_limits: true  # actuator torque limited to the URDF effort
  floor_contact: true  # robot shapes collide with the floor (never with each other)
  base_clearance_m: 0.002  # legged robot: lowest point above the floor in the start posture; legless: base mounted so that no posture reaches the floor, plus this
  mjcf_dump: ""  # write the generated MJCF model to this file ("" = don't)
camera:  # simulated head camera (backend mujoco)
  width: 0  # image width (0 = the profile's camera mount)
  height: 0  # image height (0 = the profile's camera mount)
  gl: auto  # headless OpenGL: auto (EGL, then OSMesa) | egl | osmesa
  encoding: rgb8  # robot/camera pixel format
speech:  # robot/speech through espeak-ng
  output: auto  # auto (audio device if present, else WAV files) | audio | wav | off
  voice: en  # espeak-ng voice when a request names none
  queue_size: 8  # requests waiting to be spoken; more are dropped
  max_chars: 500  # longer texts are cut
ros2:  # backend ros2: the robot's ros2_control topics (docs/ros2.md)
  namespace: ""  # ROS 2 namespace of the robot ("" = the root, e.g. /robot1)
  controller: forward_position_controller  # the ros2_control controller that takes the commands
  interface: forward_command  # forward_command (std_msgs/Float64MultiArray on <controller>/commands) | joint_trajectory (trajectory_msgs/JointTrajectory on <controller>/joint_trajectory)
  controller_joints: []  # the controller's joints in its order (ROS 2 names; empty = every profile joint in the profile's order)
  joint_names: {}  # profile joint name -> ROS 2 joint name, where they differ (e.g. {HeadYaw: head_yaw_joint})
  joint_states_topic: joint_states  # sensor_msgs/JointState of the robot (joint_state_broadcaster), relative to the namespace
  cmd_vel_topic: ""  # geometry_msgs/Twist for robot/walk_command's base velocity ("" = none, e.g. cmd_vel)
  state_timeout_s: 0.25  # a commanded joint's position older than this = robot state stale: hold, send nothing
  start_timeout_s: 10  # at start, wait this long for a state with every commanded joint (else a start-up error)
  time_from_start_s: 0  # joint_trajectory: the point's time_from_start (0 = one control period)
