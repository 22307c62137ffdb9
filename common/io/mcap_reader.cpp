#include "io/mcap_reader.hpp"

#include <sys/stat.h>
#include <zstd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "io/mcap_crc.hpp"

namespace pam::io {

namespace {

constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
constexpr uint64_t kMaxChunkBytes = uint64_t{256} << 20;  // pam-ilc writes 1 MiB; the mcap library's largest is 32 MiB

// Bounds-checked little-endian reads over one record's content.
class Cursor {
 public:
  Cursor(const uint8_t* data, size_t size, const char* what) : d_(data), size_(size), what_(what) {}
  Cursor(const std::vector<uint8_t>& b, const char* what) : Cursor(b.data(), b.size(), what) {}
  uint8_t u8() { return static_cast<uint8_t>(take(1)); }
  uint16_t u16() { return static_cast<uint16_t>(take(2)); }
  uint32_t u32() { return static_cast<uint32_t>(take(4)); }
  uint64_t u64() { return take(8); }
  std::string str() {
    const uint32_t n = u32();
    need(n);
    std::string s(reinterpret_cast<const char*>(d_ + pos_), n);
    pos_ += n;
    return s;
  }
  std::map<std::string, std::string> map() {
    const uint32_t bytes = u32();
    need(bytes);
    const size_t end = pos_ + bytes;
    std::map<std::string, std::string> m;
    while (pos_ < end) {
      std::string k = str();
      m[k] = str();
    }
    if (pos_ != end) fail("a map's length does not match its entries");
    return m;
  }
  std::vector<uint8_t> rest() {
    std::vector<uint8_t> r(d_ + pos_, d_ + size_);
    pos_ = size_;
    return r;
  }
  size_t pos() const { return pos_; }
  void need(uint64_t n) const {
    if (n > size_ - pos_) fail("a field runs past the end of its record");
  }
  [[noreturn]] void fail(const std::string& why) const {
    throw std::runtime_error(std::string("mcap: ") + what_ + ": " + why);
  }

 private:
  uint64_t take(int n) {
    need(static_cast<uint64_t>(n));
    uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= static_cast<uint64_t>(d_[pos_ + static_cast<size_t>(i)]) << (8 * i);
    pos_ += static_cast<size_t>(n);
    return v;
  }
  const uint8_t* d_;
  size_t size_;
  size_t pos_ = 0;
  const char* what_;
};

}  // namespace

McapReader::McapReader(const std::string& path) : path_(path) {
  file_ = std::fopen(path.c_str(), "rb");
  if (!file_) throw std::runtime_error("mcap: cannot open " + path + ": " + std::strerror(errno));
  uint8_t magic[8];
  if (std::fread(magic, 1, 8, file_) != 8 || std::memcmp(magic, kMagic, 8) != 0) {
    std::fclose(file_);
    file_ = nullptr;
    throw std::runtime_error("mcap: " + path + " is not an MCAP file (its first 8 bytes are not the MCAP magic)");
  }
  struct stat st {};
  if (::fstat(::fileno(file_), &st) != 0 || !S_ISREG(st.st_mode)) {
    std::fclose(file_);
    file_ = nullptr;
    throw std::runtime_error("mcap: " + path + " is not a regular file");
  }
  file_size_ = static_cast<uint64_t>(st.st_size);
}

McapReader::~McapReader() {
  if (file_) std::fclose(file_);
}

bool McapReader::read_record(uint8_t& opcode, std::vector<uint8_t>& content) {
  if (chunk_pos_ < chunk_.size()) {  // inside a chunk: read in place (no copy of what is left of it)
    Cursor r(chunk_.data() + chunk_pos_, chunk_.size() - chunk_pos_, "chunk record");
    opcode = r.u8();
    const uint64_t n = r.u64();
    r.need(n);
    const uint8_t* at = chunk_.data() + chunk_pos_ + 9;
    content.assign(at, at + n);
    chunk_pos_ += 9 + n;
    return true;
  }
  uint8_t head[9];
  const size_t got = std::fread(head, 1, 9, file_);
  if (got == 0) {
    truncated_ = true;  // no Data End
    return false;
  }
  if (got < 9) {
    truncated_ = true;
    return false;
  }
  opcode = head[0];
  uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= static_cast<uint64_t>(head[1 + i]) << (8 * i);
  // A record is never larger than what is left of the file: checked before anything is allocated
  // (a 17-byte file once asked for 4 GiB). One that runs past the end is a file cut short.
  const long at = std::ftell(file_);
  if (at < 0 || n > file_size_ - static_cast<uint64_t>(at)) {
    truncated_ = true;
    return false;
  }
  content.resize(n);
  if (n > 0 && std::fread(content.data(), 1, n, file_) != n) {
    truncated_ = true;
    return false;
  }
  return true;
}

bool McapReader::handle(uint8_t opcode, const std::vector<uint8_t>& content, Message& out) {
  switch (opcode) {
    case 0x03: {  // Schema
      Cursor c(content, "Schema");
      Schema s;
      s.id = c.u16();
      s.name = c.str();
      s.encoding = c.str();
      s.data = c.str();
      schemas_[s.id] = s;
      return false;
    }
    case 0x04: {  // Channel
      Cursor c(content, "Channel");
      Channel ch;
      ch.id = c.u16();
      ch.schema_id = c.u16();
      ch.topic = c.str();
      ch.message_encoding = c.str();
      ch.metadata = c.map();
      if (ch.schema_id != 0 && !schemas_.count(ch.schema_id))
        c.fail("channel " + ch.topic + " names schema " + std::to_string(ch.schema_id) + ", never defined");
      channels_[ch.id] = ch;
      return false;
    }
    case 0x05: {  // Message
      Cursor c(content, "Message");
      out.channel_id = c.u16();
      out.sequence = c.u32();
      out.log_time = c.u64();
      out.publish_time = c.u64();
      out.data = c.rest();
      if (!channels_.count(out.channel_id))
        c.fail("a message of channel " + std::to_string(out.channel_id) + ", never defined");
      return true;
    }
    case 0x06: {  // Chunk
      Cursor c(content, "Chunk");
      c.u64();  // message_start_time
      c.u64();  // message_end_time
      const uint64_t uncompressed = c.u64();
      const uint32_t crc = c.u32();
      const std::string compression = c.str();
      const uint64_t n = c.u64();
      c.need(n);
      const uint8_t* records = content.data() + c.pos();
      if (compression.empty()) {
        if (uncompressed != n)
          c.fail("an uncompressed chunk of " + std::to_string(n) + " bytes declares " + std::to_string(uncompressed));
        chunk_.assign(records, records + n);
      } else if (compression == "zstd") {
        // The declared size is checked against zstd's own frame header and a bound before anything
        // is allocated: a few bytes must not make the reader ask for gigabytes.
        const unsigned long long framed = ZSTD_getFrameContentSize(records, n);
        if (framed == ZSTD_CONTENTSIZE_ERROR || framed == ZSTD_CONTENTSIZE_UNKNOWN || framed != uncompressed)
          c.fail("a zstd chunk whose frame does not declare its " + std::to_string(uncompressed) + " bytes");
        if (uncompressed > kMaxChunkBytes)
          c.fail("a chunk of " + std::to_string(uncompressed) + " bytes uncompressed (at most " +
                 std::to_string(kMaxChunkBytes) + ")");
        chunk_.resize(uncompressed);
        const size_t got = ZSTD_decompress(chunk_.data(), chunk_.size(), records, n);
        if (ZSTD_isError(got) != 0U || got != uncompressed)
          c.fail(std::string("a zstd chunk that does not decompress: ") +
                 (ZSTD_isError(got) != 0U ? ZSTD_getErrorName(got) : "short"));
      } else {
        c.fail("a chunk compressed with '" + compression + "': pam-ilc reads zstd and uncompressed chunks");
      }
      if (crc != 0 && mcap_crc::of(chunk_.data(), chunk_.size()) != crc)
        c.fail("a chunk whose records do not match its CRC");
      chunk_pos_ = 0;
      return false;
    }
    case 0x0C: {  // Metadata
      Cursor c(content, "Metadata");
      std::string name = c.str();
      metadata_[name] = c.map();
      return false;
    }
    case 0x0F:  // Data End
      done_ = true;
      return false;
    default:  // Header, indexes, attachments, metadata...: not needed to replay
      return false;
  }
}

std::optional<McapReader::Message> McapReader::next() {
  uint8_t opcode = 0;
  std::vector<uint8_t> content;
  Message m;
  while (!done_) {
    if (!read_record(opcode, content)) {
      done_ = true;
      break;
    }
    if (handle(opcode, content, m)) return m;
  }
  return std::nullopt;
}

}  // namespace pam::io
