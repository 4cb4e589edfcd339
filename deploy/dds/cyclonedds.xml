<?xml version="1.0" encoding="UTF-8" ?>
<!-- coopnav's Cyclone DDS configuration. Built into every binary as
     dds.cyclonedds_uri=builtin; deploy/fleet passes file:// a copy of this file with the
     participant index range sized to the fleet, so edits need no rebuild. Loopback only and unicast only: `lo` here has no MULTICAST flag, where Cyclone
     falls back to at most 9 automatic participant indices (DDS-NOTES), so the index range is
     raised to 400 and 127.0.0.1 is the peer. These unicast discovery ports are the RTPS
     well-known ones Fast DDS's initial peers probe too, so mixed fleets discover each other. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>400</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
