// pam::io::McapReader: reads back the MCAP files pam-ilc records (pam::io::McapWriter), for replay.
// It reads the data section in file order: Schema (0x03), Channel (0x04), Metadata (0x0C) and
// Message (0x05) records, also inside Chunk records (0x06), zstd-compressed (as pam-ilc and the mcap
// library write them) or not; a chunk's CRC is checked when not 0; other compressions are refused
// with a message naming them. Other records are skipped. It stops at Data End (0x0F), or at the end
// of the file: a file cut short (the recorder was killed) reads up to its last whole record (its last
// whole chunk), and truncated() says so. No record is allocated larger than what is left of the
// file, and no chunk larger than its zstd frame declares, nor over 256 MiB. Spec: https://mcap.dev/spec.
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace pam::io {

class McapReader {
 public:
  struct Schema {
    uint16_t id = 0;
    std::string name, encoding, data;
  };
  struct Channel {
    uint16_t id = 0, schema_id = 0;
    std::string topic, message_encoding;
    std::map<std::string, std::string> metadata;
  };
  struct Message {
    uint16_t channel_id = 0;
    uint32_t sequence = 0;
    uint64_t log_time = 0, publish_time = 0;
    std::vector<uint8_t> data;
  };

  // Opens `path` and checks the magic. Throws std::runtime_error naming the path and the reason.
  explicit McapReader(const std::string& path);
  ~McapReader();
  McapReader(const McapReader&) = delete;
  McapReader& operator=(const McapReader&) = delete;

  // The next message in file order (schemas and channels met on the way are kept); nullopt at the
  // end. Throws std::runtime_error for a malformed record or chunk, and for a message
  // of a channel never defined before it.
  std::optional<Message> next();

  const std::map<uint16_t, Schema>& schemas() const { return schemas_; }
  const std::map<uint16_t, Channel>& channels() const { return channels_; }
  // Metadata records (0x0C) met so far, by name.
  const std::map<std::string, std::map<std::string, std::string>>& metadata() const { return metadata_; }
  // The file ended inside a record or before Data End.
  bool truncated() const { return truncated_; }

 private:
  bool read_record(uint8_t& opcode, std::vector<uint8_t>& content);
  // Handles one record; true (and `out` set) for a message.
  bool handle(uint8_t opcode, const std::vector<uint8_t>& content, Message& out);

  std::string path_;
  std::FILE* file_ = nullptr;
  uint64_t file_size_ = 0;  // a record larger than what is left of it is never allocated
  bool done_ = false, truncated_ = false;
  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, Channel> channels_;
  std::map<std::string, std::map<std::string, std::string>> metadata_;
  std::vector<uint8_t> chunk_;  // the records of the chunk being read
  size_t chunk_pos_ = 0;
};

}  // namespace pam::io
