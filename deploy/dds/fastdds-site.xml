<?xml version="1.0" encoding="UTF-8"?>
<!-- pitsense, Fast DDS, mine network: unicast discovery to the listed hosts, no multicast.
     SECURITY WARNING: with this profile the participant is reachable from the site network,
     and Debian's Fast DDS 2.9.1 aborts on one malformed 84-byte RTPS datagram. Use it only on
     a trusted, segmented network (or run networked services with - -dds cyclone).
     Replace the peer addresses; add <interfaceWhiteList> with the site NIC address. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>pitsense_udp_site</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="pitsense_site" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports><transport_id>pitsense_udp_site</transport_id></userTransports>
        <sendSocketBufferSize>4194304</sendSocketBufferSize>
        <listenSocketBufferSize>4194304</listenSocketBufferSize>
        <builtin>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
            <locator><udpv4><address>10.10.0.11</address></udpv4></locator>
            <locator><udpv4><address>10.10.0.12</address></udpv4></locator>
          </initialPeersList>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>0.0.0.0</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
