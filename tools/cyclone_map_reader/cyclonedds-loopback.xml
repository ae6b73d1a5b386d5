<?xml version="1.0" encoding="UTF-8"?>
<!-- Eclipse Cyclone DDS 0.10 beside a flockmap swarm started with the default profile
     (localhost: Fast DDS on 127.0.0.1 only, unicast discovery, no multicast). Point
     CYCLONEDDS_URI at this file (file:///path/to/cyclonedds-loopback.xml).

     - Loopback only, unicast only: nothing leaves the computer, as with the swarm itself.
     - ParticipantIndex none: Cyclone binds ports of its own choice instead of taking the
       lowest free participant index. With "auto" and its default MaxAutoParticipantIndex
       of 9 it cannot start beside a 9-process swarm ("Failed to find a free participant
       index"), and an index it took before the swarm started would be one that a flockmap
       process then expects to be free.
     - Peers: Cyclone announces itself to the well-known discovery port of every local
       participant index up to MaxAutoParticipantIndex, which is how the swarm's processes
       (Fast DDS participant ids 0 .. 15 by default) learn of it.
     - SPDPInterval 1 s: a reader started before the swarm announced itself to no one (its
       first announcement found no process) and, at the default interval of 30 s, not again
       before a short run had ended: it never got the final map. The swarm's processes do
       not announce themselves to it (it is on no port they know). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>none</ParticipantIndex>
      <MaxAutoParticipantIndex>31</MaxAutoParticipantIndex>
      <SPDPInterval>1 s</SPDPInterval>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
