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
keypoints_topic: operator/keypoints_2d  # 2D keypoints in (sensor_stream)
depth_topic: operator/depth  # depth frames in (video)
skeleton_topic: operator/skeleton  # 3D skeleton out (sensor_stream)
match_tolerance_ms: 10  # keypoints and depth pair when their source stamps differ by at most this
match_wait_ms: 500  # how long keypoints wait for their depth frame
depth_buffer_frames: 8  # depth frames kept for matching
min_confidence: 0.3  # keypoints below this confidence are absent
depth_sampler: cluster_median  # depth at a keypoint: cluster_median (median of the keypoint's surface in the window; repairs holes, keeps edges), median (plain window median), mean (seed 003), pixel (single pixel, holes absent)
depth_band_m: 0.05  # cluster_median: depth band of one surface (>= 3 sigma of the sensor noise)
depth_window_radius_px: 3  # window radius: (2r+1)^2 pixels
hand_window_radius_px: 2  # window radius for hand keypoints (fingers are a few pixels wide)
depth_window_always: true  # true: the window also denoises valid pixels; false: only repairs holes
min_valid_pixels: 3  # valid pixels a window estimate needs
min_depth_m: 0.2  # valid depth range, lower end
max_depth_m: 10  # valid depth range, upper end
joint_depth_offset_scale: 1  # scale of the skin-to-joint-centre offsets (0: report the surface)
body_depth_gate_m: 1  # body keypoints farther than this from the person's median depth are absent (0: off)
hand_depth_gate_m: 0.15  # hand keypoints farther than this from the hand's median depth are absent (0: off)
max_joint_speed_m_s: 8  # faster joint moves are rejected as jumps (0: off)
jump_reacquire_frames: 3  # a jump is accepted after this many consecutive rejections
min_person_keypoints: 4  # confident body keypoints a detection needs to count as a person
track_gate_m: 0.5  # 3D gate of the tracked person between frames
track_gate_px: 80  # 2D gate when depth is missing
track_lost_frames: 15  # frames without the tracked person before another is acquired
track_acquire: confidence  # who is tracked at start / after a loss: confidence (most confident), nearest (to the camera), central (in the image)
output_frame: camera  # camera: optical frame; operator: through the extrinsic
camera_frame_id: camera  # header.frame_id of camera-frame output
operator_frame_id: operator  # header.frame_id of operator-frame output
extrinsic:  # camera pose in the operator frame (used when output_frame = operator)
  position_m: [2.5, 0, 1]  # camera centre in the operator frame [x, y, z] (m)
  look_at_m: [0, 0, 1]  # point the optical axis goes through [x, y, z] (m); empty: use orientation_wxyz
  orientation_wxyz: []  # camera optical frame orientation in the operator frame [w, x, y, z]
publish_hand_joints: false  # also publish the 42 hand joints (joint_set BODY_25_HANDS, ids 25-66)
