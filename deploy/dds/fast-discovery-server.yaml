# Fast DDS clients of one discovery server (MIMIC_DISCOVERY_SERVER=ip:port; the robot profile's
# `discovery-server` service runs it): no multicast, no peer list, discovery traffic O(N).
dds:
  vendor: fast
  multicast: false
  peers: []
  shared_memory: false
  lease_duration_s: 3
