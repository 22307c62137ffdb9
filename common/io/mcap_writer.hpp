// pam::io::McapWriter: a small writer of MCAP files (the container Foxglove, PlotJuggler and the
// mcap tools open), for recording timestamped messages. It knows nothing of DDS: the caller hands it
// schema text, topic names and already-serialized message bytes.
//
// Spec: https://mcap.dev/spec (major version 0). What a file holds, in order (as the mcap library
// writes it by default):
//   magic               0x89 'M' 'C' 'A' 'P' '0' '\r' '\n'
//   Header      (0x01)  profile "", library "pam-ilc"
//   data section        Schema (0x03), Channel (0x04) and Metadata (0x0C) records as they are added;
//                       the messages in Chunk records (0x06) of about `chunk_bytes` (1 MiB) of
//                       records, zstd-compressed, each followed by one Message Index (0x07) per
//                       channel in it (log time and offset of each message)
//   Data End    (0x0F)  CRC32 of every byte from the start of the file up to this record
//   summary section     every Schema, every Channel, one Statistics (0x0B) record (message, schema,
//                       channel, metadata and chunk counts, first and last log_time, per-channel
//                       message counts), a Metadata Index (0x0D) per Metadata record and a Chunk
//                       Index (0x08) per chunk, grouped by opcode as the spec requires
//   Summary Offset (0x0E) one per group above: its opcode, start offset and byte length
//   Footer      (0x02)  summary_start, summary_offset_start, CRC32 of the summary section
//   magic
// Each record is <opcode u8><content length u64><content>; integers are little endian, strings
// and maps are u32-length-prefixed.
//
// Indexed readers (McapIndexedReader, the Foxglove app) follow the chunk indexes; stream readers
// read the chunks in file order. A file cut short (crash, kill -9) lacks the summary and footer:
// its data section is whole up to the last chunk written (McapReader reads it; `pamctl record
// --recover` writes a whole file from it). With `chunk_bytes` 0 the messages are written as Message
// records (0x05) in the data section, unchunked, as pam-ilc wrote them before.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace pam::io {

class McapWriter {
 public:
  static constexpr size_t kDefaultChunkBytes = 1 << 20;  // the mcap library's default chunk size

  // Creates (or truncates) `path` and writes the magic and the Header. A chunk is written once its
  // records reach `chunk_bytes` (0: no chunks). Throws std::runtime_error naming the path and the
  // system's reason if it cannot be opened.
  explicit McapWriter(const std::string& path, size_t chunk_bytes = kDefaultChunkBytes);
  // Calls close(); an error is swallowed here, so call close() yourself to see it.
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Each returns the new record's id (1, 2, ...). `encoding` is e.g. "omgidl", `data` the schema
  // text; `message_encoding` is e.g. "cdr". add_channel throws std::invalid_argument for a
  // schema_id that was never returned by add_schema (0 means "no schema" and is allowed).
  uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  uint16_t add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                       const std::map<std::string, std::string>& metadata = {});

  // A Metadata record (0x0C): a named map of strings, e.g. how the recorded run was started.
  void add_metadata(const std::string& name, const std::map<std::string, std::string>& metadata);

  // Appends a Message record; its sequence is the channel's own counter (0, 1, ...).
  // Thread-safe. Throws std::invalid_argument for an unknown channel, std::logic_error after
  // close(), std::runtime_error if the file cannot be written (e.g. disk full).
  void write(uint16_t channel_id, uint64_t log_time_ns, uint64_t publish_time_ns, const uint8_t* data, size_t size);

  // Hands buffered bytes to the operating system (the writer buffers up to 64 KiB); the chunk being
  // filled stays open (a file cut short loses at most that chunk).
  void flush();

  // Writes Data End, the summary, the Summary Offsets, the Footer and the closing magic, then closes
  // the file. A second call does nothing. Throws std::runtime_error if the end of the file cannot
  // be written, or if an earlier write failed (the file then has no summary).
  void close();

  uint64_t messages() const;
  uint32_t chunks() const;  // chunks written so far
  const std::string& path() const { return path_; }

 private:
  struct Schema {
    std::string name, encoding, data;
  };
  struct Channel {
    uint16_t schema_id;
    std::string topic, message_encoding;
    std::map<std::string, std::string> metadata;
    uint64_t count = 0;
  };

  struct ChunkIndex {
    uint64_t start_time, end_time, offset, length;
    std::map<uint16_t, uint64_t> message_index_offsets;
    uint64_t message_index_length, compressed_size, uncompressed_size;
  };

  void emit(const uint8_t* bytes, size_t n);
  void write_chunk_locked();  // the open chunk, compressed, and its message indexes
  void emit_record(uint8_t opcode, const std::vector<uint8_t>& content);
  void flush_locked();
  void check_writable() const;
  void finish_locked();

  const std::string path_;
  int fd_ = -1;
  bool closed_ = false;
  std::string error_;              // set by the first failed write; the file is then unusable
  std::vector<uint8_t> buffer_;    // bytes emitted but not yet written
  uint64_t offset_ = 0;            // bytes emitted since the start of the file
  uint32_t crc_ = 0;               // running CRC32 (data section, then summary section)
  std::vector<Schema> schemas_;    // id = index + 1
  std::vector<Channel> channels_;  // id = index + 1
  uint64_t messages_ = 0;
  uint32_t metadata_count_ = 0;
  uint64_t first_log_time_ = 0, last_log_time_ = 0;
  std::vector<std::pair<uint64_t, uint64_t>> metadata_records_;  // (offset, length) of each Metadata
  std::vector<std::string> metadata_names_;
  const size_t chunk_bytes_;
  std::vector<uint8_t> chunk_;  // the open chunk's records, uncompressed
  uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_messages_;  // (log_time, offset)
  std::vector<ChunkIndex> chunk_indexes_;
  mutable std::mutex mutex_;
};

}  // namespace pam::io
