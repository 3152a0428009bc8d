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
rate_hz: 60  # periodic GamepadState per pad (changes go out at once, up to poll_hz)
poll_hz: 250  # SDL polling rate: the latency of on-change messages (>= rate_hz)
stick_deadzone: 0.125  # radial stick dead zone (0 = none)
change_threshold: 0.02  # stick/trigger movement that triggers an immediate message
expected_pads: 1  # fewer connected pads = health DEGRADED
imu: true  # enable accelerometer and gyroscope on pads that have them
joycons_combined: false  # SDL HIDAPI: a left + right Joy-Con pair is one pad (joycon_pair) instead of two
joycons_vertical: true  # SDL HIDAPI: single Joy-Cons held upright (one per hand) instead of sideways
button_labels: true  # Nintendo face buttons by label (A = the button printed A) instead of by position
joycon_pair_imu: right  # combined Joy-Cons: whose IMU is published
mappings_file: ""  # extra SDL game-controller mappings (gamecontrollerdb.txt format)
estop_button: guide  # a press of this button on any pad engages the latching e-stop on safety/estop ("" = none); only safety_estop action=reset clears it. Joy-Con / Pro controller: guide = Home
virtual_test_device: none  # DEVICE SIMULATOR for tests/demos: attach one SDL virtual pad of this kind (none = off)
virtual_test_press: ""  # DEVICE SIMULATOR: the simulated pad presses this button for 0.2 s every virtual_test_press_period_s, first after one period ("" = never; needs virtual_test_device)
virtual_test_press_period_s: 2  # period of virtual_test_press
