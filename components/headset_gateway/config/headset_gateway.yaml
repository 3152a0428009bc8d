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
source: openhmd  # openhmd (a headset on this machine) | udp (pose datagrams, docs/devices.md)
rate_hz: 90  # openhmd: polling and publishing rate; udp: the most samples published per second
stale_timeout_s: 0.5  # udp: no valid datagram for this long = status STALE
device_name: ""  # HeadsetPose.device ("" = the OpenHMD product, or udp:<sender address>)
openhmd:  # source openhmd
  device: ""  # product name (case-insensitive substring) of the OpenHMD device; "" = first real headset; "HMD Null Device" = OpenHMD's simulated headset
  device_index: -1  # OpenHMD list index to open (-1 = select by device)
  frozen_timeout_s: 2  # a real device whose pose is bit-identical this long is reported stale (0 = never)
udp:  # source udp
  bind_address: 127.0.0.1  # IPv4 address to receive on (0.0.0.0 = every interface)
  port: 9770  # UDP port (0 = ephemeral; the bound port is the health counter udp_port)
  unit_tolerance: 0.01  # quaternions with |norm - 1| up to this are normalised, further off they are dropped
  stamp: receive  # source stamp: receive (time of arrival) | sender (packet timestamp; needs synchronised clocks)
  allowed_sources: []  # senders accepted: IPv4 addresses or a.b.c.d/prefix blocks; empty = any
