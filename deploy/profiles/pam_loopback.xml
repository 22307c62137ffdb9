<?xml version="1.0" encoding="UTF-8" ?>
<!--
  pam-ilc DDS profiles. Every process and test loads this file and asks for profiles by name.
  Nothing here sends to any address but loopback: UDP bound to 127.0.0.1 only (no shared memory:
  see the default participant), discovery by unicast to 127.0.0.1 (no multicast locators, no
  multicast peers).
  A multi-host set-up needs another file (a discovery server), not an edit of this one.

  QoS choices that hold for every topic below:
  - Deadline: not set. In lockstep the plant's watchdog (plant.watchdog) is the per-sample
    deadline, with a safe output behind it; a DDS deadline would also fire in the idle gaps
    between iterations and while a trial waits for memory.
  - Liveliness: AUTOMATIC (the default), asserted by the participant, whose lease is 3 s (below):
    a killed process is noticed by its peers within 3 s, and pam-monitor reports a service whose
    health messages stop ("silent for ... s").
  - Ownership, partitions, security: not used; the rig's name is in each topic name.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <!-- Shared memory (used by pam_loopback_shm only, see the default participant). 8 MiB segments hold the
           per-sample history plus a burst of 32 KiB profile chunks. -->
      <transport_descriptor>
        <transport_id>pam_shm</transport_id>
        <type>SHM</type>
        <segment_size>8388608</segment_size>
      </transport_descriptor>
      <!-- UDP, but only on the loopback interface: sockets are bound to 127.0.0.1. 4 MiB socket
           buffers (Debian's net.core.rmem_max) so a burst of profile chunks is not dropped. -->
      <transport_descriptor>
        <transport_id>pam_udp_lo</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <!-- Initial peers: the discovery ports of participant ids 0..31 on 127.0.0.1 (Fast DDS's
             default is 0..3, so two participants both past the fourth never found each other). -->
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <!-- The default participant: UDP on loopback only. Shared memory is not used: with Fast DDS 2.9
         a process killed in the middle of a shared-memory receive leaves a port lock behind on
         which its writers' process aborts ("Interprocess mutex timeout"); a killed monitor took
         the controller down that way (Distributed.monitor_restart), and a user's dashboard could
         do the same to the plant. UDP on loopback was not slower here (tests/README.md: Performance). The
         pam_shm descriptor stays for a comparison (participant profile pam_loopback_shm). -->
    <participant profile_name="pam_loopback" is_default_profile="true">
      <rtps>
        <name>pam</name>
        <userTransports>
          <transport_id>pam_udp_lo</transport_id>
        </userTransports>
        <!-- The built-in transports would open UDP on every interface: off. -->
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <!-- Discovery traffic only by unicast on loopback. Giving this list (and no multicast
               list) keeps Fast DDS from adding its default multicast locator 239.255.0.1. -->
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <!-- Announce to the participants of this host only (ports of participant ids 0..31). -->
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
          <!-- Types for generic subscribers travel as TypeObjects in the discovery data (set in code,
               bus::announce_type_object); no TypeLookup service: its TypeInformation is what Cyclone
               DDS 0.10 rejects from Fast DDS 2.9 (services/README.md, "Subscribing a dashboard": types without our headers). -->
          <!-- A dead process is noticed within 3 s; announcements every second. -->
          <discovery_config>
            <leaseDuration><sec>3</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
        <!-- Up to 32 participants on one host (services, tools, tests). -->
        <participantID>-1</participantID>
      </rtps>
    </participant>

    <!-- The same with shared memory too (SHM + UDP on loopback), for a comparison only: see the
         default's comment for why the services do not use it. -->
    <participant profile_name="pam_loopback_shm">
      <rtps>
        <name>pam</name>
        <userTransports>
          <transport_id>pam_shm</transport_id>
          <transport_id>pam_udp_lo</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
          <discovery_config>
            <leaseDuration><sec>3</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!-- Per-sample topics (plant/state, valve/command): every sample matters in lockstep, so
         reliable; only the newest few are worth keeping (KEEP_LAST 16: a writer never blocks on a
         slow reader); volatile: a sample of a past iteration means nothing to a late joiner.
         Data-sharing off, and the code gives these readers a UDP locator on 127.0.0.1 only
         (bus::Transport::UdpLoopback): a process killed while it held a shared-memory port lock
         made its peer abort ("Interprocess mutex timeout", Fast DDS 2.9), and the plant must
         outlive a dead controller to apply the safe output. UDP on loopback was also faster here
         (246 vs 284 us per round trip). -->
    <data_writer profile_name="per_sample">
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>10000000</nanosec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <!-- A sample lost on the way (a lossy network between hosts, issue 15: 1 % loss) is sent again
           after the next heartbeat: every 20 ms, not Fast DDS's 3 s, which is far past the plant's 0.5 s watchdog. -->
      <times><heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod></times>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="per_sample">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- The loop's two readers in real time (plant.clock realtime): pam-plant's of valve/command and
         pam-controller's of plant/loop_state, best effort. A resent command or state would come a
         heartbeat (20 ms) later, dozens of periods past its tick, and be dropped as stale; and a reliable
         reader restarts its writer's liveliness timer on Fast DDS's event thread for every sample it
         takes, a second thread woken per sample on the loop's CPU. At 0.2 ms (5 iterations, security
         on, 2026-12-25, AMD EPYC VM) the hop's median 96 -> 54-57 us, p99 205 -> 118-122 us, late
         0.38 -> 0.11-0.12 %, safe events 1 -> 0 (tests/README.md, "Real time"). The writers stay
         reliable: the recorder, the topic tools and dashboards (reliable readers) still match them,
         and a best-effort reader matches a reliable writer. Lockstep keeps per_sample (every sample). -->
    <data_reader profile_name="per_sample_realtime">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- Telemetry (controller/telemetry, batches of 100 samples): a dashboard's stream. Reliable, KEEP_LAST 1000 (10 s at 0.1 ms)
         history so the monitor sees every sample in normal operation, yet a slow or dead reader
         can never block the control loop (old samples are overwritten, never waited for). -->
    <data_writer profile_name="telemetry">
      <qos>
        <!-- No data-sharing (shared memory) either: the same killed-reader lock. -->
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>1000000</nanosec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>ASYNCHRONOUS</kind></publishMode>
      </qos>
      <!-- Lost telemetry batches: sent again within about 200 ms. -->
      <times><heartbeatPeriod><sec>0</sec><nanosec>200000000</nanosec></heartbeatPeriod></times>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1000</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="telemetry">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1000</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- State that a late joiner must see (trial/status, trial/command, memory/status,
         controller/metrics): reliable, transient-local, the last few kept. -->
    <data_writer profile_name="latched">
      <qos>
        <!-- No data-sharing (shared memory) either: the same killed-reader lock. -->
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <!-- Lost status updates: sent again within about 200 ms. -->
      <times><heartbeatPeriod><sec>0</sec><nanosec>200000000</nanosec></heartbeatPeriod></times>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1000</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="latched">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1000</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- Requests, replies, health: reliable, volatile (a stale request must not be replayed). -->
    <data_writer profile_name="request">
      <qos>
        <!-- No data-sharing (shared memory) either: the same killed-reader lock. -->
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <!-- Requests and replies lost on the way: sent again within about 100 ms (Fast DDS's default 3 s). -->
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos></topic>
    </data_writer>
    <data_reader profile_name="request">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos></topic>
    </data_reader>

    <!-- Profile chunks (memory/upload, memory/download): a whole iteration is up to ~1000
         chunks of 32 KiB; reliable and KEEP_ALL so none is overwritten before it is acknowledged;
         at most 256 chunks in flight. A write into a full history waits at most 20 ms, then the
         sender tries again (wire::send_profile: 500 times per chunk, about 15 s at most) and the
         transfer fails and is retried, a bounded number of times: nothing blocks for long inside
         Fast DDS (a writer blocked for seconds deadlocked in 2.9.1 when a stuck reader went away).
         The endpoints of this profile are in the partition "pam.transfer" (common/bus): a reader of
         the default partition, such as a dashboard that subscribes to every topic and stops reading,
         does not match them and cannot hold an upload up (tests/integration/stuck_reader.sh).
         Data-sharing off and the readers on UDP loopback (in code), for the same reason as the
         per-sample topics: with data-sharing, an upload after a controller restart stalled for good
         (126 of 135 chunks arrived, the writer then blocked on every retry). -->
    <data_writer profile_name="chunks">
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>20000000</nanosec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos><max_samples>256</max_samples></resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
      <!-- Heartbeats every 50 ms (default 3 s): the controller waits for every chunk to be
           acknowledged before it asks to commit, and acknowledgments answer heartbeats. -->
      <times><heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod></times>
    </data_writer>
    <data_reader profile_name="chunks">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos><max_samples>256</max_samples></resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
