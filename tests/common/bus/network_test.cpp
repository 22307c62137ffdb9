// The LAN participant profiles (deploy/profiles/pam_lan_*.xml) and how pam-ilc fills in their
// addresses (common/bus/network.cpp): checked values, the QoS they make, and two participants
// that talk through a LAN profile bound to 127.0.0.1 (loopback: this test sends nowhere else).
#include "bus/network.hpp"

#include <gtest/gtest.h>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <chrono>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <thread>

#include "bus/dds_context.hpp"
#include "bus/topics.hpp"
#include "pam_plantPubSubTypes.h"

using namespace pam;
namespace rtps = eprosima::fastrtps::rtps;
using eprosima::fastdds::rtps::UDPv4TransportDescriptor;

namespace {

const std::string kDir = PAM_PROFILES_DIR;

std::string throws(const std::function<void()>& f) {
  try {
    f();
  } catch (const bus::DdsError& e) {
    return e.what();
  }
  return "";
}

bus::fdds::DomainParticipantQos lan_qos(const std::string& role, const std::string& profile) {
  auto* factory = bus::fdds::DomainParticipantFactory::get_instance();
  EXPECT_EQ(factory->load_XML_profiles_file(kDir + "/pam_lan_" + role + ".xml"), ReturnCode_t::RETCODE_OK);
  bus::fdds::DomainParticipantQos qos;
  EXPECT_EQ(factory->get_participant_qos_from_profile(profile, qos), ReturnCode_t::RETCODE_OK) << profile;
  return qos;
}

std::shared_ptr<UDPv4TransportDescriptor> udp_of(const bus::fdds::DomainParticipantQos& qos) {
  for (const auto& t : qos.transport().user_transports)
    if (auto u = std::dynamic_pointer_cast<UDPv4TransportDescriptor>(t)) return u;
  return nullptr;
}

}  // namespace

TEST(Network, AddressListsAreCheckedAndNamed) {
  EXPECT_EQ(bus::parse_addresses(" 192.0.2.1, 192.0.2.2 ", "PAM_DDS_PEERS"),
            (std::vector<std::string>{"192.0.2.1", "192.0.2.2"}));
  EXPECT_TRUE(bus::parse_addresses("", "PAM_DDS_PEERS").empty());
  EXPECT_NE(
      throws([] { bus::parse_addresses("192.0.2", "PAM_DDS_PEERS"); }).find("PAM_DDS_PEERS: '192.0.2' is not an IPv4"),
      std::string::npos);
  EXPECT_NE(throws([] { bus::parse_addresses("rig-pc", "X"); }).find("not an IPv4"), std::string::npos);
  for (const char* bad : {"0.0.0.0", "239.255.0.1", "255.255.255.255"})
    EXPECT_NE(throws([&] { bus::parse_addresses(bad, "X"); }).find("not a unicast address"), std::string::npos) << bad;
  EXPECT_NE(throws([] { bus::parse_addresses("192.0.2.1,,192.0.2.2", "X"); }).find("'' is not"), std::string::npos);
}

TEST(Network, ServerListsNeedAPortInRange) {
  EXPECT_EQ(bus::parse_servers("192.0.2.2:11811;192.0.2.1:11812", "S"),
            (std::vector<std::string>{"192.0.2.2:11811", "192.0.2.1:11812"}));
  EXPECT_NE(throws([] { bus::parse_servers("192.0.2.2", "S"); }).find("has no port"), std::string::npos);
  for (const char* bad : {"192.0.2.2:0", "192.0.2.2:65536", "192.0.2.2:x", "192.0.2.2:"})
    EXPECT_NE(throws([&] { bus::parse_servers(bad, "S"); }).find("[1, 65535]"), std::string::npos) << bad;
}

TEST(Network, TheLoopbackProfileTakesNoAddresses) {
  bus::fdds::DomainParticipantQos qos;
  EXPECT_EQ(throws([&] { bus::apply_network("pam_loopback", {}, qos); }), "");
  bus::NetworkOptions n;
  n.address = "192.0.2.1";
  EXPECT_NE(throws([&] { bus::apply_network("pam_loopback", n, qos); }).find("loopback only"), std::string::npos);
}

TEST(Network, SimpleDiscoveryGoesToThePeersAndThisHostOnly) {
  auto qos = lan_qos("rig", "pam_lan_rig");
  bus::NetworkOptions n;
  EXPECT_NE(throws([&] { bus::apply_network("pam_lan_rig", n, qos); }).find("PAM_DDS_ADDRESS"), std::string::npos);
  n.address = "192.0.2.1";
  EXPECT_NE(throws([&] { bus::apply_network("pam_lan_rig", n, qos); }).find("PAM_DDS_PEERS"), std::string::npos);
  n.peers = {"192.0.2.2", "192.0.2.3", "192.0.2.1"};
  ASSERT_EQ(throws([&] { bus::apply_network("pam_lan_rig", n, qos); }), "");
  const auto& b = qos.wire_protocol().builtin;
  EXPECT_EQ(b.discovery_config.discoveryProtocol, rtps::DiscoveryProtocol::SIMPLE);
  ASSERT_EQ(b.initialPeersList.size(), 3u);  // each peer once (this host was in the list already)
  std::vector<std::string> peers;
  for (const auto& l : b.initialPeersList) peers.push_back(rtps::IPLocator::ip_to_string(l));
  EXPECT_EQ(peers, (std::vector<std::string>{"192.0.2.2", "192.0.2.3", "192.0.2.1"}));
  ASSERT_EQ(b.metatrafficUnicastLocatorList.size(), 1u);
  EXPECT_EQ(rtps::IPLocator::ip_to_string(*b.metatrafficUnicastLocatorList.begin()), "192.0.2.1");
  EXPECT_TRUE(b.metatrafficMulticastLocatorList.empty());
  EXPECT_TRUE(qos.wire_protocol().default_multicast_locator_list.empty());
  ASSERT_EQ(qos.wire_protocol().default_unicast_locator_list.size(), 1u);
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  auto udp = udp_of(qos);
  ASSERT_TRUE(udp);
  EXPECT_EQ(udp->interfaceWhiteList, (std::vector<std::string>{"192.0.2.1"}));
  EXPECT_EQ(udp->maxInitialPeersRange, 16u);
  // The profile as loaded is left alone (other participants of the process start from it).
  auto again = lan_qos("rig", "pam_lan_rig");
  ASSERT_TRUE(udp_of(again));
  EXPECT_TRUE(udp_of(again)->interfaceWhiteList.empty());
  // Servers given to a SIMPLE profile: refused, naming the _ds profile.
  n.servers = {"192.0.2.2:11811"};
  auto q3 = lan_qos("rig", "pam_lan_rig");
  EXPECT_NE(throws([&] { bus::apply_network("pam_lan_rig", n, q3); }).find("_ds profile"), std::string::npos);
}

TEST(Network, DiscoveryServerClientsKnowEveryServerById) {
  auto qos = lan_qos("control", "pam_lan_control_ds");
  bus::NetworkOptions n;
  n.address = "192.0.2.2";
  EXPECT_NE(throws([&] { bus::apply_network("pam_lan_control_ds", n, qos); }).find("PAM_DDS_SERVERS"),
            std::string::npos);
  n.servers = {"192.0.2.2:11811", "192.0.2.1:11812"};
  ASSERT_EQ(throws([&] { bus::apply_network("pam_lan_control_ds", n, qos); }), "");
  const auto& b = qos.wire_protocol().builtin;
  EXPECT_EQ(b.discovery_config.discoveryProtocol, rtps::DiscoveryProtocol::CLIENT);
  ASSERT_EQ(b.discovery_config.m_DiscoveryServers.size(), 2u);
  auto it = b.discovery_config.m_DiscoveryServers.begin();
  EXPECT_EQ(it->guidPrefix.value[2], 0);  // 44.53.<id>.5f...: fast-discovery-server -i 0
  EXPECT_EQ(it->metatrafficUnicastLocatorList.begin()->port, 11811u);
  ++it;
  EXPECT_EQ(it->guidPrefix.value[2], 1);  // -i 1
  EXPECT_EQ(rtps::IPLocator::ip_to_string(*it->metatrafficUnicastLocatorList.begin()), "192.0.2.1");
  EXPECT_EQ(it->metatrafficUnicastLocatorList.begin()->port, 11812u);
  EXPECT_TRUE(b.initialPeersList.empty());
  auto d = lan_qos("dashboard", "pam_lan_dashboard_ds");
  n.address = "192.0.2.3";
  ASSERT_EQ(throws([&] { bus::apply_network("pam_lan_dashboard_ds", n, d); }), "");
  EXPECT_EQ(d.wire_protocol().builtin.discovery_config.discoveryProtocol, rtps::DiscoveryProtocol::SUPER_CLIENT);
}

TEST(Network, TwoParticipantsOfTheLanProfilesTalk) {
  // The rig and the control profile, both on 127.0.0.1 (as two hosts would be on their own addresses).
  bus::DdsOptions a, b;
  a.profiles_file = b.profiles_file =
      kDir + "/pam_loopback.xml:" + kDir + "/pam_lan_rig.xml:" + kDir + "/pam_lan_control.xml";
  a.participant_profile = "pam_lan_rig";
  b.participant_profile = "pam_lan_control";
  a.domain = b.domain = 110;
  a.network.address = b.network.address = "127.0.0.1";
  a.network.peers = b.network.peers = {"127.0.0.1"};
  bus::DdsContext pa(a, "lan-rig");
  bus::DdsContext pb(b, "lan-control");
  auto w = pa.writer<msg::PlantStatePubSubType>(bus::topic::plant_state(), "lan-test");
  // A per-sample reader with a port of its own: one of the domain's known range (a firewall lets it through).
  auto r = pb.reader<msg::PlantStatePubSubType>(bus::topic::plant_state(), "lan-test", bus::Transport::OwnPort);
  const auto& locs = r.get()->get_qos().endpoint().unicast_locator_list;
  ASSERT_EQ(locs.size(), 1u);
  EXPECT_EQ(rtps::IPLocator::ip_to_string(*locs.begin()), "127.0.0.1");
  EXPECT_GE(locs.begin()->port, 7400u + 250u * 110u + 100u);
  EXPECT_LE(locs.begin()->port, 7400u + 250u * 110u + 199u);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (w.matched() == 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(w.matched(), 1u);
  msg::PlantState s;
  s.iteration(5);
  s.sample(7);
  ASSERT_TRUE(w.write(s));
  msg::PlantState got;
  bool ok = false;
  while (!ok && std::chrono::steady_clock::now() < deadline) {
    ok = r.take(got);
    if (!ok) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(ok);
  EXPECT_EQ(got.iteration(), 5u);
  EXPECT_EQ(got.sample(), 7u);
}

TEST(Network, OwnPortsOfADomainLieAboveItsParticipantsPorts) {
  EXPECT_EQ(bus::own_port_range(0), (std::pair<std::uint32_t, std::uint32_t>{7500, 7599}));
  EXPECT_EQ(bus::own_port_range(2), (std::pair<std::uint32_t, std::uint32_t>{8000, 8099}));
  EXPECT_EQ(bus::own_port_range(232), (std::pair<std::uint32_t, std::uint32_t>{65500, 65535}));  // kept below 65536
  // Above the user-data port of participant id 44 (7400 + 11 + 2 * 44 = 7499), below the next domain's.
  EXPECT_GT(bus::own_port_range(0).first, 7400u + 11u + 2u * 44u);
  EXPECT_LT(bus::own_port_range(0).second, 7400u + 250u);
}

TEST(Network, AProfilesListWithAMissingFileIsRefusedByName) {
  bus::DdsOptions o;
  o.profiles_file = kDir + "/pam_loopback.xml:/nonexistent/pam_lan_rig.xml";
  o.domain = 110;
  EXPECT_NE(throws([&] { bus::DdsContext c(o, "x"); }).find("/nonexistent/pam_lan_rig.xml"), std::string::npos);
  EXPECT_NE(throws([] { bus::profile_files("::"); }).find("no DDS profiles file"), std::string::npos);
  EXPECT_EQ(bus::profile_files("a.xml:b.xml"), (std::vector<std::string>{"a.xml", "b.xml"}));
}

TEST(Network, TheAddressMustBeOneOfThisHosts) {
  EXPECT_EQ(throws([] { bus::check_local_address("127.0.0.1"); }), "");
  // 192.0.2.77 (TEST-NET-1) is no interface's here: Fast DDS would run deaf on a placeholder address.
  EXPECT_NE(throws([] { bus::check_local_address("192.0.2.77"); }).find("not an address of this host"),
            std::string::npos);
  bus::DdsOptions o;
  o.profiles_file = kDir + "/pam_loopback.xml:" + kDir + "/pam_lan_rig.xml";
  o.participant_profile = "pam_lan_rig";
  o.domain = 110;
  o.network.address = "192.0.2.77";
  o.network.peers = {"192.0.2.78"};
  EXPECT_NE(throws([&] { bus::check_participant(o); }).find("192.0.2.77' is not an address of this host"),
            std::string::npos);
  EXPECT_NE(throws([&] { bus::DdsContext c(o, "x"); }).find("not an address of this host"), std::string::npos);
  o.network.address = "127.0.0.1";
  EXPECT_EQ(throws([&] { bus::check_participant(o); }), "");
  o.participant_profile = "pam_lan_nowhere";
  EXPECT_NE(throws([&] { bus::check_participant(o); }).find("no participant profile 'pam_lan_nowhere'"),
            std::string::npos);
  // The loopback profile with a LAN address left in the options: refused before any participant.
  o.participant_profile = "pam_loopback";
  EXPECT_NE(throws([&] { bus::check_participant(o); }).find("loopback only"), std::string::npos);
}
