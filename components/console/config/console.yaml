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
bind: 127.0.0.1  # address to serve on (127.0.0.1: this machine only; 0.0.0.0 or an interface's address serves the network and then needs an access token)
port: 8765  # TCP port of the page and the WebSocket protocols (0 = any free port)
token: ""  # access token every request must carry (?token= or Authorization: Bearer); "" = none on loopback, a random one (printed) beyond it
token_file: ""  # read the access token from this file instead (first line)
tls_cert: ""  # PEM certificate (chain): serve https / wss only (with tls_key)
tls_key: ""  # PEM private key of tls_cert
web_dir: ""  # directory of the page ("" = the page shipped with the console)
robot: nao_v5  # robot profile id (joint names of the plots, mode and posture requests)
plot_joints: [HeadYaw, LShoulderPitch, RShoulderPitch]  # joints plotted when a page opens (at most 6)
state_rate_hz: 10  # state messages per second to every page
view_stale_s: 1  # a page whose newest state is older than this may not reset the e-stop or enable motion
alive_timeout_s: 1.5  # a component whose health is older (and older than 1.5 of its own health intervals) is shown dead
latency_window_s: 5  # the per-stage latency percentiles cover this window
camera_rate_hz: 10  # robot/camera frames JPEG-encoded per second for the pages (0 = none)
camera_quality: 70  # JPEG quality of the camera frames
stereo_rate_hz: 15  # operator/stereo_view frames forwarded per second (0 = none)
max_clients: 64  # WebSocket clients at once (pages + Foxglove)
server_nice: 10  # nice value of the thread serving the pages and Foxglove clients (0..19): on a host shared with the control path it yields the CPU (the DDS side, e-stop included, stays at the process's priority)
foxglove: true  # serve foxglove.websocket.v1: every mimic / ROS 2 topic as a channel (CDR, OMG IDL or .msg schema)
foxglove_origins: [https://app.foxglove.dev]  # web origins a Foxglove client may connect from (besides none - the desktop apps - and the console's own), e.g. [https://app.foxglove.dev, https://lichtblick.example.org]
record_dir: out/recordings  # where recordings started from the page go (mimic_record, MCAP)
record_args: []  # extra arguments of mimic_record (e.g. [--set, topics=[...]])
calibration_dir: out/calibration  # where calibration sessions started from the page write their results (mimic calibrate)
calibrate_args: []  # extra arguments of `mimic calibrate`
