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
bvh: /usr/share/assimp/models/BVH/01_01.bvh  # BVH motion file (CMU skeleton)
rate_hz: 30  # camera frame rate
speed: 1  # motion time per wall-clock time
start_s: 0  # start time in the recording
count: 0  # frames to publish, then exit (0: until stopped or the end without loop)
loop: true  # restart at the end of the recording
center_root: true  # keep the performer's hips horizontally at the operator-frame origin
intrinsics:  # pinhole intrinsics
  width: 640  # image width the intrinsics are for (px)
  height: 480  # image height the intrinsics are for (px)
  fx: 525  # focal length x (px); 0: unknown, from the device where it can tell (OpenNI2)
  fy: 525  # focal length y (px); 0: = fx
  cx: -1  # principal point x (px); -1: (width-1)/2
  cy: -1  # principal point y (px); -1: (height-1)/2
camera_pose:  # camera pose in the operator frame
  position_m: [2.5, 0, 1]  # camera centre in the operator frame [x, y, z] (m)
  look_at_m: [0, 0, 1]  # point the optical axis goes through [x, y, z] (m); empty: use orientation_wxyz
  orientation_wxyz: []  # camera optical frame orientation in the operator frame [w, x, y, z]
depth_unit_m: 0.001  # metres per depth unit (16UC1)
background_m: 4.5  # wall distance along the optical axis (0: none)
floor: true  # render the floor (operator z = 0)
noise:  # sensor and detector imperfections
  keypoint_px: 0  # 2D keypoint noise sigma (px)
  depth: false  # Kinect-like axial depth noise, sigma = 1.2 mm + 1.9 mm/m^2 (z - 0.4 m)^2
  dropout_probability: 0  # random invalid pixels (per pixel)
  hole_patches: 0  # invalid discs at random places per frame
  keypoint_hole_probability: 0  # per keypoint: an invalid disc near it
  hole_radius_px: 3  # radius of the invalid discs (1..r)
  edge_dropout_probability: 0  # invalid pixels along depth discontinuities
  occlusion: true  # keypoints hidden behind the body are occluded
  occluded_confidence: 0  # confidence of occluded keypoints (0: not detected, 0,0,0)
  seed: 1  # random seed
bystander: false  # a second person (the same recording, another moment) beside the operator
bystander_offset_m: [-0.5, 1, 0]  # bystander position offset in the operator frame [x, y, z]
bystander_time_offset_s: 7  # bystander plays the recording this much later
truth_frame: operator  # frame of the ground truth
keypoints_topic: operator/keypoints_2d  # 2D keypoints out (sensor_stream)
depth_topic: operator/depth  # depth out (video)
truth_topic: operator/skeleton_truth  # ground truth skeleton out (sensor_stream)
