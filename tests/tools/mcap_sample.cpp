// pam_mcap_sample OUT [CHUNK_BYTES]: writes an MCAP file with pam::io::McapWriter (2 schemas, 3
// channels, one of them without messages, timestamps of today's magnitude; zstd chunks of
// CHUNK_BYTES, default 1 KiB so that there are several; 0: unchunked, as earlier releases wrote) and
// prints, as JSON on stdout, what it wrote in the shape tests/tools/mcap_check.js prints, for
// mcap_reference_check.sh to compare.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "io/mcap_writer.hpp"

namespace {

struct ChannelSpec {
  std::string topic;
  size_t schema;  // index into the schemas
  std::map<std::string, std::string> metadata;
  int messages;
};

std::string quoted(const std::string& s) { return "\"" + s + "\""; }  // the names below need no escaping

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2 && argc != 3) {
    std::fprintf(stderr, "usage: pam_mcap_sample OUT.mcap [CHUNK_BYTES]\n");
    return 2;
  }
  const size_t chunk_bytes = argc == 3 ? std::strtoull(argv[2], nullptr, 10) : 1024;
  const std::vector<std::pair<std::string, std::string>> schemas{
      {"pam::JointState", "module pam { struct JointState { double angle; double velocity; }; };"},
      {"pam::Status", "module pam { struct Status { unsigned long iteration; string state; }; };"}};
  const std::vector<ChannelSpec> channels{
      {"rt/pam/joint_state", 0, {{"reliability", "best_effort"}}, 120},
      {"rt/pam/joint_command", 0, {}, 37},
      {"rt/pam/status", 1, {{"durability", "transient_local"}, {"reliability", "reliable"}}, 0}};
  const uint64_t t0 = 1'765'000'000'000'000'000ULL;  // 2025-12, in ns: past 2^53, as real stamps are

  std::ostringstream json;
  try {
    pam::io::McapWriter w(argv[1], chunk_bytes);
    std::vector<uint16_t> schema_ids;
    json << "{\"header\":{\"profile\":\"\",\"library\":\"pam-ilc\"},\"schemas\":[";
    for (size_t i = 0; i < schemas.size(); ++i) {
      schema_ids.push_back(w.add_schema(schemas[i].first, "omgidl", schemas[i].second));
      json << (i ? "," : "") << "{\"id\":" << schema_ids.back() << ",\"name\":" << quoted(schemas[i].first)
           << ",\"encoding\":\"omgidl\",\"dataLength\":" << schemas[i].second.size() << "}";
    }
    json << "],\"channels\":[";
    std::vector<uint16_t> channel_ids;
    int total = 0;
    for (size_t i = 0; i < channels.size(); ++i) {
      const ChannelSpec& c = channels[i];
      channel_ids.push_back(w.add_channel(schema_ids[c.schema], c.topic, "cdr", c.metadata));
      json << (i ? "," : "") << "{\"id\":" << channel_ids.back() << ",\"topic\":" << quoted(c.topic)
           << ",\"schemaId\":" << schema_ids[c.schema] << ",\"messageEncoding\":\"cdr\",\"metadata\":{";
      bool first = true;
      for (const auto& [k, v] : c.metadata) {
        json << (first ? "" : ",") << quoted(k) << ":" << quoted(v);
        first = false;
      }
      json << "},\"messageCount\":" << c.messages << ",\"messagesRead\":" << c.messages << "}";
      total += c.messages;
    }
    // Interleaved as a recorder sees them: message k of channel i at t0 + 1 ms * k + i us.
    uint64_t first_time = 0, last_time = 0;
    bool any = false;
    for (int k = 0;; ++k) {
      bool wrote = false;
      for (size_t i = 0; i < channels.size(); ++i) {
        if (k >= channels[i].messages) continue;
        const uint64_t t = t0 + static_cast<uint64_t>(k) * 1'000'000ULL + i * 1'000ULL;
        std::vector<uint8_t> payload(16 + i * 8, static_cast<uint8_t>(k + static_cast<int>(i)));
        w.write(channel_ids[i], t, t - 250'000ULL, payload.data(), payload.size());
        first_time = any ? std::min(first_time, t) : t;
        last_time = any ? std::max(last_time, t) : t;
        any = wrote = true;
      }
      if (!wrote) break;
    }
    w.close();
    json << "],\"messages\":" << total << ",\"messagesRead\":" << w.messages()
         << ",\"messagesIndexed\":" << (w.chunks() > 0 ? w.messages() : 0)
         << ",\"statistics\":{\"schemaCount\":" << schemas.size() << ",\"channelCount\":" << channels.size()
         << ",\"chunkCount\":" << w.chunks() << ",\"messageStartTime\":\"" << first_time << "\",\"messageEndTime\":\""
         << last_time << "\"},\"chunkIndexes\":" << w.chunks() << "}";
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pam_mcap_sample: %s\n", e.what());
    return 1;
  }
  std::printf("%s\n", json.str().c_str());
  return 0;
}
