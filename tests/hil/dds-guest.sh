#!/bin/sh
# dds-guest.sh: Cyclone DDS inside the HIL VM (Debian's shared libraries, copied in by
# run-vm.sh --dyn-bin). Two ddsperf processes, ping and pong, over the guest's loopback
# (unicast discovery: lo has no multicast); the test requires ping's round-trip line,
# which only a pong that answered produces.
export CYCLONEDDS_URI='<CycloneDDS><Domain><General><Interfaces><NetworkInterface name="lo"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><Peers><Peer address="127.0.0.1"/></Peers><ParticipantIndex>auto</ParticipantIndex></Discovery></Domain></CycloneDDS>'
ddsperf -D 4 pong &
ddsperf -D 3 ping
rc=$?
wait
exit $rc
