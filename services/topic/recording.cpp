#include "services/topic/recording.hpp"

#include <stdexcept>

#include "bus/topic_table.hpp"
#include "pam_idl_text.h"
#include "services/topic/idl_schema.hpp"

namespace pam::services::topic {

std::vector<TopicInfo> recorded_topics(bool all) {
  // The flat telemetry holds the rows of the batched one, one message per sample; the controller
  // writes it only while a reader is matched, and reading it slowed a lockstep run about 1.8x in one
  // measurement: recorded with --all only.
  std::vector<TopicInfo> out;
  for (const auto& t : catalog())
    if (all || (t.recorded && t.what != "controller/telemetry_sample")) out.push_back(t);
  return out;
}

std::string idl_file_of(const std::string& type) {
  for (const auto& r : bus::topic_table())
    if (r.type == type) return r.idl_file;
  throw std::invalid_argument("no idl/ file defines the type '" + type + "'");
}

std::string schema_of(const std::string& type) {
  const std::string file = idl_file_of(type);
  const char* text = pam_idl_text(file.c_str());
  if (!text) throw std::invalid_argument("idl/" + file + " is not among the embedded IDL files");
  return text;
}

std::optional<std::string> ros2msg_schema_of(const std::string& type) {
  return ros2msg_of(parse_idl(schema_of(type)), type);
}

Recording::Recording(const std::string& path, const std::string& rig, const std::string& args)
    : writer_(path), rig_(rig) {
  writer_.add_metadata("pam-ilc", {{"rig", rig}, {"args", args}});
}

uint16_t Recording::channel(const TopicInfo& t) {
  const std::string topic = "pam/" + rig_ + "/" + t.what;
  if (const auto c = channels_.find(topic); c != channels_.end()) return c->second;
  auto s = schemas_.find(t.type);
  if (s == schemas_.end()) s = schemas_.emplace(t.type, writer_.add_schema(t.type, "omgidl", schema_of(t.type))).first;
  const uint16_t id = writer_.add_channel(s->second, topic, "cdr", {{"qos_profile", t.profile}});
  channels_[topic] = id;
  return id;
}

std::optional<std::string> check_channel(const std::string& topic, const std::string& schema_name,
                                         const std::string& message_encoding, ReplayChannel& out) {
  const auto r = resolve(topic, "");
  if (topic.rfind("pam/", 0) != 0 || !r) return "channel '" + topic + "' is not a pam-ilc topic";
  if (schema_name != r->first.type)
    return "channel '" + topic + "' has the schema '" + schema_name + "', not " + r->first.type;
  if (message_encoding != "cdr") return "channel '" + topic + "' is encoded '" + message_encoding + "', not cdr";
  out = {r->second, r->first};
  return std::nullopt;
}

double ReplayClock::due(uint64_t log_time_ns) {
  if (!first_) first_ = log_time_ns;
  if (rate_ <= 0 || log_time_ns <= *first_) return 0.0;
  return static_cast<double>(log_time_ns - *first_) * 1e-9 / rate_;
}

std::optional<std::string> replay_domain_refusal(int domain, std::optional<int> live, std::size_t writers_seen,
                                                 const std::string& rig) {
  if (live && *live == domain)
    return "domain " + std::to_string(domain) + " is the domain of the run that is going on (pamctl status): " +
           "replay on a domain of its own (--domain N)";
  if (writers_seen > 0)
    return "domain " + std::to_string(domain) + " already has " + std::to_string(writers_seen) + " writer(s) of pam/" +
           rig + "/...: a live rig is there; replay on a domain of its own (--domain N)";
  return std::nullopt;
}

}  // namespace pam::services::topic
