<?xml version="1.0" encoding="UTF-8" ?>
<!--
  DDS profiles of the TACC emulator: the default, loopback-only configuration.
  Every participant the project starts in tests, CI, benchmarks and by default uses
  "tacc_participant" from this file: UDPv4 restricted to 127.0.0.1, builtin transports off, so
  nothing (discovery multicast included) leaves the loopback interface.
  Multi-host runs pass another file with the profile flag that defines "tacc_participant" for their
  network (see launch/dds/remote_example.xml). Endpoint QoS lives in tacc_qos.xml, always loaded.
  Discovery: with this file the tools make the channel a discovery server on 127.0.0.1 and every
  other participant its client (agent/dds/discovery.hpp: no multicast at all, O(N) discovery);
  a file of the user's keeps the discovery it describes.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>tacc_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="tacc_participant">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>tacc_udp_loopback</transport_id>
        </userTransports>
      </rtps>
    </participant>

  </profiles>
</dds>
