# Fast DDS, discovery by unicast peers (MIMIC_PEERS), no multicast: works on any routed or
# switched link, and where multicast is filtered (most Wi-Fi, many lab networks).
dds:
  vendor: fast
  multicast: false
  # containers on one machine do not share Fast DDS shared memory without `ipc: host`; UDP
  # on loopback costs little for the control topics
  shared_memory: false
  lease_duration_s: 3
