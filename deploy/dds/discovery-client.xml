<?xml version="1.0" encoding="UTF-8"?>
<!-- Routed networks: every participant is a client of a Fast DDS discovery server
     (`fastdds discovery -i 0 -l 192.0.2.1 -p 11811`), which replaces multicast discovery.
     Replace 192.0.2.1 with the server's address. Select it explicitly with - -dds-profile.
     Untested here (dds-practice.md §6). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="virep">
      <rtps>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <!-- prefix: the GUID prefix of `fastdds discovery -i 0` (not an address) -->
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>192.0.2.1</address><port>11811</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
            <leaseDuration><sec>3</sec></leaseDuration>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
