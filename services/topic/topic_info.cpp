// pamctl record --info and --recover: a recording's channels and counts, and a whole copy of one cut short.
#include "services/topic/topic_files.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>
#include "io/mcap_reader.hpp"
#include "io/mcap_writer.hpp"
#include "services/common/service_main.hpp"
#include "services/topic/recording.hpp"
#include "services/topic/topic_dds.hpp"

namespace pam::services::topic {

int info_main(const std::string& file, bool args_only) {
  try {
    io::McapReader in(file);
    std::map<uint16_t, uint64_t> counts;
    uint64_t first = 0, last = 0, n = 0;
    while (auto m = in.next()) {
      ++counts[m->channel_id];
      if (n++ == 0) first = m->log_time;
      last = m->log_time;
    }
    const auto meta = in.metadata().find("pam-ilc");
    if (args_only) {
      if (meta != in.metadata().end() && meta->second.count("args"))
        std::printf("%s\n", meta->second.at("args").c_str());
      return 0;
    }
    std::printf("%s: %llu messages over %.1f s%s\n", file.c_str(), static_cast<unsigned long long>(n),
                n ? static_cast<double>(last - first) * 1e-9 : 0.0, in.truncated() ? " (cut short: no summary)" : "");
    std::printf("%-48s %-32s %9s\n", "channel", "schema", "messages");
    for (const auto& [id, c] : in.channels())
      std::printf("%-48s %-32s %9llu\n", c.topic.c_str(), c.schema_id ? in.schemas().at(c.schema_id).name.c_str() : "-",
                  static_cast<unsigned long long>(counts[id]));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pam-topic: %s\n", e.what());
    return 1;
  }
}

int recover_main(const std::string& file, const std::string& out_file) {
  try {
    // Never over the recording itself, nor over another file: what is there stays.
    if (std::filesystem::exists(out_file))
      throw std::runtime_error(out_file + " exists: name another file with --out (or remove it)");
    io::McapReader in(file);
    io::McapWriter out(out_file);
    std::map<uint16_t, uint16_t> schema_ids, channel_ids;  // the recording's -> the new file's
    auto channel = [&](uint16_t id) {
      if (const auto it = channel_ids.find(id); it != channel_ids.end()) return it->second;
      const io::McapReader::Channel& c = in.channels().at(id);
      uint16_t schema = 0;
      if (c.schema_id != 0 && !schema_ids.count(c.schema_id)) {
        const io::McapReader::Schema& sc = in.schemas().at(c.schema_id);
        schema_ids[c.schema_id] = out.add_schema(sc.name, sc.encoding, sc.data);
      }
      if (c.schema_id != 0) schema = schema_ids.at(c.schema_id);
      return channel_ids[id] = out.add_channel(schema, c.topic, c.message_encoding, c.metadata);
    };
    uint64_t n = 0;
    while (auto m = in.next()) {
      out.write(channel(m->channel_id), m->log_time, m->publish_time, m->data.data(), m->data.size());
      ++n;
    }
    for (const auto& [id, c] : in.channels()) channel(id);  // the channels without messages too
    for (const auto& [name, map] : in.metadata()) out.add_metadata(name, map);
    out.close();
    std::printf("pamctl record --recover: %llu messages of %zu channels from %s (%s) into %s, with its summary\n",
                static_cast<unsigned long long>(n), channel_ids.size(), file.c_str(),
                in.truncated() ? "cut short: read up to its last whole chunk" : "it was whole", out_file.c_str());
    return n > 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pam-topic: %s\n", e.what());
    return 1;
  }
}

}  // namespace pam::services::topic
