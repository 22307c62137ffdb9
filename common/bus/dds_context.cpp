#include "bus/dds_context.hpp"
#include "bus/rand_buffer.hpp"
#include "bus/session_key_cache.hpp"

#include <spdlog/spdlog.h>

#include <arpa/inet.h>
#include <dirent.h>
#include <fastrtps/utils/IPLocator.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "bus/network.hpp"
#include "pam_register_types.h"
#include "util/udp_sockets.hpp"

#ifndef PAM_DEFAULT_DDS_PROFILES
#define PAM_DEFAULT_DDS_PROFILES "deploy/profiles/pam_loopback.xml"
#endif

namespace pam::bus {

namespace {

// The generated TypeObjects of every pam type (idl/*.idl), into Fast DDS's TypeObjectFactory: the
// writers and readers announce them in discovery (announce_type_object).
void register_type_objects() {
  static std::once_flag once;
  std::call_once(once, [] { pam_register_types(); });  // generated from idl/*.idl (idl/CMakeLists.txt)
}

}  // namespace

bool announce_type_object(const std::string& type_name) { return type_name != "pam::msg::ControllerTelemetry"; }

std::string default_profiles_file() {
  const char* env = std::getenv("PAM_DDS_PROFILES");
  return env && *env ? env : PAM_DEFAULT_DDS_PROFILES;
}

std::pair<std::uint32_t, std::uint32_t> own_port_range(int domain) {
  const auto base = static_cast<std::uint32_t>(7400 + 250 * domain);
  return {base + 100, std::min<std::uint32_t>(base + 199, 65535)};  // domain 232: 65500-65535
}

void check_participant(const DdsOptions& options) {
  const std::string file = options.profiles_file.empty() ? default_profiles_file() : options.profiles_file;
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  for (const auto& f : profile_files(file)) {
    if (!std::ifstream(f))
      throw DdsError("dds: cannot read the DDS profiles file '" + f +
                     "' (--dds-profiles or PAM_DDS_PROFILES); refusing to run on built-in defaults");
    if (factory->load_XML_profiles_file(f) != ReturnCode_t::RETCODE_OK)
      throw DdsError("dds: the DDS profiles file '" + f + "' does not parse");
  }
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(options.participant_profile, qos) != ReturnCode_t::RETCODE_OK)
    throw DdsError("dds: no participant profile '" + options.participant_profile + "' in " + file);
  const NetworkOptions net = options.network.any() ? options.network : network_from_env();
  apply_network(options.participant_profile, net, qos);
  if (is_lan_profile(options.participant_profile)) check_local_address(net.address);
}

std::vector<std::string> profile_files(const std::string& list) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : list + ":") {
    if (c != ':') {
      cur += c;
    } else if (!cur.empty()) {
      out.push_back(cur);
      cur.clear();
    }
  }
  if (out.empty()) throw DdsError("dds: no DDS profiles file given (PAM_DDS_PROFILES or --dds-profiles is empty)");
  return out;
}

std::string default_participant_profile() {
  const char* env = std::getenv("PAM_DDS_PARTICIPANT");
  return env && *env ? env : "pam_loopback";
}

int default_domain() {
  const char* env = std::getenv("PAM_DDS_DOMAIN");
  if (!env || !*env) return 0;
  char* end = nullptr;
  const long d = std::strtol(env, &end, 10);
  if (*end != '\0' || d < 0 || d > 232)
    throw DdsError(std::string("dds: PAM_DDS_DOMAIN = '") + env + "': must be a whole number in [0, 232]");
  return static_cast<int>(d);
}

DdsContext::DdsContext(const DdsOptions& options, const std::string& name) {
  // Fast DDS turns every SIMPLE-discovery participant into a client of the server named here (a
  // run then waits for a server that is not there): the loopback profile sets discovery, not this.
  for (const char* v : {"ROS_DISCOVERY_SERVER", "ROS_SUPER_CLIENT"}) {
    if (const char* set = std::getenv(v); set && *set) {
      std::fprintf(stderr, "dds: ignoring %s=%s (the project's profile sets discovery)\n", v, set);
      ::unsetenv(v);
    }
  }
  const std::string file = options.profiles_file.empty() ? default_profiles_file() : options.profiles_file;
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  static std::mutex load_mutex;  // the factory keeps loaded profiles process-wide
  for (const auto& f : profile_files(file)) {
    if (!std::ifstream(f))
      throw DdsError("dds: cannot read the DDS profiles file '" + f +
                     "' (set PAM_DDS_PROFILES or --dds-profiles); refusing to run on built-in defaults");
    std::lock_guard<std::mutex> lock(load_mutex);
    if (factory->load_XML_profiles_file(f) != ReturnCode_t::RETCODE_OK)
      throw DdsError("dds: the DDS profiles file '" + f + "' does not parse");
  }
  if (options.domain < 0 || options.domain > 232)
    throw DdsError("dds: domain " + std::to_string(options.domain) + " is outside [0, 232]");
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(options.participant_profile, qos) != ReturnCode_t::RETCODE_OK)
    throw DdsError("dds: no participant profile '" + options.participant_profile + "' in " + file);
  // No TypeLookup service: nothing is announced by TypeInformation (announce_type_object), so
  // nobody would ask. The TypeObjects must be in the factory before the first writer announces its type.
  const NetworkOptions net = options.network.any() ? options.network : network_from_env();
  apply_network(options.participant_profile, net, qos);
  if (is_lan_profile(options.participant_profile)) {
    check_local_address(net.address);
    address_ = net.address;
  }
  domain_ = options.domain;
  check_security(options.security);
  if (const std::string w = expiry_warning(options.security); !w.empty()) spdlog::warn("{}", w);
  apply_security(options.security, qos);
  register_type_objects();
  qos.name(name);  // what other participants' discovery calls this one (ReaderRoster)
  participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(options.domain), qos, options.listener,
                                             fdds::StatusMask::none());
  if (!participant_)
    throw DdsError("dds: cannot create participant '" + name + "' with profile '" + options.participant_profile +
                   "' from " + file +
                   (options.security.enabled
                        ? " with the security identity '" + options.security.identity + "' of " +
                              (options.security.keystore.empty() ? default_keystore() : options.security.keystore) +
                              " (a certificate, key or signed document that does not verify, or permissions out of "
                              "their validity: pamctl keys list; pamctl keys rotate makes new ones)"
                        : std::string()));
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  // The profile transfers' own partition: a reader of the default partition (a dashboard, a
  // recorder subscribing to every topic) does not match the chunk writers, so one that does not
  // read cannot hold up a reliable upload or download (issue 11: a stuck reader stalled every commit).
  fdds::PublisherQos pq = fdds::PUBLISHER_QOS_DEFAULT;
  pq.partition().push_back(kTransferPartition);
  fdds::SubscriberQos sq = fdds::SUBSCRIBER_QOS_DEFAULT;
  sq.partition().push_back(kTransferPartition);
  transfer_publisher_ = participant_->create_publisher(pq);
  transfer_subscriber_ = participant_->create_subscriber(sq);
  if (!publisher_ || !subscriber_ || !transfer_publisher_ || !transfer_subscriber_) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw DdsError("dds: cannot create the publisher or subscriber of '" + name + "'");
  }
  waitset_.attach_condition(guard_);
}

DdsContext::~DdsContext() {
  if (!participant_) return;
  // (also what links session_key_cache.cpp's memo and rand_buffer.cpp into every program that makes a
  // participant)
  const SessionKeyMemoStats keys = session_key_memo_stats();
  if (keys.hits + keys.misses > 0)
    spdlog::debug("dds: session keys: {} derived, {} remembered (common/bus/session_key_cache.hpp)", keys.misses,
                  keys.hits);
  const RandBufferStats rand = rand_buffer_stats();
  if (rand.served + rand.passed > 0)
    spdlog::debug(
        "dds: random bytes: {} requests served from {} buffer fills, {} passed to libcrypto "
        "(common/bus/rand_buffer.hpp)",
        rand.served, rand.fills, rand.passed);
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

void DdsContext::check_type(const TopicRow& row, const char* type) {
  if (row.type != type)
    throw DdsError("dds: " + row.what + " carries " + row.type + ", not " + type + " (common/bus/topic_table.cpp)");
}

void DdsContext::drop_reader(fdds::DataReader* reader) {
  if (!reader) return;
  waitset_.detach_condition(reader->get_statuscondition());
  for (auto it = unread_at_return_.begin(); it != unread_at_return_.end();)
    it = it->first == reader ? unread_at_return_.erase(it) : it + 1;
  auto* sub = const_cast<fdds::Subscriber*>(reader->get_subscriber());
  if (sub->delete_datareader(reader) != ReturnCode_t::RETCODE_OK)
    throw DdsError("dds: cannot delete the reader of " + reader->get_topicdescription()->get_name());
}

namespace {
template <typename Qos>
void keep_all(Qos& qos) {
  qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.resource_limits().max_samples = 100000;
  qos.resource_limits().max_instances = 1;
  qos.resource_limits().max_samples_per_instance = 100000;
}
}  // namespace

fdds::DataWriter* DdsContext::make_writer(fdds::Topic* topic, const std::string& profile, History history,
                                          fdds::DataWriterListener* listener) {
  auto* pub = profile == kTransferProfile ? transfer_publisher_ : publisher_;
  fdds::DataWriterQos qos;
  if (pub->get_datawriter_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK)
    throw DdsError("dds: no data_writer profile '" + profile + "' for " + topic->get_name());
  if (history == History::KeepAll) {
    keep_all(qos);
    qos.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(1, 0);
  }
  auto* w = listener ? pub->create_datawriter(topic, qos, listener, fdds::StatusMask::publication_matched())
                     : pub->create_datawriter(topic, qos);
  if (!w) throw DdsError("dds: cannot create a writer of " + topic->get_name() + " with profile '" + profile + "'");
  return w;
}

namespace {
// A free UDP port on `address` (IPv4, network order): the kernel's pick (port 0) when `first` is 0,
// else the first of [first, last] that binds. DdsError when none does.
std::uint32_t free_port(in_addr_t address, std::uint32_t first = 0, std::uint32_t last = 0) {
  for (std::uint32_t port = first; port <= last; ++port) {
    const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    if (fd < 0) throw DdsError("dds: cannot open a UDP socket to find a free port");
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = address;
    a.sin_port = htons(static_cast<uint16_t>(port));
    socklen_t len = sizeof a;
    const bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
                    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0;
    ::close(fd);
    if (ok) return ntohs(a.sin_port);
  }
  if (first == 0) throw DdsError("dds: cannot find a free UDP port on this host's DDS address");
  throw DdsError("dds: no free UDP port in " + std::to_string(first) + "-" + std::to_string(last) +
                 " on this host's address for a per-sample reader (deploy/README.md, \"Ports to open\")");
}
// Whether a UDP socket of this process is bound to `address`:`port` (network order address):
// /proc/self/net/udp (this network namespace's sockets) against the socket inodes of /proc/self/fd.
// Where /proc cannot tell (not mounted, hidden by a sandbox), true: the reader is kept as before.
bool udp_port_bound_here(in_addr_t address, std::uint32_t port) {
  const auto sockets = util::udp_sockets_of("self");
  if (!sockets) return true;
  for (const auto& s : *sockets)
    if (s.address == static_cast<std::uint32_t>(address) && s.port == static_cast<int>(port)) return true;
  return false;
}

}  // namespace

fdds::DataReader* DdsContext::make_reader(fdds::Topic* topic, const std::string& profile, Transport transport,
                                          History history) {
  fdds::DataReaderQos qos;
  if (subscriber_->get_datareader_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK)
    throw DdsError("dds: no data_reader profile '" + profile + "' for " + topic->get_name());
  if (history == History::KeepAll) keep_all(qos);
  auto* sub = profile == kTransferProfile ? transfer_subscriber_ : subscriber_;
  if (transport != Transport::OwnPort) {
    auto* r = sub->create_datareader(topic, qos);
    if (!r) throw DdsError("dds: cannot create a reader of " + topic->get_name() + " with profile '" + profile + "'");
    r->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
    return r;
  }
  // A UDP port of its own. Loopback: any port the kernel gives. A LAN profile: one of a known
  // range, so that a firewall between the hosts can let it through (own_port_range), from a random
  // place in it. A port found free can be taken by another process before Fast DDS binds it (two
  // services starting at once on one host): Fast DDS then keeps the reader without a socket, which
  // announces a port it never reads. So the reader is kept only once this process holds the port.
  eprosima::fastrtps::rtps::Locator_t loc;
  loc.kind = LOCATOR_KIND_UDPv4;
  in_addr ip{};
  ip.s_addr = htonl(INADDR_LOOPBACK);
  if (!address_.empty()) inet_pton(AF_INET, address_.c_str(), &ip);  // checked by apply_network
  eprosima::fastrtps::rtps::IPLocator::setIPv4(loc, address_.empty() ? std::string("127.0.0.1") : address_);
  qos.data_sharing().off();
  const auto range = own_port_range(domain_);
  const std::uint32_t span = range.second - range.first + 1;
  std::uint32_t start = static_cast<std::uint32_t>(std::random_device{}() % span);
  for (int attempt = 0; attempt < 20; ++attempt) {
    if (address_.empty()) {
      loc.port = free_port(ip.s_addr);
    } else {
      // The first free port from `start` on, wrapping around the range.
      loc.port = 0;
      for (std::uint32_t i = 0; i < span && loc.port == 0; ++i) {
        const std::uint32_t p = range.first + (start + i) % span;
        try {
          loc.port = free_port(ip.s_addr, p, p);
        } catch (const DdsError&) {
        }
      }
      if (loc.port == 0) loc.port = free_port(ip.s_addr, range.first, range.second);  // throws when none is free
      start = loc.port - range.first + 1;
    }
    qos.endpoint().unicast_locator_list.clear();
    qos.endpoint().unicast_locator_list.push_back(loc);
    auto* r = sub->create_datareader(topic, qos);
    if (!r) throw DdsError("dds: cannot create a reader of " + topic->get_name() + " with profile '" + profile + "'");
    if (udp_port_bound_here(ip.s_addr, loc.port)) {
      r->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
      return r;
    }
    sub->delete_datareader(r);  // taken by someone else meanwhile: another port
  }
  throw DdsError("dds: no UDP port of its own for a reader of " + topic->get_name() +
                 " (20 ports taken by other processes in turn)");
}

void DdsContext::wait(double timeout_s) {
  for (const auto& [reader, unread] : unread_at_return_) {
    if (reader->get_unread_count() >= unread) {  // untouched since: not this phase's topic
      unread_at_return_.clear();
      std::this_thread::sleep_for(std::chrono::duration<double>(std::min(timeout_s, 0.002)));
      return;
    }
  }
  unread_at_return_.clear();
  fdds::ConditionSeq active;
  const double secs = std::floor(timeout_s);
  const eprosima::fastrtps::Duration_t timeout(static_cast<int32_t>(secs),
                                               static_cast<uint32_t>((timeout_s - secs) * 1e9));
  waitset_.wait(active, timeout);
  guard_.set_trigger_value(false);
  for (fdds::Condition* c : active) {
    if (c == &guard_) continue;
    auto* r = dynamic_cast<fdds::DataReader*>(static_cast<fdds::StatusCondition*>(c)->get_entity());
    if (r == nullptr) continue;
    const std::uint64_t unread = r->get_unread_count();
    if (unread > 0) unread_at_return_.emplace_back(r, unread);
  }
}

}  // namespace pam::bus
