// Where a participant talks on a network of several hosts (issue 15). The LAN participant profiles
// (deploy/profiles/pam_lan_<role>.xml: pam_lan_rig, pam_lan_control, pam_lan_dashboard, and their
// *_ds variants for discovery servers) hold everything but the addresses; this fills those in from
// the host's own address, its unicast peers (SIMPLE discovery, no multicast) or the discovery servers
// (CLIENT / SUPER_CLIENT). The loopback profile takes none of them.
#pragma once

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include <string>
#include <vector>

namespace pam::bus {

struct NetworkOptions {
  std::string address;               // this host's IPv4 address on the rig network (PAM_DDS_ADDRESS)
  std::vector<std::string> peers;    // IPv4 addresses of the other hosts (PAM_DDS_PEERS, comma separated)
  std::vector<std::string> servers;  // discovery servers "ipv4:port", in server-id order (PAM_DDS_SERVERS)
  bool any() const { return !address.empty() || !peers.empty() || !servers.empty(); }
};

// Parses PAM_DDS_ADDRESS, PAM_DDS_PEERS and PAM_DDS_SERVERS (each may be unset). Throws DdsError
// naming the variable and the value that is not an address.
NetworkOptions network_from_env();

// Parses one list "a,b,c" of IPv4 unicast addresses (spaces allowed); `what` names it in errors.
std::vector<std::string> parse_addresses(const std::string& list, const std::string& what);
// Parses "ip:port,ip:port" (';' accepted as in ROS_DISCOVERY_SERVER); the port is 1..65535.
std::vector<std::string> parse_servers(const std::string& list, const std::string& what);

// Throws DdsError unless `address` is one of this host's interfaces' IPv4 addresses (up or not):
// Fast DDS would otherwise run deaf on it, on a placeholder address, without an error.
void check_local_address(const std::string& address);

// True for the participant profiles that need NetworkOptions (names starting with "pam_lan").
bool is_lan_profile(const std::string& participant_profile);

// Applies `net` to the QoS of participant profile `profile`. For a LAN profile: its UDPv4 transport
// is bound to net.address only (a copy of the profile's descriptor), discovery and user traffic are
// announced on net.address only, and discovery goes by unicast to net.peers plus net.address
// (SIMPLE), or to net.servers (CLIENT or SUPER_CLIENT, as the profile says). Any other profile must
// be given none of them. Throws DdsError saying what is missing or does not fit.
void apply_network(const std::string& profile, const NetworkOptions& net,
                   eprosima::fastdds::dds::DomainParticipantQos& qos);

}  // namespace pam::bus
