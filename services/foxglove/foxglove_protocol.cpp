#include "services/foxglove/foxglove_protocol.hpp"

#include <nlohmann/json.hpp>

#include <cstring>

#include "services/topic/idl_schema.hpp"
#include "services/topic/recording.hpp"

namespace pam::services::foxglove {

using nlohmann::json;

std::vector<Channel> channels_for(const std::vector<std::string>& rigs) {
  std::vector<Channel> out;
  for (const auto& rig : rigs) {
    for (const auto& t : topic::catalog()) {
      if (!t.dashboard) continue;
      Channel c;
      c.rig = rig;
      c.what = t.what;
      c.dds_type = t.type;
      c.dds_profile = t.profile;
      c.id = static_cast<std::uint32_t>(out.size() + 1);
      c.topic = c.dds_topic();
      c.schema_name = t.type;
      c.schema = topic::schema_of(t.type);
      c.schema_encoding = "omgidl";
      out.push_back(c);
      if (auto ros2 = topic::ros2msg_schema_of(t.type)) {
        c.id = static_cast<std::uint32_t>(out.size() + 1);
        c.topic = "/" + c.dds_topic();
        c.schema_name = topic::ros2msg_name(t.type);
        c.schema = *ros2;
        c.schema_encoding = "ros2msg";
        out.push_back(c);
      }
    }
  }
  return out;
}

std::optional<std::string> choose_subprotocol(const std::vector<std::string>& offered) {
  for (const auto& s : subprotocols())
    for (const auto& o : offered)
      if (o == s) return s;
  return std::nullopt;
}

bool origin_allowed(const std::string& origin, const std::vector<std::string>& allowed) {
  if (origin.empty()) return true;
  for (const auto& a : allowed)
    if (origin == a) return true;
  if (origin == "https://app.foxglove.dev") return true;
  for (const char* scheme : {"http://", "https://"}) {
    if (origin.rfind(scheme, 0) != 0) continue;
    const std::string host_port = origin.substr(std::strlen(scheme));
    for (const char* host : {"127.0.0.1", "localhost", "[::1]"}) {
      const std::size_t n = std::strlen(host);
      if (host_port.compare(0, n, host) != 0) continue;
      const std::string rest = host_port.substr(n);
      if (rest.empty()) return true;
      if (rest[0] == ':' && rest.size() > 1 && rest.size() <= 6 &&
          rest.find_first_not_of("0123456789", 1) == std::string::npos)
        return true;
    }
  }
  return false;
}

std::string server_info_json(const std::string& name, const std::string& session_id,
                             const std::map<std::string, std::string>& metadata) {
  json j = {{"op", "serverInfo"},
            {"name", name},
            {"capabilities", json::array()},
            {"supportedEncodings", json::array()},
            {"metadata", metadata},
            {"sessionId", session_id}};
  return j.dump();
}

std::string advertise_json(const std::vector<Channel>& channels) {
  json list = json::array();
  for (const auto& c : channels)
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", "cdr"},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", c.schema_encoding}});
  return json{{"op", "advertise"}, {"channels", list}}.dump();
}

std::string status_json(int level, const std::string& message) {
  return json{{"op", "status"}, {"level", level}, {"message", message}}.dump();
}

std::string message_frame(std::uint32_t subscription, std::uint64_t time_ns, const std::uint8_t* data, std::size_t n) {
  std::string f(13 + n, '\0');
  f[0] = 0x01;
  for (int i = 0; i < 4; ++i) f[1 + i] = static_cast<char>((subscription >> (8 * i)) & 0xff);
  for (int i = 0; i < 8; ++i) f[5 + i] = static_cast<char>((time_ns >> (8 * i)) & 0xff);
  if (n > 0) std::memcpy(&f[13], data, n);
  return f;
}

namespace {
// A whole number in [0, 2^32) from a JSON value; nullopt otherwise.
std::optional<std::uint32_t> u32(const json& v) {
  if (!v.is_number_integer() && !v.is_number_unsigned()) return std::nullopt;
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > 0xffffffffULL) return std::nullopt;
    return static_cast<std::uint32_t>(u);
  }
  const auto i = v.get<std::int64_t>();
  if (i < 0 || i > 0xffffffffLL) return std::nullopt;
  return static_cast<std::uint32_t>(i);
}
}  // namespace

std::vector<std::string> Subscriptions::handle(const std::string& text, const std::set<std::uint32_t>& channels) {
  std::vector<std::string> replies;
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("op") || !j["op"].is_string())
    return {status_json(2, "not a JSON object with an \"op\": ignored")};
  const std::string op = j["op"].get<std::string>();
  if (op == "subscribe") {
    if (!j.contains("subscriptions") || !j["subscriptions"].is_array())
      return {status_json(2, "subscribe without a \"subscriptions\" array: ignored")};
    for (const auto& s : j["subscriptions"]) {
      const auto id = s.is_object() && s.contains("id") ? u32(s["id"]) : std::nullopt;
      const auto ch = s.is_object() && s.contains("channelId") ? u32(s["channelId"]) : std::nullopt;
      if (!id || !ch) {
        replies.push_back(status_json(2, "a subscription needs a whole \"id\" and \"channelId\": ignored"));
      } else if (!channels.count(*ch)) {
        replies.push_back(
            status_json(2, "no channel " + std::to_string(*ch) + ": subscription " + std::to_string(*id) + " ignored"));
      } else if (by_id_.count(*id)) {
        replies.push_back(status_json(2, "subscription id " + std::to_string(*id) + " is in use: ignored"));
      } else {
        by_id_[*id] = *ch;
      }
    }
  } else if (op == "unsubscribe") {
    if (!j.contains("subscriptionIds") || !j["subscriptionIds"].is_array())
      return {status_json(2, "unsubscribe without a \"subscriptionIds\" array: ignored")};
    for (const auto& v : j["subscriptionIds"]) {
      const auto id = u32(v);
      if (!id || !by_id_.erase(*id)) replies.push_back(status_json(1, "no subscription " + v.dump() + " to end"));
    }
  } else {
    replies.push_back(status_json(2, "pam-foxglove is read-only: \"" + op + "\" is not offered"));
  }
  return replies;
}

std::vector<std::uint32_t> Subscriptions::of(std::uint32_t channel) const {
  std::vector<std::uint32_t> out;
  for (const auto& [id, ch] : by_id_)
    if (ch == channel) out.push_back(id);
  return out;
}

std::set<std::uint32_t> Subscriptions::channels() const {
  std::set<std::uint32_t> out;
  for (const auto& [id, ch] : by_id_) out.insert(ch);
  return out;
}

}  // namespace pam::services::foxglove
