// The Foxglove WebSocket protocol (its spec: the docs of github.com/foxglove/ws-protocol) as
// pam-foxglove speaks it, apart from sockets and DDS: the channels it advertises, the JSON it sends,
// the client requests it takes (subscribe, unsubscribe; nothing else: no clientPublish, parameters
// or services), the binary message frames, and who may connect (Origin, subprotocol).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace pam::services::foxglove {

// One advertised channel: a dashboard-readable topic of one rig, in one schema language. Every topic
// is a `cdr` channel with the `omgidl` text of its idl/ file (Foxglove's app decodes it) and, where
// the type maps, a second `cdr` channel named /pam/<rig>/<what> with a `ros2msg` schema (PlotJuggler
// and ROS 2 tools). Both carry the DDS sample's CDR bytes unchanged.
struct Channel {
  std::uint32_t id = 0;
  std::string rig;
  std::string what;             // plant/state
  std::string dds_type;         // pam::msg::PlantState
  std::string dds_profile;      // the reader profile of deploy/profiles/pam_loopback.xml
  std::string topic;            // pam/sim_rig/plant/state (omgidl) or /pam/sim_rig/plant/state (ros2msg)
  std::string schema_name;      // pam::msg::PlantState or pam/msg/PlantState
  std::string schema;           // the schema text
  std::string schema_encoding;  // omgidl or ros2msg
  std::string dds_topic() const { return "pam/" + rig + "/" + what; }
};

// The channels of every dashboard-readable topic of `rigs` (topic_tool's catalogue), ids from 1.
std::vector<Channel> channels_for(const std::vector<std::string>& rigs);

// The subprotocols pam-foxglove speaks, the newer first.
inline const std::vector<std::string>& subprotocols() {
  static const std::vector<std::string> s = {"foxglove.sdk.v1", "foxglove.websocket.v1"};
  return s;
}
// The newest subprotocol pam-foxglove speaks among the client's offered ones; nullopt: none.
std::optional<std::string> choose_subprotocol(const std::vector<std::string>& offered);

// Whether a browser page from `origin` may connect: no Origin (a program, not a page), a page of
// this host (http(s)://127.0.0.1, localhost or [::1], any port), Foxglove's app (https://app.foxglove.dev),
// or one of `allowed` (exactly, --ws-origin). Any other page is refused: the data is the rig's.
bool origin_allowed(const std::string& origin, const std::vector<std::string>& allowed);

// The server's JSON messages.
std::string server_info_json(const std::string& name, const std::string& session_id,
                             const std::map<std::string, std::string>& metadata);
std::string advertise_json(const std::vector<Channel>& channels);
// level: 0 info, 1 warning, 2 error.
std::string status_json(int level, const std::string& message);

// A Message Data frame: opcode 0x01, the subscription id (u32), the log time in ns (u64), both
// little endian, then the payload.
std::string message_frame(std::uint32_t subscription, std::uint64_t time_ns, const std::uint8_t* data, std::size_t n);

// One client's subscriptions: its ids (its choice) to channels.
class Subscriptions {
 public:
  // A text message of the client: what it asks is done; the replies (status JSON) for what cannot be
  // (a malformed message, an unknown channel or subscription, an operation pam-foxglove does not
  // offer) are returned. `channels`: the ids advertised.
  std::vector<std::string> handle(const std::string& text, const std::set<std::uint32_t>& channels);
  // The client's subscription ids of `channel` (empty: it does not subscribe to it).
  std::vector<std::uint32_t> of(std::uint32_t channel) const;
  // The channels it subscribes to.
  std::set<std::uint32_t> channels() const;
  std::size_t size() const { return by_id_.size(); }

 private:
  std::map<std::uint32_t, std::uint32_t> by_id_;  // subscription id -> channel
};

}  // namespace pam::services::foxglove
