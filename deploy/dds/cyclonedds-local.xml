<?xml version="1.0" encoding="UTF-8"?>
<!-- pitsense, Cyclone DDS, one host (the built-in default of common/bus, spelled out).
     Loopback only, unicast discovery to 127.0.0.1 (participant indices 0..31), large-sample
     settings. Use: - -dds-xml deploy/dds/cyclonedds-local.xml (or CYCLONEDDS_URI). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces><NetworkInterface address="127.0.0.1" multicast="false"/></Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65000B</MaxMessageSize>
      <!-- loopback MTU is 64 KiB: big fragments, far fewer datagrams for a 20 MB cloud -->
      <FragmentSize>60000B</FragmentSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>31</MaxAutoParticipantIndex>
      <Peers><Peer address="127.0.0.1"/></Peers>
    </Discovery>
    <Internal>
      <!-- needs net.core.rmem_max >= 4 MiB, see common/bus/README.md -->
      <SocketReceiveBufferSize min="default" max="4MiB"/>
      <SocketSendBufferSize min="64KiB" max="4MiB"/>
      <!-- keyed disposes reach the right instance in Fast DDS only with a keyhash -->
      <GenerateKeyhash>true</GenerateKeyhash>
      <Watermarks><WhcHigh>32MB</WhcHigh></Watermarks>
    </Internal>
  </Domain>
</CycloneDDS>
