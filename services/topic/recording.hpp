// Record and replay of a rig's topics (pamctl record / pamctl replay), apart from DDS: which topics
// a recording holds, the schema of each type (the IDL file it is defined in, MCAP encoding
// "omgidl"), the file's channels, and the pacing of a replay. topic_app.cpp subscribes, serializes
// (CDR with its encapsulation header, MCAP message encoding "cdr") and publishes around these.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/mcap_writer.hpp"
#include "services/topic/topic_tool.hpp"

namespace pam::services::topic {

// The topics of a recording: the monitoring ones (what a dashboard may read) and the plant's
// commands (valve/command, trial/command, operator/command: the recorder identity reads them, a
// dashboard may not), or with `all` every topic of the catalogue (the profile transfers too: ~31 MB
// per iteration each way at 0.1 ms).
std::vector<TopicInfo> recorded_topics(bool all);

// The idl/ file that defines `type` (pam::msg::PlantState -> pam_plant.idl); throws
// std::invalid_argument for a type of no pam-ilc file.
std::string idl_file_of(const std::string& type);
// That file's text: the MCAP schema of the type.
std::string schema_of(const std::string& type);
// The type in ROS 2's message language (idl_schema.hpp), made from that file; nullopt when a member
// has no ros2msg type.
std::optional<std::string> ros2msg_schema_of(const std::string& type);

// An MCAP file of one rig's topics: one schema per type, one channel per topic, made when the
// recorder subscribes (so a topic with no message still has its channel), and a Metadata record
// "pam-ilc" with the rig and how the run was started (`args`, one argument per line).
class Recording {
 public:
  Recording(const std::string& path, const std::string& rig, const std::string& args);
  // The channel of pam/<rig>/<t.what>, made on first use.
  uint16_t channel(const TopicInfo& t);
  void write(uint16_t channel, uint64_t log_time_ns, uint64_t publish_time_ns, const uint8_t* cdr, size_t n) {
    writer_.write(channel, log_time_ns, publish_time_ns, cdr, n);
  }
  void flush() { writer_.flush(); }
  void close() { writer_.close(); }
  uint64_t messages() const { return writer_.messages(); }

 private:
  io::McapWriter writer_;
  std::string rig_;
  std::map<std::string, uint16_t> schemas_, channels_;
};

// A channel of a recording as the replay sees it: the full topic name and its catalogue entry.
struct ReplayChannel {
  std::string topic;  // pam/<rig>/<what>
  TopicInfo info;
};
// The catalogue entry of a recorded channel, checked: the topic is pam/<rig>/<what> of the
// catalogue, the schema's name is that topic's type and the encoding cdr. The reason otherwise.
std::optional<std::string> check_channel(const std::string& topic, const std::string& schema_name,
                                         const std::string& message_encoding, ReplayChannel& out);

// When a message goes out in a replay: log times are kept apart by their difference divided by
// `rate` (1: as recorded; 2: twice as fast); rate 0: as fast as the readers take them.
class ReplayClock {
 public:
  explicit ReplayClock(double rate) : rate_(rate) {}
  // Seconds after the first message at which the message logged at `log_time_ns` is due.
  double due(uint64_t log_time_ns);

 private:
  double rate_;
  std::optional<uint64_t> first_;
};

// Why a replay may not use `domain` (nullopt: it may): it is the domain of a live run (`live`, the
// domain of the run pamctl started last while it runs), or a writer of the recording's rig is
// already there (`writers_seen` > 0, found by discovery before publishing anything).
std::optional<std::string> replay_domain_refusal(int domain, std::optional<int> live, std::size_t writers_seen,
                                                 const std::string& rig);

}  // namespace pam::services::topic
