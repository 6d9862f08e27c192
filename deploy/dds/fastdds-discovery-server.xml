<?xml version="1.0" encoding="UTF-8"?>
<!-- pitsense, Fast DDS discovery-server variant: the SERVER side. Exactly one participant per
     site uses this file (e.g. pitsense-assembler on the perception PC, or eProsima's
     `fastdds discovery` tool where installed); every other Fast DDS participant uses
     fastdds-discovery-client.xml. No multicast, no peer lists: clients know only the server,
     the server relays discovery (useful when there are many hosts or multicast is blocked).
     Cyclone participants cannot take part (Cyclone has no discovery-server client): a site that
     mixes vendors uses the unicast site profiles instead.
     SECURITY WARNING (docs/deployment.md): reachable from the site network; Debian's Fast DDS
     2.9.1 aborts on one malformed 84-byte RTPS datagram. Trusted, segmented networks only.
     Edit: 10.10.0.11 = the server host's site address (whitelist, locators). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>pitsense_udp_ds</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <maxMessageSize>1472</maxMessageSize>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
          <address>10.10.0.11</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="pitsense" is_default_profile="true">
      <rtps>
        <!-- the server's GUID prefix: the clients name it -->
        <prefix>44.53.00.5f.50.49.54.53.45.4e.53.45</prefix>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports><transport_id>pitsense_udp_ds</transport_id></userTransports>
        <sendSocketBufferSize>4194304</sendSocketBufferSize>
        <listenSocketBufferSize>4194304</listenSocketBufferSize>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SERVER</discoveryProtocol>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>10.10.0.11</address><port>11811</port></udpv4></locator>
          </metatrafficUnicastLocatorList>
        </builtin>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>10.10.0.11</address></udpv4></locator>
        </defaultUnicastLocatorList>
      </rtps>
    </participant>
  </profiles>
</dds>
