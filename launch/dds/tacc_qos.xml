<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Endpoint QoS of the TACC emulator, loaded by every process whatever participant profile it
  uses (tacc_profiles.xml by default, or the file given with the profile flag).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- Uplink and Downlink: one sample per node per frame; the frame barrier bounds what is
         outstanding, the depth covers a realtime node that falls a few frames behind. -->
    <data_writer profile_name="tacc_frame_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>65536</max_samples>
          <max_instances>1024</max_instances>
          <max_samples_per_instance>64</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <!-- Data sharing (on by default between local processes) keeps segments in /dev/shm
             that a killed process never removes. Fast DDS 2.9 refuses it on keyed types
             (Uplink, Downlink); registered unkeyed they ran 0.87x frames/s at 30 processes
             (README, What was measured). -->
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <!-- A lost sample is repaired at the writer's next heartbeat: Fast DDS's default period of
           3 s would stall the frame barrier (measured: the last uplink of an episode lost
           under a burst of experience samples held the trainer 3 s). -->
      <!-- nackSupressionDuration: Fast DDS arms a timer per matched reader for every sample sent
           and, with the default of 0, wakes its timed-event thread once per sample to let the
           reader ask for it again; with 20 ms one wake covers every sample sent to that reader
           in the next 20 ms. Measured at 30 agent processes: 95-110 voluntary context switches
           per frame in the frame loop with 0, 65-87 with 20 ms (the agents' timed-event threads
           28-31 -> 4.5-11 per frame), 1.14x frames/s (median of 16 pairs); the same messages go
           on the wire. A sample still under way (until that timer fires) calls for no heartbeat
           yet, and a NACK for it is ignored, so a lost sample is repaired at most 20 ms later than before:
           by the heartbeat after it (50 ms), the reader's answer (5 ms) and the writer's (5 ms),
           60 ms at worst before, 80 ms now (measured with dropped samples: 48.9 and 71.3 ms). -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod>
        <nackSupressionDuration><sec>0</sec><nanosec>20000000</nanosec></nackSupressionDuration>
      </times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="tacc_frame_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
        <!-- max_instances: the default of 10 silently loses the samples of the 11th node. -->
        <resourceLimitsQos>
          <max_samples>65536</max_samples>
          <max_instances>1024</max_instances>
          <max_samples_per_instance>64</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <!-- Data sharing: off, as for the writer. -->
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>

    <!-- Episode control and heartbeats: the latest value, also for late joiners. -->
    <data_writer profile_name="tacc_state_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>1024</max_samples>
          <max_instances>1024</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_writer>
    <!-- The reader keeps more than the latest sample of an instance: writers of other runs on
         the domain (an agent waiting for its own channel) write the same instances (node j's
         heartbeat), and with a depth of 1 such a sample took the place of node j's hello or
         ready before the channel took it: node j "never connected" (seen in CI, reproduced
         with a stale agent of another run in 1 of 6 launches). The agents also repeat them. -->
    <data_reader profile_name="tacc_state_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>16384</max_samples>
          <max_instances>1024</max_instances>
          <max_samples_per_instance>16</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>
    <!-- Policy weights: the latest version for every reader, also one that joins late. -->
    <data_writer profile_name="tacc_weights_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="tacc_weights_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>

    <!-- Experience: nothing may be lost or overwritten. KEEP_ALL on both ends: a writer whose
         reader falls behind blocks (up to max_blocking_time) instead of dropping; the per-node
         sequence numbers let the trainer count anything that still goes missing. A writer
         carries one node (one instance); the reader's limits must hold max_instances times
         max_samples_per_instance, and bound what a flood can pile up (2 Mi samples): training
         over DDS takes swarms of up to 256 agents and 8192 decisions per agent between two
         collections; beyond that samples are refused and the trainer counts them as gaps. -->
    <data_writer profile_name="tacc_experience_writer">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>8192</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>8192</max_samples_per_instance>
          <allocated_samples>256</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>10</sec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <!-- A lost sample is repaired at the writer's next heartbeat: Fast DDS's default period of
           3 s would stall the frame barrier (measured: the last uplink of an episode lost
           under a burst of experience samples held the trainer 3 s). -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod>
      </times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="tacc_experience_reader">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>2097152</max_samples>
          <max_instances>256</max_instances>
          <max_samples_per_instance>8192</max_samples_per_instance>
          <allocated_samples>1024</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
