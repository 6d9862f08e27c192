<?xml version="1.0" encoding="UTF-8"?>
<!-- pitsense, Fast DDS discovery-server variant: the CLIENT side, for every Fast DDS participant
     except the one running fastdds-discovery-server.xml. Discovery goes only to the server
     (10.10.0.11:11811, GUID prefix 44.53.00.5f.50.49.54.53.45.4e.53.45); user data flows
     directly between the participants, unicast, MTU-sized.
     SECURITY WARNING (docs/deployment.md): reachable from the site network; Debian's Fast DDS
     2.9.1 aborts on one malformed 84-byte RTPS datagram. Trusted, segmented networks only.
     Edit: 10.10.0.10 = this host's site address, 10.10.0.11 = the server host. -->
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
          <address>10.10.0.10</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="pitsense" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports><transport_id>pitsense_udp_ds</transport_id></userTransports>
        <sendSocketBufferSize>4194304</sendSocketBufferSize>
        <listenSocketBufferSize>4194304</listenSocketBufferSize>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.50.49.54.53.45.4e.53.45">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>10.10.0.11</address><port>11811</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
          </discovery_config>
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
