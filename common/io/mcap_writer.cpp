// pam::io::McapWriter: see mcap_writer.hpp for the layout written (https://mcap.dev/spec).
#include "io/mcap_writer.hpp"

#include <fcntl.h>
#include <unistd.h>
#include <zstd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "io/mcap_crc.hpp"

namespace pam::io {
namespace {

// Record opcodes (spec, "Records").
constexpr uint8_t kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06,
                  kMessageIndex = 0x07, kChunkIndex = 0x08, kStatistics = 0x0B, kMetadata = 0x0C, kMetadataIndex = 0x0D,
                  kSummaryOffset = 0x0E, kDataEnd = 0x0F;
constexpr int kZstdLevel = 3;  // zstd's default, as the mcap library's
constexpr std::array<uint8_t, 8> kMagic{0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
constexpr size_t kBufferBytes = 64 * 1024;

using mcap_crc::kInit;
using mcap_crc::update;

void put_u8(std::vector<uint8_t>& b, uint8_t v) { b.push_back(v); }
void put_u16(std::vector<uint8_t>& b, uint16_t v) {
  for (int i = 0; i < 2; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
void put_u32(std::vector<uint8_t>& b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
void put_u64(std::vector<uint8_t>& b, uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
uint32_t length32(size_t n, const char* what) {
  if (n > std::numeric_limits<uint32_t>::max())
    throw std::length_error(std::string("McapWriter: ") + what + " longer than 4 GiB");
  return static_cast<uint32_t>(n);
}
// String and Bytes with a u32 length prefix.
void put_string(std::vector<uint8_t>& b, const std::string& s) {
  put_u32(b, length32(s.size(), "string"));
  b.insert(b.end(), s.begin(), s.end());
}
void put_map(std::vector<uint8_t>& b, const std::map<std::string, std::string>& m) {
  size_t bytes = 0;
  for (const auto& [k, v] : m) bytes += 8 + k.size() + v.size();
  put_u32(b, length32(bytes, "channel metadata"));
  for (const auto& [k, v] : m) {
    put_string(b, k);
    put_string(b, v);
  }
}

std::string system_error(const std::string& what, const std::string& path) {
  return "McapWriter: " + what + " '" + path + "': " + std::strerror(errno);
}

}  // namespace

McapWriter::McapWriter(const std::string& path, size_t chunk_bytes) : path_(path), chunk_bytes_(chunk_bytes) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(system_error("cannot open", path_));
  buffer_.reserve(kBufferBytes + 1024);
  crc_ = kInit;
  emit(kMagic.data(), kMagic.size());
  std::vector<uint8_t> header;
  put_string(header, "");         // profile: none of the well-known ones (ros1, ros2) fits
  put_string(header, "pam-ilc");  // library
  emit_record(kHeader, header);
}

McapWriter::~McapWriter() {
  try {
    close();
  } catch (...) {  // NOLINT(bugprone-empty-catch): a destructor must not throw; close() reports it
  }
}

void McapWriter::emit(const uint8_t* bytes, size_t n) {
  crc_ = update(crc_, bytes, n);
  offset_ += n;
  buffer_.insert(buffer_.end(), bytes, bytes + n);
  if (buffer_.size() >= kBufferBytes) flush_locked();
}

void McapWriter::emit_record(uint8_t opcode, const std::vector<uint8_t>& content) {
  std::vector<uint8_t> prefix;
  put_u8(prefix, opcode);
  put_u64(prefix, content.size());
  emit(prefix.data(), prefix.size());
  emit(content.data(), content.size());
}

void McapWriter::flush_locked() {
  if (!error_.empty()) throw std::runtime_error(error_);
  size_t done = 0;
  while (done < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) errno = EIO;
      error_ = system_error("cannot write to", path_);
      throw std::runtime_error(error_);
    }
    done += static_cast<size_t>(n);
  }
  buffer_.clear();
}

void McapWriter::check_writable() const {
  if (closed_) throw std::logic_error("McapWriter: '" + path_ + "' is already closed");
  if (!error_.empty()) throw std::runtime_error(error_ + " (an earlier write failed)");
}

uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding, const std::string& data) {
  std::lock_guard<std::mutex> lock(mutex_);
  check_writable();
  if (schemas_.size() >= std::numeric_limits<uint16_t>::max())
    throw std::length_error("McapWriter: too many schemas in '" + path_ + "'");
  schemas_.push_back({name, encoding, data});
  const auto id = static_cast<uint16_t>(schemas_.size());
  std::vector<uint8_t> content;
  put_u16(content, id);
  put_string(content, name);
  put_string(content, encoding);
  put_string(content, data);
  emit_record(kSchema, content);
  return id;
}

uint16_t McapWriter::add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                                 const std::map<std::string, std::string>& metadata) {
  std::lock_guard<std::mutex> lock(mutex_);
  check_writable();
  if (schema_id > schemas_.size())
    throw std::invalid_argument("McapWriter: channel '" + topic + "' refers to unknown schema id " +
                                std::to_string(schema_id));
  if (channels_.size() >= std::numeric_limits<uint16_t>::max())
    throw std::length_error("McapWriter: too many channels in '" + path_ + "'");
  channels_.push_back({schema_id, topic, message_encoding, metadata});
  const auto id = static_cast<uint16_t>(channels_.size());
  std::vector<uint8_t> content;
  put_u16(content, id);
  put_u16(content, schema_id);
  put_string(content, topic);
  put_string(content, message_encoding);
  put_map(content, metadata);
  emit_record(kChannel, content);
  return id;
}

void McapWriter::add_metadata(const std::string& name, const std::map<std::string, std::string>& metadata) {
  std::lock_guard<std::mutex> lock(mutex_);
  check_writable();
  std::vector<uint8_t> content;
  put_string(content, name);
  put_map(content, metadata);
  const uint64_t at = offset_;
  emit_record(kMetadata, content);
  metadata_records_.emplace_back(at, offset_ - at);
  metadata_names_.push_back(name);
  ++metadata_count_;
}

void McapWriter::write(uint16_t channel_id, uint64_t log_time_ns, uint64_t publish_time_ns, const uint8_t* data,
                       size_t size) {
  if (data == nullptr && size > 0) throw std::invalid_argument("McapWriter::write: null data with a non-zero size");
  std::lock_guard<std::mutex> lock(mutex_);
  check_writable();
  if (channel_id == 0 || channel_id > channels_.size())
    throw std::invalid_argument("McapWriter::write: unknown channel id " + std::to_string(channel_id));
  Channel& channel = channels_[channel_id - 1U];
  std::vector<uint8_t> prefix;
  put_u8(prefix, kMessage);
  put_u64(prefix, 2 + 4 + 8 + 8 + static_cast<uint64_t>(size));
  put_u16(prefix, channel_id);
  put_u32(prefix, static_cast<uint32_t>(channel.count));  // sequence: wraps after 2^32 messages
  put_u64(prefix, log_time_ns);
  put_u64(prefix, publish_time_ns);
  if (chunk_bytes_ == 0) {
    emit(prefix.data(), prefix.size());
    emit(data, size);
  } else {
    if (chunk_.empty()) chunk_start_ = chunk_end_ = log_time_ns;
    chunk_start_ = std::min(chunk_start_, log_time_ns);
    chunk_end_ = std::max(chunk_end_, log_time_ns);
    chunk_messages_[channel_id].emplace_back(log_time_ns, chunk_.size());
    chunk_.insert(chunk_.end(), prefix.begin(), prefix.end());
    chunk_.insert(chunk_.end(), data, data + size);
  }
  ++channel.count;
  first_log_time_ = messages_ == 0 ? log_time_ns : std::min(first_log_time_, log_time_ns);
  last_log_time_ = messages_ == 0 ? log_time_ns : std::max(last_log_time_, log_time_ns);
  ++messages_;
  if (chunk_bytes_ != 0 && chunk_.size() >= chunk_bytes_) write_chunk_locked();
}

void McapWriter::write_chunk_locked() {
  if (chunk_.empty()) return;
  std::vector<uint8_t> packed(ZSTD_compressBound(chunk_.size()));
  const size_t packed_size = ZSTD_compress(packed.data(), packed.size(), chunk_.data(), chunk_.size(), kZstdLevel);
  if (ZSTD_isError(packed_size) != 0U)
    throw std::runtime_error("McapWriter: zstd: " + std::string(ZSTD_getErrorName(packed_size)));
  ChunkIndex index{chunk_start_, chunk_end_, offset_, 0, {}, 0, packed_size, chunk_.size()};
  std::vector<uint8_t> content;
  put_u64(content, chunk_start_);
  put_u64(content, chunk_end_);
  put_u64(content, chunk_.size());
  put_u32(content, mcap_crc::of(chunk_.data(), chunk_.size()));
  put_string(content, "zstd");
  put_u64(content, packed_size);
  std::vector<uint8_t> prefix;
  put_u8(prefix, kChunk);
  put_u64(prefix, content.size() + packed_size);
  emit(prefix.data(), prefix.size());
  emit(content.data(), content.size());
  emit(packed.data(), packed_size);
  index.length = offset_ - index.offset;
  const uint64_t indexes_start = offset_;
  for (const auto& [id, entries] : chunk_messages_) {  // by channel id
    index.message_index_offsets[id] = offset_;
    std::vector<uint8_t> mi;
    put_u16(mi, id);
    put_u32(mi, length32(entries.size() * 16, "message index"));
    for (const auto& [t, at] : entries) {
      put_u64(mi, t);
      put_u64(mi, at);
    }
    emit_record(kMessageIndex, mi);
  }
  index.message_index_length = offset_ - indexes_start;
  chunk_indexes_.push_back(std::move(index));
  chunk_.clear();
  chunk_messages_.clear();
}

void McapWriter::flush() {
  std::lock_guard<std::mutex> lock(mutex_);
  check_writable();
  flush_locked();
}

uint64_t McapWriter::messages() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return messages_;
}

uint32_t McapWriter::chunks() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<uint32_t>(chunk_indexes_.size());
}

void McapWriter::finish_locked() {
  if (!error_.empty()) throw std::runtime_error(error_ + " (the file has no summary)");
  write_chunk_locked();
  // Data End: CRC of every byte so far, from the leading magic on.
  std::vector<uint8_t> data_end;
  put_u32(data_end, crc_ ^ kInit);
  emit_record(kDataEnd, data_end);

  // Summary section, grouped by opcode; the Summary Offset records say where each group is.
  crc_ = kInit;
  const uint64_t summary_start = offset_;
  struct Group {
    uint8_t opcode;
    uint64_t start, length;
  };
  std::vector<Group> groups;
  auto begin_group = [&](uint8_t opcode) { groups.push_back({opcode, offset_, 0}); };
  auto end_group = [&] { groups.back().length = offset_ - groups.back().start; };

  if (!schemas_.empty()) {
    begin_group(kSchema);
    for (size_t i = 0; i < schemas_.size(); ++i) {
      std::vector<uint8_t> content;
      put_u16(content, static_cast<uint16_t>(i + 1));
      put_string(content, schemas_[i].name);
      put_string(content, schemas_[i].encoding);
      put_string(content, schemas_[i].data);
      emit_record(kSchema, content);
    }
    end_group();
  }
  if (!channels_.empty()) {
    begin_group(kChannel);
    for (size_t i = 0; i < channels_.size(); ++i) {
      const Channel& c = channels_[i];
      std::vector<uint8_t> content;
      put_u16(content, static_cast<uint16_t>(i + 1));
      put_u16(content, c.schema_id);
      put_string(content, c.topic);
      put_string(content, c.message_encoding);
      put_map(content, c.metadata);
      emit_record(kChannel, content);
    }
    end_group();
  }
  begin_group(kStatistics);  // after the Channel records, as the spec requires
  std::vector<uint8_t> stats;
  put_u64(stats, messages_);
  put_u16(stats, static_cast<uint16_t>(schemas_.size()));
  put_u32(stats, static_cast<uint32_t>(channels_.size()));
  put_u32(stats, 0);  // attachment_count
  put_u32(stats, metadata_count_);
  put_u32(stats, static_cast<uint32_t>(chunk_indexes_.size()));
  put_u64(stats, first_log_time_);
  put_u64(stats, last_log_time_);
  put_u32(stats, static_cast<uint32_t>(channels_.size() * (2 + 8)));  // channel_message_counts
  for (size_t i = 0; i < channels_.size(); ++i) {
    put_u16(stats, static_cast<uint16_t>(i + 1));
    put_u64(stats, channels_[i].count);
  }
  emit_record(kStatistics, stats);
  end_group();
  if (!metadata_records_.empty()) {
    begin_group(kMetadataIndex);
    for (size_t i = 0; i < metadata_records_.size(); ++i) {
      std::vector<uint8_t> content;
      put_u64(content, metadata_records_[i].first);
      put_u64(content, metadata_records_[i].second);
      put_string(content, metadata_names_[i]);
      emit_record(kMetadataIndex, content);
    }
    end_group();
  }
  if (!chunk_indexes_.empty()) {
    begin_group(kChunkIndex);
    for (const ChunkIndex& c : chunk_indexes_) {
      std::vector<uint8_t> content;
      put_u64(content, c.start_time);
      put_u64(content, c.end_time);
      put_u64(content, c.offset);
      put_u64(content, c.length);
      put_u32(content, length32(c.message_index_offsets.size() * 10, "message index offsets"));
      for (const auto& [id, at] : c.message_index_offsets) {
        put_u16(content, id);
        put_u64(content, at);
      }
      put_u64(content, c.message_index_length);
      put_string(content, "zstd");
      put_u64(content, c.compressed_size);
      put_u64(content, c.uncompressed_size);
      emit_record(kChunkIndex, content);
    }
    end_group();
  }

  const uint64_t summary_offset_start = offset_;
  for (const Group& g : groups) {
    std::vector<uint8_t> content;
    put_u8(content, g.opcode);
    put_u64(content, g.start);
    put_u64(content, g.length);
    emit_record(kSummaryOffset, content);
  }

  // Footer; its CRC covers the summary section up to and including summary_offset_start.
  std::vector<uint8_t> footer;
  put_u8(footer, kFooter);
  put_u64(footer, 8 + 8 + 4);
  put_u64(footer, summary_start);
  put_u64(footer, summary_offset_start);
  emit(footer.data(), footer.size());
  std::vector<uint8_t> crc;
  put_u32(crc, crc_ ^ kInit);
  emit(crc.data(), crc.size());
  emit(kMagic.data(), kMagic.size());
  flush_locked();
}

void McapWriter::close() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (closed_) return;
  closed_ = true;
  std::string failure;
  try {
    finish_locked();
  } catch (const std::exception& e) {
    failure = e.what();
  }
  if (::close(fd_) != 0 && failure.empty()) failure = system_error("cannot close", path_);
  fd_ = -1;
  if (!failure.empty()) throw std::runtime_error(failure);
}

}  // namespace pam::io
