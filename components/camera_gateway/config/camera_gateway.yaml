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
source: pattern  # pattern (time-stamped test pattern) | file (video file) | device (camera)
rate_hz: 30  # pattern: frame rate; file: playback rate (0 = the file's own); device: requested rate (0 = default)
width: 0  # pattern: frame width (0 = 640); file/device: output width (0 = native; device: also requested)
height: 0  # pattern: frame height (0 = 480); file/device: output height (0 = native)
frame_id: camera  # header.frame_id of the frames
fov_deg: 60.97  # horizontal field of view for the intrinsics when fx is 0 (NAO V5 head camera: 60.97)
fx: 0  # focal length x in pixels of the published size (0 = from fov_deg)
fy: 0  # focal length y in pixels (0 = fx)
cx: 0  # principal point x (0 = width / 2)
cy: 0  # principal point y (0 = height / 2)
stale_timeout_s: 1  # device/file: no frame for this long = status STALE
max_frames: 0  # stop after publishing this many frames (0 = never)
pattern_text: true  # pattern: also print the frame number and time as text (for people)
file:  # source file
  path: /usr/share/doc/opencv-doc/examples/data/vtest.avi  # video file to play (any format OpenCV's videoio reads)
  loop: true  # start again at the end (false: stop publishing, status STALE)
device:  # source device
  target: 0  # camera index ("0"), device path (/dev/video0) or URL
  api: any  # OpenCV capture backend
  reopen_period_s: 1  # after the camera disappears, try to reopen it this often
