<?xml version="1.0" encoding="UTF-8" ?>
<!-- Eclipse Cyclone DDS's counterpart of loopback.xml (CYCLONEDDS_URI=file://.../this file, or
     dds_create_domain): the loopback interface only, no multicast, and discovery by unicast to
     127.0.0.1, where the participants of a domain sit on the well-known ports of their indices
     (the service, started first, is index 0). tests/cyclone/ and rmw_cyclonedds use it
     (docs/ros2.md). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
      <Peers>
        <Peer Address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
