<?xml version="1.0" encoding="UTF-8" ?>
<!--
  pam-ilc on several hosts: the participant profiles of the control host (pam-controller and pam-memory, the learned store).
  Loaded after deploy/profiles/pam_loopback.xml, which keeps every topic's QoS:
    PAM_DDS_PROFILES=deploy/profiles/pam_loopback.xml:deploy/profiles/pam_lan_control.xml
  (pamctl up with the role control sets it, and PAM_DDS_PARTICIPANT to one of the two profiles below).

  What this file does not hold are the addresses: pam-ilc fills them in from this host's own
  address (PAM_DDS_ADDRESS, pamctl option address) and either its peers (PAM_DDS_PEERS, option peers) or
  the discovery servers (PAM_DDS_SERVERS, option servers); common/bus/network.cpp. With them:
  - UDPv4 only, its sockets bound to PAM_DDS_ADDRESS (no shared memory, no other interface);
  - discovery and user traffic announced at PAM_DDS_ADDRESS only, never multicast (no multicast
    locator is given, so Fast DDS does not add 239.255.0.1);
  - pam_lan_control: SIMPLE discovery by unicast to each peer and to this host (ports of participant
    ids 0..15 on each: maxInitialPeersRange below), and DDS Security across hosts as on one (one keystore per host: pamctl keys
    export, role control);
  - pam_lan_control_ds: a CLIENT of the discovery servers (fast-discovery-server, pamctl server),
    tried in the order given. Fast DDS 2.9.1 has no secure discovery server (2.10 has), so this mode
    runs with security.enabled: false: it is unsecured.
  A dashboard of your own that is not pam-ilc (another Fast DDS program) cannot take those variables:
  copy this file, put its address in the transport's interfaceWhiteList and metatrafficUnicastLocatorList
  and the rig's and the control host's addresses in initialPeersList (deploy/README.md).
  Ports to open between the hosts, UDP, domain D: 7400 + 250 D + 10 ... + 199 (discovery
  + 10 + 2 P and user data + 11 + 2 P of participant id P; the per-sample readers' own ports + 100
  ... + 199); for domain 0, 7410-7599. And the discovery servers' ports (11811) in mode (b).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>pam_udp_lan_control</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <!-- Announcements go to participant ids 0..15 of each peer host. Each id costs one message per
             peer per second (tests/bench/multi_rig_bench.sh: discovery traffic, 32 ids about twice
             16's); two participants that are both past the 16th of their own hosts never find each
             other: raise it, or use the discovery servers (the _ds profile), for more. -->
        <maxInitialPeersRange>16</maxInitialPeersRange>
        <!-- interfaceWhiteList: PAM_DDS_ADDRESS, set by pam-ilc. -->
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="pam_lan_control">
      <rtps>
        <name>pam_control</name>
        <userTransports><transport_id>pam_udp_lan_control</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SIMPLE</discoveryProtocol>
            <leaseDuration><sec>3</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
          <!-- metatrafficUnicastLocatorList and initialPeersList: PAM_DDS_ADDRESS and PAM_DDS_PEERS. -->
        </builtin>
        <participantID>-1</participantID>
      </rtps>
    </participant>

    <participant profile_name="pam_lan_control_ds">
      <rtps>
        <name>pam_control</name>
        <userTransports><transport_id>pam_udp_lan_control</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <leaseDuration><sec>3</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
            <!-- A client pings the servers it has not heard from every 0.5 s. -->
            <clientAnnouncementPeriod><nanosec>500000000</nanosec></clientAnnouncementPeriod>
          </discovery_config>
          <!-- discoveryServersList: PAM_DDS_SERVERS. -->
        </builtin>
        <participantID>-1</participantID>
      </rtps>
    </participant>
  </profiles>
</dds>
