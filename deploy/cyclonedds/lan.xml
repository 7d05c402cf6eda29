<?xml version="1.0" encoding="UTF-8"?>
<!-- LAN config for a multi-host session. Unicast discovery only: no multicast traffic leaves the
     host. Cyclone expands ${NAME:-default} from the environment, so one file serves every host:
       HVSS_LAN_INTERFACE  the interface facing the other hosts (ip -br addr)
       HVSS_PEER_SERVER, HVSS_PEER_SEAT1, HVSS_PEER_SEAT2
                           every host of the session, including this one
     (or copy the file and write the values in). Use it by naming it explicitly:
       CYCLONEDDS_URI=file:///path/to/lan.xml HVSS_LAN_INTERFACE=enp3s0 ... hvss-server ...
     tests/hosts/hosts_test.cc runs it in network namespaces.                                 -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="${HVSS_LAN_INTERFACE:-enp3s0}"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <!-- Required without multicast: peers are probed at the ports of indices 0..Max. -->
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="${HVSS_PEER_SERVER:-192.168.10.11}"/>  <!-- server -->
        <Peer address="${HVSS_PEER_SEAT1:-192.168.10.21}"/>   <!-- seat 1 -->
        <Peer address="${HVSS_PEER_SEAT2:-192.168.10.22}"/>   <!-- seat 2 -->
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
