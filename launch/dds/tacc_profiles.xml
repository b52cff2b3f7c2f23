<?xml version="1.0" encoding="UTF-8" ?>
<!--
  DDS profiles of the TACC emulator: the default, loopback-only configuration.
  Every participant the project starts in tests, CI, benchmarks and by default uses
  "tacc_participant" from this file: UDPv4 restricted to 127.0.0.1 and shared memory, builtin
  transports off, so nothing (discovery multicast included) leaves the loopback interface.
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
        <!-- 4 MiB (the kernel caps it at net.core.rmem_max): the channel's discovery server
             and uplink sockets take bursts from every agent at once; with the default 208 KiB
             100 agents started in 4.9-7.5 s (median 5.6-6.7), with 4 MiB in 3.6-4.7 s (median
             4.2), 6 launches each at load 17-27; one node of 100 still missed the 20 s
             discovery timeout in 1 of 6. -->
        <receiveBufferSize>4194304</receiveBufferSize>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
      <!-- Shared memory between the processes of one machine (agent/dds/shared_memory.hpp): the
           topics' samples go through it (no socket, no datagram), discovery stays on UDP
           loopback. The tools drop it with TACC_DDS_TRANSPORT=udp and always for multi-host
           runs; DDS Security encrypts what goes through it. Fast DDS keeps a
           segment and listening ports in /dev/shm per participant; a killed process leaves its
           files there, and tacc_launch removes the ones its run left (launch/process/dds_shm.hpp).
           2 MiB: a burst of experience samples or a policy fits without waiting for readers.
           A port queue of 4096 messages (default 512) and a port health check of 10 s (default
           1 s: a sender takes a port whose reader has not kept up for that long for dead): with
           the defaults 200 agent processes lost nodes in 4 of 14 launches on this loaded 2-core
           machine (load 11-52), with these 0 of 7 (load 22-60). -->
      <transport_descriptor>
        <transport_id>tacc_shm</transport_id>
        <type>SHM</type>
        <segment_size>2097152</segment_size>
        <port_queue_capacity>4096</port_queue_capacity>
        <healthy_check_timeout_ms>10000</healthy_check_timeout_ms>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="tacc_participant">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>tacc_shm</transport_id>
          <transport_id>tacc_udp_loopback</transport_id>
        </userTransports>
      </rtps>
    </participant>

  </profiles>
</dds>
