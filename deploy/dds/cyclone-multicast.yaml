# Cyclone DDS, SPDP discovery by multicast on the link of MIMIC_HOST_IP; no peer list.
dds:
  vendor: cyclone
  multicast: true
  peers: []
  lease_duration_s: 3
