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
    <!-- Reliable writers' periodic heartbeats every 500 ms, not 100 ms: with unicast discovery
         each is one datagram per matched reader, and at 101 participants the builtin writers'
         heartbeats overflowed the receive buffers (900 k drops) until the last participant
         matched 76 s after the start; 500 ms: 17 s, 67 k drops; 1 s was no better
         (tests/benchmark/discovery.py, docs/PERFORMANCE.md session 35). -->
    <Internal>
      <HeartbeatInterval minsched="200ms">500ms</HeartbeatInterval>
    </Internal>
  </Domain>
</CycloneDDS>
