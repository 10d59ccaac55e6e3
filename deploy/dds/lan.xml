<?xml version="1.0" encoding="UTF-8"?>
<!-- A server and haptic stations on one LAN segment. Replace 192.0.2.10 (a documentation
     address) with the interface address of this host, and list the peers' addresses as initial
     peers (unicast discovery: no multicast). Select it explicitly with - -dds-profile; tests
     never use it. Untested here: this workplace has no LAN. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>udp_lan</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>192.0.2.10</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="virep">
      <rtps>
        <userTransports><transport_id>udp_lan</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>3</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
          <initialPeersList>
            <locator><udpv4><address>192.0.2.11</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
