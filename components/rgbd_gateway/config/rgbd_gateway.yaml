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
openpose_dir: ""  # directory OpenPose writes with --write_json (required)
openpose_suffix: _keypoints.json  # keypoint file name ending (the frame number is the last digits before it)
depth_source: png  # png: a 16-bit PNG sequence; openni2: a device; none: keypoints only
depth_dir: ""  # directory of 16-bit depth PNGs (depth_source png)
depth_suffix: .png  # depth file name ending
openni2_uri: ""  # OpenNI2 device URI or .oni file ('' = any device)
openni2_register: true  # register depth to the colour camera when the device can
mode: replay  # replay: publish existing files at rate_hz; follow: publish new files as they appear
rate_hz: 30  # replay rate (frames per second)
loop: false  # replay: start again after the last frame
exit_at_end: true  # replay without loop: exit after the last frame (false: stay up, idle, until stopped)
count: 0  # exit after this many frames (0: all / until stopped)
stamp: index  # index: one stamp per frame number (keypoints and depth equal); mtime: file modification time
keypoints_delay_ms: 0  # stamp mtime: subtracted from keypoint files' times (OpenPose's latency)
depth_index_offset: 0  # depth frame number = keypoints frame number + this
default_body_model: BODY_25  # body_model of frames without people
image_width: 0  # keypoint image width (0: intrinsics.width)
image_height: 0  # keypoint image height (0: intrinsics.height)
intrinsics:  # depth camera intrinsics (depth registered to the colour image)
  width: 640  # image width the intrinsics are for (px)
  height: 480  # image height the intrinsics are for (px)
  fx: 0  # focal length x (px); 0: unknown, from the device where it can tell (OpenNI2)
  fy: 0  # focal length y (px); 0: = fx
  cx: -1  # principal point x (px); -1: (width-1)/2
  cy: -1  # principal point y (px); -1: (height-1)/2
depth_unit_m: 0.001  # metres per PNG unit (0.001: millimetres)
frame_id: camera  # header.frame_id of both streams
settle_ms: 300  # follow: a file that does not parse is retried this long (still being written)
poll_ms: 5  # follow: directory poll period
max_file_bytes: 16777216  # larger files are rejected
wait_readers: 0  # before publishing, wait for this many readers of each topic (replays)
wait_readers_timeout_s: 10  # how long to wait for them, then start anyway
keypoints_topic: operator/keypoints_2d  # 2D keypoints out (sensor_stream)
depth_topic: operator/depth  # depth out (video)
