<?xml version="1.0" encoding="UTF-8"?>
<!-- Example LAN config for a multi-host session: copy, then edit the interface name and the peer
     addresses (every host of the session, including this one). Unicast discovery only: no
     multicast traffic leaves the host. Use it by naming it explicitly:
       CYCLONEDDS_URI=file:///path/to/lan.xml hvss-server ...                                  -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <!-- The interface facing the other hosts (ip -br addr). -->
        <NetworkInterface name="enp3s0"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <!-- Required without multicast: peers are probed at the ports of indices 0..Max. -->
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="192.168.10.11"/>  <!-- server -->
        <Peer address="192.168.10.21"/>  <!-- seat 1 -->
        <Peer address="192.168.10.22"/>  <!-- seat 2 -->
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
