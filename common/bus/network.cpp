#include "bus/network.hpp"

#include <arpa/inet.h>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <ifaddrs.h>
#include <net/if.h>

#include <algorithm>
#include <cstdlib>
#include <memory>

#include "bus/dds_context.hpp"

namespace pam::bus {

namespace {

namespace rtps = eprosima::fastrtps::rtps;

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

std::vector<std::string> split(const std::string& list) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : list) {
    if (c == ',' || c == ';') {
      out.push_back(trim(cur));
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(trim(cur));
  if (out.size() == 1 && out[0].empty()) out.clear();
  return out;
}

// An IPv4 address a participant can bind to and be reached at: dotted quad, not 0.0.0.0, not
// multicast (224/4), not broadcast.
void check_unicast(const std::string& a, const std::string& what) {
  in_addr ip{};
  if (a.empty() || inet_pton(AF_INET, a.c_str(), &ip) != 1)
    throw DdsError("dds: " + what + ": '" + a + "' is not an IPv4 address (a.b.c.d)");
  const uint32_t h = ntohl(ip.s_addr);
  if (h == 0 || h == 0xffffffffu || (h >> 28) == 0xe)
    throw DdsError("dds: " + what + ": '" + a +
                   "' is not a unicast address (0.0.0.0, broadcast and multicast are refused)");
}

rtps::Locator_t udp_locator(const std::string& address, uint32_t port = 0) {
  rtps::Locator_t l;
  l.kind = LOCATOR_KIND_UDPv4;
  rtps::IPLocator::setIPv4(l, address);
  l.port = port;
  return l;
}

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

}  // namespace

std::vector<std::string> parse_addresses(const std::string& list, const std::string& what) {
  auto out = split(list);
  for (const auto& a : out) check_unicast(a, what);
  return out;
}

std::vector<std::string> parse_servers(const std::string& list, const std::string& what) {
  auto out = split(list);
  for (const auto& s : out) {
    const auto colon = s.rfind(':');
    if (colon == std::string::npos)
      throw DdsError("dds: " + what + ": '" + s + "' has no port (ip:port, e.g. 192.168.10.20:11811)");
    check_unicast(s.substr(0, colon), what);
    const std::string p = s.substr(colon + 1);
    char* end = nullptr;
    const long port = std::strtol(p.c_str(), &end, 10);
    if (p.empty() || *end != '\0' || port < 1 || port > 65535)
      throw DdsError("dds: " + what + ": the port of '" + s + "' must be a whole number in [1, 65535]");
  }
  return out;
}

NetworkOptions network_from_env() {
  NetworkOptions n;
  const std::string a = trim(env("PAM_DDS_ADDRESS"));
  if (!a.empty()) {
    check_unicast(a, "PAM_DDS_ADDRESS");
    n.address = a;
  }
  n.peers = parse_addresses(env("PAM_DDS_PEERS"), "PAM_DDS_PEERS");
  n.servers = parse_servers(env("PAM_DDS_SERVERS"), "PAM_DDS_SERVERS");
  return n;
}

void check_local_address(const std::string& address) {
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) throw DdsError("dds: cannot list this host's interfaces (getifaddrs)");
  std::string seen;
  bool found = false, up = false;
  for (ifaddrs* i = list; i; i = i->ifa_next) {
    if (!i->ifa_addr || i->ifa_addr->sa_family != AF_INET) continue;
    char buf[INET_ADDRSTRLEN] = {};
    inet_ntop(AF_INET, &reinterpret_cast<sockaddr_in*>(i->ifa_addr)->sin_addr, buf, sizeof buf);
    seen += (seen.empty() ? "" : ", ") + std::string(buf) + " (" + i->ifa_name + ")";
    if (address == buf) {
      found = true;
      up = (i->ifa_flags & IFF_UP) != 0;
    }
  }
  freeifaddrs(list);
  if (!found)
    throw DdsError("dds: PAM_DDS_ADDRESS = '" + address + "' is not an address of this host (its IPv4 addresses: " +
                   (seen.empty() ? "none" : seen) + "); give this host's own address on the rig network");
  if (!up) throw DdsError("dds: PAM_DDS_ADDRESS = '" + address + "': its interface is down");
}

bool is_lan_profile(const std::string& p) { return p.rfind("pam_lan", 0) == 0; }

void apply_network(const std::string& profile, const NetworkOptions& net, fdds::DomainParticipantQos& qos) {
  if (!is_lan_profile(profile)) {
    if (net.any())
      throw DdsError(
          "dds: PAM_DDS_ADDRESS, PAM_DDS_PEERS or PAM_DDS_SERVERS is set, but the participant profile '" + profile +
          "' is loopback only: a host of several uses pam_lan_<role> (pamctl up --role rig|control|dashboard "
          "sets both)");
    return;
  }
  if (net.address.empty())
    throw DdsError("dds: the participant profile '" + profile +
                   "' needs this host's address on the rig network: PAM_DDS_ADDRESS (pamctl up --address)");
  auto& builtin = qos.wire_protocol().builtin;
  const auto protocol = builtin.discovery_config.discoveryProtocol;
  const bool client = protocol == rtps::DiscoveryProtocol::CLIENT || protocol == rtps::DiscoveryProtocol::SUPER_CLIENT;
  if (!client && protocol != rtps::DiscoveryProtocol::SIMPLE)
    throw DdsError("dds: the participant profile '" + profile + "' must use SIMPLE, CLIENT or SUPER_CLIENT discovery");
  if (qos.transport().use_builtin_transports)
    throw DdsError(
        "dds: the participant profile '" + profile +
        "' keeps the built-in transports (UDP on every interface, shared memory): set useBuiltinTransports false");

  // The profile's UDPv4 transport, bound to this host's address only (a copy: the loaded profile
  // is shared by every participant of the process).
  bool found = false;
  for (auto& t : qos.transport().user_transports) {
    if (auto udp = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(t)) {
      auto mine = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(*udp);
      mine->interfaceWhiteList = {net.address};
      t = mine;
      found = true;
    }
  }
  if (!found) throw DdsError("dds: the participant profile '" + profile + "' has no UDPv4 transport to bind");

  // Discovery and user data announced at this address only; never multicast.
  builtin.metatrafficUnicastLocatorList.clear();
  builtin.metatrafficUnicastLocatorList.push_back(udp_locator(net.address));
  builtin.metatrafficMulticastLocatorList.clear();
  qos.wire_protocol().default_unicast_locator_list.clear();
  qos.wire_protocol().default_unicast_locator_list.push_back(udp_locator(net.address));
  qos.wire_protocol().default_multicast_locator_list.clear();
  builtin.initialPeersList.clear();

  if (client) {
    if (net.servers.empty())
      throw DdsError(
          "dds: the participant profile '" + profile +
          "' is a discovery-server client and needs the servers: PAM_DDS_SERVERS (pamctl up --servers ip:port,...)");
    std::string list;
    for (const auto& s : net.servers) list += (list.empty() ? "" : ";") + s;
    eprosima::fastdds::rtps::RemoteServerList_t servers;
    if (!eprosima::fastdds::rtps::load_environment_server_info(list, servers))
      throw DdsError("dds: PAM_DDS_SERVERS = '" + list + "' does not parse as discovery servers");
    builtin.discovery_config.m_DiscoveryServers = servers;
    return;
  }
  if (!net.servers.empty())
    throw DdsError("dds: PAM_DDS_SERVERS is set, but the participant profile '" + profile +
                   "' uses SIMPLE discovery: use its _ds profile (pamctl up --servers picks it)");
  if (net.peers.empty())
    throw DdsError("dds: the participant profile '" + profile +
                   "' needs the other hosts' addresses: PAM_DDS_PEERS (pamctl up --peers a,b)");
  // Unicast announcements to every peer, and to this host's own address (services beside each
  // other on one host, e.g. controller and memory, find each other there).
  std::vector<std::string> all = net.peers;
  if (std::find(all.begin(), all.end(), net.address) == all.end()) all.push_back(net.address);
  for (const auto& p : all) builtin.initialPeersList.push_back(udp_locator(p));
}

}  // namespace pam::bus
