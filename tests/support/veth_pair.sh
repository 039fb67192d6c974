# Sourced: two network namespaces joined by a veth pair, and each side's Cyclone DDS configuration
# (its veth, no multicast, unicast discovery to the other side: what a lab whose switches drop
# multicast does; docs/monitoring.md). Used by the remote-monitor test (netns_rtps.sh) and by
# bench/peers.sh. Needs root (ip netns).
#   veth_pair_up NS_RIG NS_LAB IF_RIG IF_LAB SUBNET   e.g. ... 10.77.0: the rig side .1, the lab side .2
#   veth_pair_down NS_RIG NS_LAB
#   veth_cyclone_uri INTERFACE PEER_ADDRESS [MAX_PARTICIPANT_INDEX]
#                                                     prints a CYCLONEDDS_URI (any interface, lo too;
#                                                     the index bound for more than 10 participants)
veth_pair_up() {
  ip netns add "$1" || return 1
  ip netns add "$2" || return 1
  ip link add "$3" type veth peer name "$4"
  ip link set "$3" netns "$1"
  ip link set "$4" netns "$2"
  ip -n "$1" addr add "$5.1/24" dev "$3"
  ip -n "$2" addr add "$5.2/24" dev "$4"
  ip -n "$1" link set lo up
  ip -n "$2" link set lo up
  ip -n "$1" link set "$3" up
  ip -n "$2" link set "$4" up
}
veth_pair_down() {
  ip netns del "$1" 2> /dev/null || true
  ip netns del "$2" 2> /dev/null || true
}
veth_cyclone_uri() {
  local max=""
  [ -n "${3:-}" ] && max="<MaxAutoParticipantIndex>$3</MaxAutoParticipantIndex>"
  echo "<CycloneDDS><Domain Id=\"any\"><General><Interfaces><NetworkInterface name=\"$1\"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex>$max<Peers><Peer address=\"$2\"/></Peers></Discovery></Domain></CycloneDDS>"
}
