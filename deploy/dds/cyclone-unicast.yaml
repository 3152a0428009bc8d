# Cyclone DDS, discovery by unicast peers (MIMIC_PEERS), no multicast.
dds:
  vendor: cyclone
  multicast: false
  lease_duration_s: 3
