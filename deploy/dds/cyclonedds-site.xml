<?xml version="1.0" encoding="UTF-8"?>
<!-- pitsense, Cyclone DDS, mine network (DESIGN §8): multicast is often blocked, so discovery
     is unicast to the listed hosts. Replace the Peer addresses with the hosts that run pitsense
     services; set NetworkInterface to the site NIC if the host has more than one.
     Replaces the built-in default of common/bus entirely. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces><NetworkInterface autodetermine="true" multicast="false"/></Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65000B</MaxMessageSize>
      <!-- Ethernet MTU 1500: keep fragments below it (no IP fragmentation across switches) -->
      <FragmentSize>1344B</FragmentSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>31</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
        <Peer address="10.10.0.11"/>  <!-- e.g. shovel perception PC -->
        <Peer address="10.10.0.12"/>  <!-- e.g. operator station -->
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
