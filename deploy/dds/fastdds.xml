<?xml version="1.0" encoding="UTF-8" ?>
<!-- coopnav's Fast DDS profile (selected as profile "coopnav_participant"; also the default
     profile when given through FASTRTPS_DEFAULT_PROFILES_FILE). Built into every binary as
     dds.fastdds_profiles=builtin; deploy/fleet passes a copy of this file with
     the participant range sized to the fleet (deploy/lib/fleetlib.py), so edits need no rebuild.
     Loopback only: UDPv4 on 127.0.0.1 (no shared-memory transport, so mixed fleets with
     Cyclone use the same data path), discovery by initial unicast peers on 127.0.0.1 for up
     to 400 participants per host (the default of 4 breaks fleets; DDS-NOTES; mutation_tries raised
     with it; they are how Fast finds Cyclone, which does no multicast here), plus Fast's SPDP
     multicast, which the whitelist keeps on lo. A fleet of Fast DDS processes only gets a copy
     without the initial peers (deploy/lib/fleetlib.py): multicast alone finds every Fast peer. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>coopnav_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <maxInitialPeersRange>400</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="coopnav_participant" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>coopnav_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <!-- Announce to every discovered Fast DDS participant with one multicast datagram
               (they all listen on the SPDP multicast locator) instead of one unicast datagram
               each: the default (true) made discovery O(N^2) datagrams every announcement;
               101 idle participants sent 7441 datagrams/s with it, 4108 without
               (tests/benchmark/discovery.py --hold). Cyclone peers announce no multicast
               locator here and still get unicast. -->
          <avoid_builtin_multicast>false</avoid_builtin_multicast>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>3</sec></leaseAnnouncement>
          </discovery_config>
          <initialPeersList>
            <locator>
              <udpv4><address>127.0.0.1</address></udpv4>
            </locator>
          </initialPeersList>
          <!-- Ports tried for a participant before it gives up; the default of 100 silently
               leaves the 101st participant on a host undiscovered (measured: exactly 100 of
               110 processes ever matched, no error logged). -->
          <mutation_tries>400</mutation_tries>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
