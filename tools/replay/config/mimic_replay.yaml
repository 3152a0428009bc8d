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
mode: play  # play: BVH (or capture_file) -> outputs; record: UDP datagrams -> capture_file
bvh_file: /usr/share/assimp/models/BVH/01_01.bvh  # BVH recording to play (CMU skeleton, e.g. Debian assimp-testmodels)
capture_file: ""  # play: replay this capture (bit-exact) instead of the BVH; record: write here
sources: [mvn]  # what to make of the BVH: mvn (MVN UDP stream), skeleton (operator/skeleton, MVN_23); rgbd_camera is reserved for the virtual camera (components/pose_estimator)
speed: 1  # playback speed factor (1 = real time, 2 = twice as fast)
loop: false  # start over at start_frame after end_frame (sample counters keep counting up)
start_frame: 0  # first BVH frame played
end_frame: -1  # last BVH frame played, inclusive (-1 = the last frame)
destination_address: 127.0.0.1  # IPv4 address the MVN datagrams are sent to
destination_port: 9763  # UDP port the MVN datagrams are sent to
character_id: 0  # MVN character (avatar) id in the datagrams
max_datagram_bytes: 1472  # split a sample into several datagrams above this size (760 = one 23-segment datagram)
position_unit: m  # unit of the streamed positions (m, as MVN sends in practice, or cm)
skeleton_topic: operator/skeleton  # topic of the skeleton source (Skeleton, QoS sensor_stream)
wait_for_readers_s: 0  # skeleton source: wait up to this for a reader before playing
end_linger_s: 0.5  # skeleton source: after the last frame, keep the DDS participant this long before exiting, so that readers get the last best-effort samples (Fast DDS drops a sample whose writer's participant is gone before the reader took it from shared memory)
record_bind_address: 127.0.0.1  # record: IPv4 address to receive on
record_port: 9763  # record: UDP port to receive on (0 = any free port, reported as counter 'port')
record_count: 0  # record: stop after this many datagrams (0 = until stopped)
record_duration_s: 0  # record: stop after this long (0 = until stopped)
receive_buffer_bytes: 4194304  # record: UDP receive buffer (SO_RCVBUF)
