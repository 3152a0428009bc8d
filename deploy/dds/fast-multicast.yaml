# Fast DDS, SPDP discovery by multicast (239.255.0.1) on the link of MIMIC_HOST_IP; no peer list.
dds:
  vendor: fast
  multicast: true
  peers: []
  shared_memory: false
  lease_duration_s: 3
