<?xml version="1.0" encoding="UTF-8"?>
<!-- pitsense, Cyclone DDS, the containers of deploy/container/compose.yaml: the site profile
     (deploy/dds/cyclonedds-site.xml, whose comments say why each setting) with the compose
     services' names as peers, resolved by the compose network's DNS. Everything but <Peers>
     must stay equal to the site profile (tests/integration/container checks it). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces><NetworkInterface autodetermine="true" multicast="false"/></Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>1316B</MaxMessageSize>
      <FragmentSize>1204B</FragmentSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>31</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="timesync"/>
        <Peer address="pose"/>
        <Peer address="assembler"/>
        <Peer address="conditioner"/>
        <Peer address="recorder"/>
        <Peer address="gateway"/>
      </Peers>
    </Discovery>
    <Internal>
      <SocketReceiveBufferSize min="default" max="8MiB"/>
      <SocketSendBufferSize min="64KiB" max="4MiB"/>
      <GenerateKeyhash>true</GenerateKeyhash>
      <Watermarks><WhcHigh>32MB</WhcHigh></Watermarks>
    </Internal>
  </Domain>
</CycloneDDS>
