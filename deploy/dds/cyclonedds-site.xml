<?xml version="1.0" encoding="UTF-8"?>
<!-- pitsense, Cyclone DDS, mine network (DESIGN §8, docs/deployment.md). The profile for every
     service whose traffic crosses hosts.
     - Multicast is often blocked on mine networks: discovery is unicast to the listed hosts.
       Replace the Peer addresses with the hosts that run pitsense services (list every host,
       this one included); set NetworkInterface to the site NIC if the host has more than one.
     - Lossy links: every datagram fits one Ethernet frame, so a lost frame costs one
       retransmitted fragment instead of a 14.7 kB IP-fragmented message (measured:
       tests/integration/multihost, 10 % frame loss). With DDS Security (docs/deployment.md §3)
       a message grows by up to 140 B after it is built (RTPS protection + data protection on a
       DATA_FRAG message: 1316 B -> 1456 B measured), so messages are built at 1316 B: with or
       without security every datagram stays <= 1456 B UDP payload + 28 B headers < MTU 1500.
     - 20 MB clouds: 4-8 MiB socket buffers (raise net.core.rmem_max/wmem_max to 8 MiB, see
       docs/deployment.md) and a writer history high watermark above one cloud.
     Replaces the built-in default of common/bus entirely. -->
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
        <Peer address="10.10.0.10"/>  <!-- e.g. sensor PC on the shovel -->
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
