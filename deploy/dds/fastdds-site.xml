<?xml version="1.0" encoding="UTF-8"?>
<!-- pitsense, Fast DDS, mine network: unicast discovery to the listed hosts, no multicast,
     bound to this host's site NIC, MTU-sized datagrams.
     SECURITY WARNING (docs/deployment.md): with this profile the participant is reachable from
     the site network, and Debian's Fast DDS 2.9.1 aborts on one malformed 84-byte RTPS
     datagram. Use it only on a trusted, segmented network; the recommended profile for traffic
     between hosts is cyclonedds-site.xml (run networked services with - -dds cyclone).
     Edit: 10.10.0.10 = this host's site address (whitelist and locators), initialPeersList =
     every host running pitsense (this one included).
     - MTU-sized messages (1472 B = 1500 - IP/UDP headers): at 10 % frame loss the 64 kB default
       delivered 0 of 10 1 MiB samples, 1400 B all 10 in 0.8 s. Fast DDS's maxMessageSize also
       caps what it RECEIVES: at 1400 it dropped Cyclone's 1456 B site-profile messages and a mixed
       Fast DDS / Cyclone site never discovered (multihost test 5), so it must be >= 1456.
     - 4 MiB socket buffers (raise net.core.rmem_max/wmem_max, see docs/deployment.md). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>pitsense_udp_site</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <maxMessageSize>1472</maxMessageSize>
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
          <address>10.10.0.10</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="pitsense" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports><transport_id>pitsense_udp_site</transport_id></userTransports>
        <sendSocketBufferSize>4194304</sendSocketBufferSize>
        <listenSocketBufferSize>4194304</listenSocketBufferSize>
        <builtin>
          <initialPeersList>
            <locator><udpv4><address>10.10.0.10</address></udpv4></locator>
            <locator><udpv4><address>10.10.0.11</address></udpv4></locator>
            <locator><udpv4><address>10.10.0.12</address></udpv4></locator>
          </initialPeersList>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>10.10.0.10</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
        </builtin>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>10.10.0.10</address></udpv4></locator>
        </defaultUnicastLocatorList>
      </rtps>
    </participant>
  </profiles>
</dds>
