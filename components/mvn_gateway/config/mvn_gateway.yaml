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
bind_address: 0.0.0.0  # IPv4 address the UDP socket binds to (0.0.0.0 = every interface)
port: 9763  # UDP port of the MVN network streamer (0 = any free port, reported as counter 'port')
character_id: -1  # publish only this MVN character (avatar) id; -1 = every character
stale_timeout_s: 0.5  # no pose sample for this long -> health STATUS_STALE
receive_buffer_bytes: 1048576  # UDP receive buffer (SO_RCVBUF; capped by net.core.rmem_max)
position_unit: m  # unit of the streamed positions: m (what MVN sends in practice) or cm (the spec text)
max_character_id: 15  # datagrams of a character id above this are dropped (bad_character)
reassembly_timeout_s: 0.25  # a sample split over several datagrams must complete within this
quaternion_norm_tolerance: 0.01  # | |q| - 1 | above this drops the datagram (out_of_range)
topic: operator/body_pose  # output topic (BodyPose, QoS sensor_stream)
allowed_sources: [127.0.0.0/8]  # senders accepted: IPv4 addresses or a.b.c.d/prefix blocks (empty = any); others are dropped (dropped_source)
mvn_host: ""  # IPv4 address of the PC running MVN, accepted besides allowed_sources ("" = none)
max_sources: 4  # senders tracked at once, each with its own sample counters; a character belongs to the sender that streams it until that one is stale (others: dropped_other_source)
