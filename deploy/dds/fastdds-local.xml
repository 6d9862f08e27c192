<?xml version="1.0" encoding="UTF-8"?>
<!-- pitsense, Fast DDS, one host: the hardened built-in default of common/bus, spelled out.
     SECURITY: Debian's Fast DDS 2.9.1 aborts on one malformed RTPS datagram, so it listens only
     on 127.0.0.1 (no shared memory, no multicast, no other interface). Discovery is unicast to
     127.0.0.1 with the standard RTPS port mapping, which Cyclone (participant indices) also uses.
     Writer heartbeat (100 ms) and XCDR1 are set in code for every writer/reader.
     The bus reads the participant profile named "pitsense" from a user XML (a file without it
     is refused); see docs/deployment.md §7 for the bug this replaced. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>pitsense_udp_loopback</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="pitsense" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports><transport_id>pitsense_udp_loopback</transport_id></userTransports>
        <sendSocketBufferSize>4194304</sendSocketBufferSize>
        <listenSocketBufferSize>4194304</listenSocketBufferSize>
        <builtin>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
        </builtin>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </defaultUnicastLocatorList>
      </rtps>
    </participant>
  </profiles>
</dds>
