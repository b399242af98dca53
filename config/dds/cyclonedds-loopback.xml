<?xml version="1.0" encoding="UTF-8"?>
<!-- netpen's default Cyclone DDS configuration for `--ros2` (docs/dds.md): everything stays on this
     machine. The participant binds to the loopback interface only and never sends multicast;
     discovery (SPDP) goes by unicast to 127.0.0.1, to the ports of participant indices
     0..MaxAutoParticipantIndex, so up to that many DDS processes on this host find each other.
     A ROS 2 node on the same host and domain finds netpen when it uses the same kind of
     configuration (CYCLONEDDS_URI=file://.../cyclonedds-loopback.xml with rmw_cyclonedds_cpp, or
     a Fast DDS profile with a UDPv4 transport on 127.0.0.1 and initial peer 127.0.0.1).
     To use your own network, set CYCLONEDDS_URI yourself or pass `--dds-config FILE`. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
