<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS 2.x beside a flockmap swarm started with the default profile (localhost: Fast DDS
     on 127.0.0.1 only, unicast discovery, no multicast), for a ROS 2 process on
     rmw_fastrtps_cpp: FASTRTPS_DEFAULT_PROFILES_FILE=/path/to/fastdds-loopback.xml. Its default
     participant profile:
     - UDPv4 on 127.0.0.1 only, no built-in transports (no multicast, no other interface);
     - its discovery locator on 127.0.0.1, and initial peers 127.0.0.1 up to participant id 31:
       it announces itself to the well-known discovery ports of the swarm's processes (a swarm
       of N agents has N + 2 processes, ids from 0, plus the monitor's ROS 2 participant), and
       they, probing the same ports on 127.0.0.1, find it too. (In the test's namespace, where
       loopback is the only interface, the file without its initial peers worked as well: the
       interface is what matters. Not tested: a default participant on a host with other
       interfaces announces their addresses, which the swarm's loopback-only transport does not
       reach.)
     tests/dds/ros2_topics.sh reads /flockmap/map with a Fast DDS participant made from this
     profile alone (ros2_fastdds_reader). -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>flockmap_loopback_udp</transport_id>
      <type>UDPv4</type>
      <interfaceWhiteList>
        <address>127.0.0.1</address>
      </interfaceWhiteList>
      <maxInitialPeersRange>32</maxInitialPeersRange>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="flockmap_loopback" is_default_profile="true">
    <rtps>
      <useBuiltinTransports>false</useBuiltinTransports>
      <userTransports>
        <transport_id>flockmap_loopback_udp</transport_id>
      </userTransports>
      <builtin>
        <metatrafficUnicastLocatorList>
          <locator>
            <udpv4>
              <address>127.0.0.1</address>
            </udpv4>
          </locator>
        </metatrafficUnicastLocatorList>
        <initialPeersList>
          <locator>
            <udpv4>
              <address>127.0.0.1</address>
            </udpv4>
          </locator>
        </initialPeersList>
      </builtin>
    </rtps>
  </participant>
</profiles>
