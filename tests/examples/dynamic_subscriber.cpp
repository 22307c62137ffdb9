// A dashboard that knows nothing of pam-ilc's types: it includes no pam header and links Fast DDS
// only. It learns the type of a topic from the publisher while discovering it (the TypeObject in
// the discovery data, as pam-ilc's services send it; or the TypeLookup service of a publisher that
// announces a TypeInformation), builds a DynamicType, subscribes with it and prints each sample's
// fields by the names the type carries, one CSV row per sample. Telemetry: read
// controller/telemetry_sample (flat); controller/telemetry's type is not announced (an array of
// structs, which Fast DDS 2.9's dynamic types cannot build).
//
//   pam_dynamic_subscriber --topic pam/sim_rig/plant/state [--domain N] [--profiles FILE]
//       [--reader-profile per_sample] [--samples N] [--timeout SECONDS] [--idle SECONDS]
//       [--keystore DIR] [--identity dashboard] [--security on|off]
//
// DDS Security (on by default, as pam-ilc's services): the builtin plugins of Fast DDS with an
// identity of pam-ilc's keystore (pamctl keys; default $PAM_KEYSTORE, else
// ~/.local/state/pam-ilc/keys; identity $PAM_DDS_IDENTITY, else dashboard: it may read every
// monitoring topic and write none). --security off (or PAM_SECURITY=off) for a run started with
// security.enabled=false. The properties set below are all a dashboard of its own needs.
//
// stdout: a header of the member names (e.g. iteration,sample,t,x1,x2,flags), then one row per sample;
// stderr: how the type was obtained. Members that are not numbers (arrays, nested structs) are
// printed as their kind in brackets. It stops after N samples, after --timeout, or once samples
// stopped coming for --idle seconds (0: never). A reader that cannot keep up loses samples: the
// per-sample writers keep the last 16 and never wait for a dashboard.
// Exit codes: 0 got N samples (or some, then idle), 1 none or a DDS error, 2 bad usage.
#include <fastrtps/types/DynamicDataFactory.h>
#include <fastrtps/types/DynamicPubSubType.h>
#include <fastrtps/types/DynamicTypeMember.h>
#include <fastrtps/types/TypeObjectFactory.h>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace fdds = eprosima::fastdds::dds;
namespace types = eprosima::fastrtps::types;

namespace {

struct Args {
  std::string topic;
  int domain = 0;
  std::string profiles = "deploy/profiles/pam_loopback.xml";
  std::string participant_profile = "pam_loopback";
  std::string reader_profile = "per_sample";
  long samples = 10;
  double timeout = 30;
  double idle = 0;
  std::string keystore;
  std::string identity;
  std::string security;
};

std::string env_or(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}

// The DDS Security properties of one identity of pam-ilc's keystore (see the header).
void add_security(fdds::DomainParticipantQos& qos, const std::string& keystore, const std::string& identity) {
  const std::string ks = "file://" + keystore, id = ks + "/identities/" + identity;
  auto& p = qos.properties().properties();
  p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", ks + "/ca/ca.pem");
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", id + "/cert.pem");
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", id + "/key.pem");
  p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", ks + "/ca/ca.pem");
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", ks + "/governance.p7s");
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", id + "/permissions.p7s");
  p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

// Receives the type of `topic_` while the participant discovers its publishers.
class TypeFinder : public fdds::DomainParticipantListener {
 public:
  explicit TypeFinder(std::string topic) : topic_(std::move(topic)) {}

  // The writer announced a TypeInformation: ask its TypeLookup service for the TypeObjects
  // (publishers other than pam-ilc's: pam-ilc sends the TypeObject instead, see on_type_discovery).
  void on_type_information_received(fdds::DomainParticipant* participant, const eprosima::fastrtps::string_255 topic,
                                    const eprosima::fastrtps::string_255 type_name,
                                    const types::TypeInformation& info) override {
    if (topic.to_string() != topic_) return;
    std::function<void(const std::string&, const types::DynamicType_ptr)> done =
        [this](const std::string&, const types::DynamicType_ptr type) { found(type, "the TypeLookup service"); };
    participant->register_remote_type(info, type_name.to_string(), done);
  }

  // The writer's discovery data carried the TypeObject itself (pam-ilc's services).
  void on_type_discovery(fdds::DomainParticipant*, const eprosima::fastrtps::rtps::SampleIdentity&,
                         const eprosima::fastrtps::string_255& topic, const types::TypeIdentifier*,
                         const types::TypeObject*, types::DynamicType_ptr type) override {
    if (topic.to_string() == topic_) found(type, "the TypeObject in the discovery data");
  }

  // Waits until a type was found; nullptr after the timeout.
  types::DynamicType_ptr wait(double timeout_s, std::string& how) {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [this] { return type_ != nullptr; });
    how = how_;
    return type_;
  }

 private:
  void found(types::DynamicType_ptr type, const char* how) {
    if (!type) return;
    std::lock_guard<std::mutex> lock(mutex_);
    if (type_) return;
    type_ = type;
    how_ = how;
    cv_.notify_all();
  }

  std::string topic_;
  std::mutex mutex_;
  std::condition_variable cv_;
  types::DynamicType_ptr type_;
  std::string how_;
};

// "name=kind" of every member, in declaration order.
std::vector<std::pair<types::MemberId, types::DynamicTypeMember*>> members_of(const types::DynamicType_ptr& type) {
  std::map<types::MemberId, types::DynamicTypeMember*> by_id;
  type->get_all_members(by_id);
  return {by_id.begin(), by_id.end()};
}

// One member's value as text, read by its id with the getter of its kind.
std::string value_of(types::DynamicData& data, types::MemberId id, types::TypeKind kind) {
  char buf[64];
  switch (kind) {
    case types::TK_BOOLEAN: return data.get_bool_value(id) ? "1" : "0";
    case types::TK_BYTE: std::snprintf(buf, sizeof buf, "%u", unsigned(data.get_byte_value(id))); break;
    case types::TK_INT16: std::snprintf(buf, sizeof buf, "%d", int(data.get_int16_value(id))); break;
    case types::TK_UINT16: std::snprintf(buf, sizeof buf, "%u", unsigned(data.get_uint16_value(id))); break;
    case types::TK_INT32: std::snprintf(buf, sizeof buf, "%ld", long(data.get_int32_value(id))); break;
    case types::TK_UINT32:
      std::snprintf(buf, sizeof buf, "%lu", static_cast<unsigned long>(data.get_uint32_value(id)));
      break;
    case types::TK_INT64:
      std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(data.get_int64_value(id)));
      break;
    case types::TK_UINT64:
      std::snprintf(buf, sizeof buf, "%llu", static_cast<unsigned long long>(data.get_uint64_value(id)));
      break;
    case types::TK_FLOAT32: std::snprintf(buf, sizeof buf, "%.9g", double(data.get_float32_value(id))); break;
    case types::TK_FLOAT64: std::snprintf(buf, sizeof buf, "%.17g", data.get_float64_value(id)); break;
    case types::TK_STRING8: return data.get_string_value(id);
    default: std::snprintf(buf, sizeof buf, "[kind 0x%02x]", unsigned(kind)); break;
  }
  return buf;
}

// why == nullptr: --help (stdout, exit 0); else the reason of a bad command line (stderr, exit 2).
int usage(const char* why) {
  std::FILE* out = why ? stderr : stdout;
  if (why) std::fprintf(out, "pam_dynamic_subscriber: %s\n", why);
  std::fprintf(out,
               "usage: pam_dynamic_subscriber --topic NAME [--domain N] "
               "[--profiles FILE] [--reader-profile NAME] [--samples N] [--timeout SECONDS] [--idle SECONDS]\n"
               "       [--keystore DIR] [--identity NAME] [--security on|off]\n");
  return why ? 2 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    if (k == "--help" || k == "-h") {
      usage(nullptr);
      return 0;
    }
    if (i + 1 >= argc) return usage(("missing the value of " + k).c_str());
    const std::string v = argv[++i];
    if (k == "--topic")
      a.topic = v;
    else if (k == "--domain")
      a.domain = std::atoi(v.c_str());
    else if (k == "--profiles")
      a.profiles = v;
    else if (k == "--reader-profile")
      a.reader_profile = v;
    else if (k == "--samples")
      a.samples = std::atol(v.c_str());
    else if (k == "--timeout")
      a.timeout = std::atof(v.c_str());
    else if (k == "--idle")
      a.idle = std::atof(v.c_str());
    else if (k == "--keystore")
      a.keystore = v;
    else if (k == "--identity")
      a.identity = v;
    else if (k == "--security")
      a.security = v;
    else
      return usage(("unknown option " + k).c_str());
  }
  if (a.topic.empty()) return usage("--topic is required");

  // The project's profile keeps everything on loopback. Fast DDS 2.9's XML has no TypeLookup
  // settings, so the client side is switched on here, in code.
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos;
  if (factory->load_XML_profiles_file(a.profiles) != ReturnCode_t::RETCODE_OK ||
      factory->get_participant_qos_from_profile(a.participant_profile, qos) != ReturnCode_t::RETCODE_OK) {
    std::fprintf(stderr, "pam_dynamic_subscriber: cannot load profile '%s' from %s\n", a.participant_profile.c_str(),
                 a.profiles.c_str());
    return 1;
  }
  qos.wire_protocol().builtin.typelookup_config.use_client = true;
  if (a.security.empty()) a.security = env_or("PAM_SECURITY", "on");
  if (a.security != "on" && a.security != "off") return usage("--security is on or off");
  if (a.security == "on") {
    if (a.keystore.empty()) {
      const char* state = std::getenv("XDG_STATE_HOME");
      const char* home = std::getenv("HOME");
      a.keystore =
          env_or("PAM_KEYSTORE", state && *state ? std::string(state) + "/pam-ilc/keys"
                                                 : std::string(home ? home : "") + "/.local/state/pam-ilc/keys");
    }
    if (a.identity.empty()) a.identity = env_or("PAM_DDS_IDENTITY", "dashboard");
    if (!std::ifstream(a.keystore + "/identities/" + a.identity + "/cert.pem")) {
      std::fprintf(stderr,
                   "pam_dynamic_subscriber: security is on but %s has no identity '%s' "
                   "(pamctl keys init; or --security off for a run with security.enabled=false)\n",
                   a.keystore.c_str(), a.identity.c_str());
      return 1;
    }
    add_security(qos, a.keystore, a.identity);
  }
  TypeFinder finder(a.topic);
  auto* participant = factory->create_participant(fdds::DomainId_t(a.domain), qos, &finder, fdds::StatusMask::none());
  if (!participant) {
    std::fprintf(stderr, "pam_dynamic_subscriber: cannot create the participant\n");
    return 1;
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto left = [&] { return a.timeout - std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  int rc = 1;
  std::string how;
  types::DynamicType_ptr type = finder.wait(a.timeout, how);
  fdds::DataReader* reader = nullptr;
  types::DynamicData* data = nullptr;
  if (!type) {
    std::fprintf(stderr, "pam_dynamic_subscriber: no type for topic '%s' within %g s%s\n", a.topic.c_str(), a.timeout,
                 a.topic.size() > 21 && a.topic.compare(a.topic.size() - 21, 21, "/controller/telemetry") == 0
                     ? " (pam-ilc does not announce the type of controller/telemetry, an array of structs that Fast "
                       "DDS 2.9's dynamic types cannot build: read controller/telemetry_sample, the same rows flat)"
                     : "");
  } else {
    std::fprintf(stderr, "pam_dynamic_subscriber: type %s of %s from %s\n", type->get_name().c_str(), a.topic.c_str(),
                 how.c_str());
    fdds::TypeSupport support(new types::DynamicPubSubType(type));
    support.register_type(participant);
    auto* topic = participant->create_topic(a.topic, support.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    auto* subscriber = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    reader = topic && subscriber ? subscriber->create_datareader_with_profile(topic, a.reader_profile) : nullptr;
    data = types::DynamicDataFactory::get_instance()->create_data(type);
  }
  if (reader && data) {
    const auto members = members_of(type);
    for (std::size_t i = 0; i < members.size(); ++i)
      std::printf("%s%s", i ? "," : "", members[i].second->get_name().c_str());
    std::printf("\n");
    long got = 0;
    fdds::WaitSet waitset;
    reader->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
    waitset.attach_condition(reader->get_statuscondition());
    auto last = std::chrono::steady_clock::now();
    auto idle = [&] {
      return a.idle > 0 && got > 0 &&
             std::chrono::duration<double>(std::chrono::steady_clock::now() - last).count() > a.idle;
    };
    while (got < a.samples && left() > 0 && !idle()) {
      fdds::ConditionSeq active;
      waitset.wait(active, eprosima::fastrtps::Duration_t(left() > 0.5 ? 0.5 : left()));
      fdds::SampleInfo info;
      while (got < a.samples && reader->take_next_sample(data, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        for (std::size_t i = 0; i < members.size(); ++i)
          std::printf("%s%s", i ? "," : "",
                      value_of(*data, members[i].first, members[i].second->get_descriptor()->get_kind()).c_str());
        std::printf("\n");
        ++got;
        last = std::chrono::steady_clock::now();
      }
    }
    std::fflush(stdout);
    if (got == a.samples || (got > 0 && idle())) {
      rc = 0;
    } else {
      std::fprintf(stderr, "pam_dynamic_subscriber: %ld of %ld samples within %g s\n", got, a.samples, a.timeout);
    }
  } else if (type) {
    std::fprintf(stderr, "pam_dynamic_subscriber: cannot subscribe to '%s' with reader profile '%s'\n", a.topic.c_str(),
                 a.reader_profile.c_str());
  }
  if (data) types::DynamicDataFactory::get_instance()->delete_data(data);
  participant->delete_contained_entities();
  factory->delete_participant(participant);
  return rc;
}
