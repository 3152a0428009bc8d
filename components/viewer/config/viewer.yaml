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
display:  # the window
  mode: window  # window (SDL2) | headless (decode and measure only)
  fullscreen: false  # full screen on display `index` at its resolution (a headset's extended display)
  index: 0  # display (monitor) index, 0 = primary
  width: 0  # window width when not full screen (0 = the stream's frame width)
  height: 0  # window height when not full screen (0 = the stream's frame height)
  x: -1  # window x on the display (-1 = centred)
  y: -1  # window y on the display (-1 = centred)
  renderer: auto  # auto (SDL's best, GPU if any) | software
  vsync: false  # wait for vertical sync on present (adds up to one refresh of latency)
overlay: false  # show latency and frame rate over the picture (key O toggles; F full screen; Q/Esc quit)
stale_timeout_s: 1  # no good frame for this long = stream stale (last frame stays, status STALE)
marker: true  # decode the test pattern's time-stamp marker from the decoded pixels (glass-to-glass latency)
eye_fraction: 0.8  # eye_fraction of the splitter (where the marker sits in each eye)
stats_file: ""  # write the statistics as JSON to this file on exit ("" = no file)
stats_period_s: 5  # log a statistics line this often (0 = never)
stats_skip_s: 0  # leave the first seconds after the first frame out of the statistics (warm-up)
duration_s: 0  # exit after measuring this long (after the skip; 0 = run until stopped)
first_frame_timeout_s: 0  # exit (writing the statistics) when no frame arrived this long after start (0 = wait forever)
reliable: false  # subscribe reliable (only matches a splitter with reliable: true; repairs lost fragments)
presented_topic: operator/view_presented  # publish a FramePresented per shown frame here (stamps for per-hop latency, `mimic latency`; "" = off)
max_width: 8192  # frames wider than this are rejected
max_height: 8192  # frames higher than this are rejected
