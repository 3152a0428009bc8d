# shellcheck shell=bash
# Two "hosts" on one machine: two network namespaces joined by a veth link (sourced by
# tests/multihost/lib.sh, tests/deploy/compose_netns.sh, scripts/latency_report.sh and
# tests/video/netns_loss.sh).
#   netns_pair_up   NS_A NS_B IF_A IF_B IP_A IP_B [multicast]
#       creates both namespaces (removing leftovers of an earlier run first), the veth pair
#       IF_A <-> IF_B with IP_A/24 in NS_A and IP_B/24 in NS_B, loopback up in both; with
#       "multicast", a 224.0.0.0/4 route on the link (for profiles that leave the outgoing
#       multicast interface to the kernel)
#   netns_pair_add  NS_A NS_B
#       creates both namespaces only (removing leftovers first), loopback up: for links made
#       otherwise (tests/video/lossy_link's TUN pair)
#   netns_pair_down NS_A NS_B
#       deletes both (the veth ends and any iptables rules inside go with them); safe to repeat
#   netns_loss NS IF P      drops a random fraction P of the packets arriving on IF in NS
#   netns_loss_clear NS IF P   removes that rule again
netns_pair_down() {
  ip netns del "$1" 2>/dev/null || true
  ip netns del "$2" 2>/dev/null || true
}

netns_pair_add() {
  netns_pair_down "$1" "$2"
  ip netns add "$1"
  ip netns add "$2"
  ip -n "$1" link set lo up
  ip -n "$2" link set lo up
}

netns_pair_up() {
  local a=$1 b=$2 ia=$3 ib=$4 ipa=$5 ipb=$6 mc=${7:-}
  netns_pair_add "$a" "$b"
  ip link add "$ia" type veth peer name "$ib"
  ip link set "$ia" netns "$a"
  ip link set "$ib" netns "$b"
  ip -n "$a" addr add "$ipa/24" dev "$ia"
  ip -n "$b" addr add "$ipb/24" dev "$ib"
  ip -n "$a" link set "$ia" up
  ip -n "$b" link set "$ib" up
  if [ "$mc" = multicast ]; then
    ip -n "$a" route add 224.0.0.0/4 dev "$ia"
    ip -n "$b" route add 224.0.0.0/4 dev "$ib"
  fi
}

netns_loss() { ip netns exec "$1" iptables -A INPUT -i "$2" -m statistic --mode random --probability "$3" -j DROP; }
netns_loss_clear() { ip netns exec "$1" iptables -D INPUT -i "$2" -m statistic --mode random --probability "$3" -j DROP; }
