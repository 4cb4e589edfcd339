<?xml version="1.0" encoding="UTF-8" ?>
<!-- coopnav's Fast DDS profile (selected as profile "coopnav_participant"; also the default
     profile when given through FASTRTPS_DEFAULT_PROFILES_FILE). Built into every binary as
     dds.fastdds_profiles=builtin; deploy/fleet passes a copy of this file with
     the participant range sized to the fleet (deploy/lib/fleetlib.py), so edits need no rebuild.
     Loopback only: UDPv4 on 127.0.0.1 (no shared-memory transport, so mixed fleets with
     Cyclone use the same data path), discovery by initial unicast peers on 127.0.0.1 for up
     to 400 participants per host (the default of 4 breaks fleets; DDS-NOTES; mutation_tries raised
     with it), plus Fast's
     SPDP multicast, which the whitelist keeps on lo. -->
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
