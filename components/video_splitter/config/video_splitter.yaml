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
eye_width: 640  # pixels per eye (side_by_side output: 2 x eye_width)
eye_height: 720  # pixels per eye
eye_fraction: 0.8  # part of the frame width each eye shows (seed 002: 0.8)
layout: side_by_side  # side_by_side (two eyes) | mono (whole frame, one eye size)
interpolation: linear  # resize filter
max_rate_hz: 0  # most frames published per second (0 = every input frame)
stale_timeout_s: 1  # no camera frame for this long = status STALE
threads: 1  # OpenCV worker threads for resize / remap (1 = this thread only)
reliable: false  # publish reliable (keep last 1): lost fragments are repaired if the viewer is reliable too; default best effort (Qos video)
output_max_message_bytes: 0  # 0: publish on the node's participant; else on a second participant whose dds.max_message_bytes is this (e.g. 1472 towards a lossy link while the camera hop keeps large datagrams)
predistortion:  # lens pre-distortion
  enabled: false  # barrel pre-distortion of each eye (cancels a headset lens's pincushion)
  k1: 0.22  # r_src = r (1 + k1 r^2 + k2 r^4), r = distance from the eye centre / half eye width
  k2: 0.24  # see k1
jpeg:  # JPEG encoder (libjpeg-turbo)
  quality: 80  # JPEG quality before any adaptation
  fast_dct: true  # libjpeg-turbo fast integer DCT (faster, marginally less accurate)
adaptive:  # adaptation to the loss reported by the viewers
  enabled: true  # adapt quality, size and rate to the loss the viewers report (mimic/health)
  viewer_node: viewer  # Health.node_name of the viewers whose counters frames_received/frames_lost count
  loss_high: 0.1  # a viewer's loss fraction above this steps one rung down
  loss_low: 0.03  # loss below this for recover_s steps one rung back up
  recover_s: 5  # time of low loss before stepping up
  hold_s: 1.5  # least time between two steps (lets the effect of a step show first)
  min_quality: 40  # lowest JPEG quality
  quality_step: 10  # quality decrement per rung
  min_scale: 0.5  # smallest eye size, as a fraction of eye_width x eye_height
  scale_step: 0.75  # each size rung multiplies the eye size by this
  max_rate_divisor: 3  # lowest rate: every n-th input frame
  min_frames: 90  # decide on the loss over at least this many frames (evidence against noise)
  retry_s: 30  # a step down that did not lower the loss is undone and not retried for this long
