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
input: ""  # MCAP file to play (written by mimic_record)
allow_truncated: false  # play a file that ends early (recorder killed before its Footer) up to its last complete record
topics: []  # topics to play, relative names as recorded, ROS 2 topics by DDS name (rt/joint_states) (empty = all)
exclude: [mimic/health]  # topics not played (recorded health messages would look like live nodes to a monitor)
speed: 1  # timing factor: 1 = original timing, 4 = four times faster, 0 = as fast as possible
step: false  # publish one message per line read on stdin (Enter key; 'q' quits), ignoring speed
qos: command  # QoS profile of the writers (command = reliable, matches every volatile reader)
restamp: false  # give each message a new header.seq / publish_stamp_ns (default: publish exactly as recorded)
wait_for_readers_s: 10  # before playing, wait up to this long until every played topic has a matched reader (then play anyway, naming the topics without one; 0 = do not wait)
start_delay_s: 0.25  # extra wait before the first message, after the readers matched: a writer sees a reader before the reader knows the writer, and a volatile reader misses what is written in that window (no writer-side event tells when it closed); 0 = start at once
progress_period_s: 1  # period of the progress line (0 = none)
