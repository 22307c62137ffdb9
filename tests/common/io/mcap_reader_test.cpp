// McapReader: what McapWriter wrote reads back the same (schemas, channels, every message in
// order), chunked (zstd) or not; a file cut short reads up to its last whole record or chunk;
// chunks written by hand here from the spec, uncompressed and zstd, are read, another compression
// is refused by name, and so is a chunk whose CRC or declared size is wrong; a file that is not
// MCAP is refused.
#include "io/mcap_reader.hpp"

#include <gtest/gtest.h>
#include <zstd.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/mcap_writer.hpp"

namespace pam::io {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<uint8_t>;

std::string temp_path(const std::string& name) {
  const fs::path dir = fs::path(PAM_TEST_DATA_DIR) / "io_mcap_reader_test";
  fs::create_directories(dir);
  return (dir / name).string();
}

void le(Bytes& b, uint64_t v, int n) {
  for (int i = 0; i < n; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
void str(Bytes& b, const std::string& s) {
  le(b, s.size(), 4);
  b.insert(b.end(), s.begin(), s.end());
}
// Writes the first `n` bytes of `b` (all of them by default) to `path`.
void write_file(const std::string& path, const Bytes& b, size_t n = SIZE_MAX) {
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<long>(std::min(n, b.size())));
}
Bytes record(uint8_t op, const Bytes& content) {
  Bytes r{op};
  le(r, content.size(), 8);
  r.insert(r.end(), content.begin(), content.end());
  return r;
}

std::string write_sample(const std::string& name, size_t chunk_bytes = McapWriter::kDefaultChunkBytes) {
  const std::string path = temp_path(name);
  McapWriter w(path, chunk_bytes);
  const uint16_t s = w.add_schema("pam::msg::PlantState", "omgidl",
                                  "module pam { module msg { struct PlantState { double x1; }; }; };");
  const uint16_t a = w.add_channel(s, "pam/r/plant/state", "cdr", {{"profile", "per_sample"}});
  const uint16_t b = w.add_channel(0, "pam/r/health", "cdr");
  w.add_metadata("pam-ilc", {{"rig", "r"}, {"args", "--set\nrig=r"}});
  for (uint8_t i = 0; i < 5; ++i) {
    const uint8_t data[3] = {i, static_cast<uint8_t>(i + 1), 7};
    w.write(i % 2 ? b : a, 1000 + i, 900 + i, data, sizeof data);
  }
  w.close();
  return path;
}

Bytes read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return Bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
// The offset of the middle of the `nth` record of `opcode` in a file's data section, read by hand
// (0 if there is none).
size_t middle_of(const Bytes& b, uint8_t opcode, int nth) {
  size_t pos = 8;
  int seen = 0;
  while (pos + 9 <= b.size()) {
    uint64_t n = 0;
    for (int i = 0; i < 8; ++i) n |= static_cast<uint64_t>(b[pos + 1 + static_cast<size_t>(i)]) << (8 * i);
    if (b[pos] == opcode && ++seen == nth) return pos + 9 + n / 2;
    pos += 9 + n;
  }
  return 0;
}

TEST(McapReader, ReadsBackWhatTheWriterWrote) {
  for (const size_t chunk : {McapWriter::kDefaultChunkBytes, size_t{0}, size_t{40}}) {
    SCOPED_TRACE("chunks of " + std::to_string(chunk) + " bytes");
    McapReader r(write_sample("sample.mcap", chunk));
    std::vector<McapReader::Message> got;
    while (auto m = r.next()) got.push_back(*m);
    ASSERT_EQ(got.size(), 5u);
    EXPECT_FALSE(r.truncated());
    ASSERT_EQ(r.schemas().size(), 1u);
    EXPECT_EQ(r.schemas().at(1).name, "pam::msg::PlantState");
    EXPECT_EQ(r.schemas().at(1).encoding, "omgidl");
    ASSERT_EQ(r.channels().size(), 2u);
    EXPECT_EQ(r.channels().at(1).topic, "pam/r/plant/state");
    EXPECT_EQ(r.channels().at(1).metadata.at("profile"), "per_sample");
    EXPECT_EQ(r.channels().at(2).schema_id, 0);
    EXPECT_EQ(r.metadata().at("pam-ilc").at("args"), "--set\nrig=r");
    for (uint8_t i = 0; i < 5; ++i) {
      EXPECT_EQ(got[i].channel_id, i % 2 ? 2 : 1);
      EXPECT_EQ(got[i].log_time, 1000u + i);
      EXPECT_EQ(got[i].publish_time, 900u + i);
      EXPECT_EQ(got[i].sequence, i / 2u);  // each channel counts its own
      EXPECT_EQ(got[i].data, (Bytes{i, static_cast<uint8_t>(i + 1), 7}));
    }
  }
}

TEST(McapReader, AFileCutShortReadsUpToItsLastWholeRecord) {
  const Bytes b = read_all(write_sample("whole.mcap", 0));  // unchunked: messages are records of the file
  // Magic 8, Header 9 + 4 + 0 + 4 + 7, Schema, Channel, Channel, then messages of 9 + 2+4+8+8+3 = 34 bytes.
  const std::string cut = temp_path("cut.mcap");
  const size_t first_message = 8 + 9 + 4 + 4 + 7;
  const size_t cut_at = middle_of(b, 0x05, 3);  // in the middle of the third message
  ASSERT_GT(cut_at, first_message);
  write_file(cut, b, cut_at);
  McapReader r(cut);
  int n = 0;
  while (r.next()) ++n;
  EXPECT_EQ(n, 2);
  EXPECT_TRUE(r.truncated());
}

// A chunked file cut in its second chunk (a recorder killed): the first chunk's messages, then the end.
TEST(McapReader, AChunkedFileCutShortReadsUpToItsLastWholeChunk) {
  const Bytes b = read_all(write_sample("whole_chunked.mcap", 60));  // a chunk every 2 messages of 34 bytes
  const size_t cut_at = middle_of(b, 0x06, 2);                       // in the middle of the second chunk
  ASSERT_GT(cut_at, 0u);
  const std::string cut = temp_path("cut_chunked.mcap");
  write_file(cut, b, cut_at);
  McapReader r(cut);
  std::vector<uint64_t> times;
  while (auto m = r.next()) times.push_back(m->log_time);
  EXPECT_EQ(times, (std::vector<uint64_t>{1000, 1001}));
  EXPECT_TRUE(r.truncated());
}

// What McapReader says when it refuses `file` (written as `name`) on its way to the end; "" if it
// read it all.
std::string refusal(const Bytes& file, const std::string& name) {
  const std::string path = temp_path(name);
  write_file(path, file);
  McapReader r(path);
  try {
    while (r.next()) {
    }
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

// One chunk holding a schema, a channel and a message; `crc` is its uncompressed_crc (0: none).
Bytes chunk_file(const std::string& compression, uint32_t crc = 0) {
  Bytes inner;
  Bytes schema;
  le(schema, 1, 2);
  str(schema, "T");
  str(schema, "omgidl");
  str(schema, "struct T { long a; };");
  Bytes channel;
  le(channel, 3, 2);
  le(channel, 1, 2);
  str(channel, "pam/r/x");
  str(channel, "cdr");
  le(channel, 0, 4);  // empty metadata map
  Bytes message;
  le(message, 3, 2);
  le(message, 0, 4);
  le(message, 42, 8);
  le(message, 41, 8);
  message.push_back(0xAB);
  for (const Bytes& r : {record(0x03, schema), record(0x04, channel), record(0x05, message)})
    inner.insert(inner.end(), r.begin(), r.end());
  Bytes records = inner;
  if (compression == "zstd") {
    records.resize(ZSTD_compressBound(inner.size()));
    records.resize(ZSTD_compress(records.data(), records.size(), inner.data(), inner.size(), 3));
  }
  Bytes chunk;
  le(chunk, 42, 8);
  le(chunk, 42, 8);
  le(chunk, inner.size(), 8);
  le(chunk, crc, 4);
  str(chunk, compression);
  le(chunk, records.size(), 8);
  chunk.insert(chunk.end(), records.begin(), records.end());
  Bytes file{0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
  const Bytes c = record(0x06, chunk), end = record(0x0F, Bytes(4, 0));
  file.insert(file.end(), c.begin(), c.end());
  file.insert(file.end(), end.begin(), end.end());
  return file;
}

TEST(McapReader, ReadsUncompressedAndZstdChunksAndRefusesAnotherCompressionByName) {
  for (const std::string compression : {"", "zstd"}) {
    SCOPED_TRACE("compression '" + compression + "'");
    const std::string path = temp_path("chunk.mcap");
    write_file(path, chunk_file(compression));
    McapReader r(path);
    const auto m = r.next();
    ASSERT_TRUE(m.has_value());
    EXPECT_EQ(m->channel_id, 3);
    EXPECT_EQ(m->log_time, 42u);
    EXPECT_EQ(m->data, Bytes{0xAB});
    EXPECT_EQ(r.channels().at(3).topic, "pam/r/x");
    EXPECT_FALSE(r.next().has_value());
    EXPECT_FALSE(r.truncated());
  }
  const std::string why = refusal(chunk_file("lz4"), "lz4.mcap");
  EXPECT_NE(why.find("compressed with 'lz4'"), std::string::npos) << "an lz4 chunk: '" << why << "'";
}

TEST(McapReader, AChunkWhoseCrcOrZstdSizeIsWrongIsRefused) {
  const std::string crc = refusal(chunk_file("zstd", 0x12345678), "bad_crc.mcap");
  EXPECT_NE(crc.find("CRC"), std::string::npos) << "a chunk with a wrong CRC: '" << crc << "'";
  // uncompressed_size (byte 8 + 9 + 16 of the file) one more than the zstd frame declares.
  Bytes b = chunk_file("zstd");
  ++b[8 + 9 + 16];
  const std::string size = refusal(b, "bad_size.mcap");
  EXPECT_NE(size.find("does not declare"), std::string::npos) << "a zstd chunk of another size: '" << size << "'";
}

// Issue 26: declared sizes are checked against what is there before anything is allocated. A
// 17-byte file (the magic, an opcode, a length of 4 GiB) once asked for 4 GiB: it is a file cut
// short. A chunk that declares another uncompressed size than its records' is refused, and so is a
// record inside a chunk that runs past the chunk's end.
TEST(McapReader, DeclaredSizesAreCheckedBeforeAnythingIsAllocated) {
  const std::string tiny = temp_path("tiny.mcap");
  Bytes t{0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n', 0x05};
  le(t, uint64_t{1} << 32, 8);
  ASSERT_EQ(t.size(), 17u);
  write_file(tiny, t);
  McapReader r(tiny);
  EXPECT_FALSE(r.next().has_value());
  EXPECT_TRUE(r.truncated());
  // A chunk whose uncompressed_size (offset 16 of its content, after the 9-byte record header
  // and the 8-byte magic: byte 8 + 9 + 16 of the file) says 4 GiB.
  Bytes c = chunk_file("");
  for (int i = 0; i < 8; ++i) c[static_cast<size_t>(8 + 9 + 16 + i)] = i == 4 ? 1 : 0;
  const std::string big = refusal(c, "big_chunk.mcap");
  EXPECT_NE(big.find("declares 4294967296"), std::string::npos) << "a chunk declaring 4 GiB: '" << big << "'";
  // The schema record inside the chunk declares more bytes than the chunk holds.
  Bytes d = chunk_file("");
  const size_t records = 8 + 9 + 8 + 8 + 8 + 4 + 4 + 8;  // the chunk's fields before its records
  d[records + 1] = 0xFF;                                 // the first inner record's length, low byte
  d[records + 2] = 0xFF;
  const std::string past = temp_path("past_chunk.mcap");
  write_file(past, d);
  McapReader p(past);
  EXPECT_THROW(p.next(), std::runtime_error);
}

TEST(McapReader, AFileThatIsNotMcapIsRefused) {
  const std::string p = temp_path("not.mcap");
  std::ofstream(p) << "iteration,J\n1,0.5\n";
  EXPECT_THROW(McapReader{p}, std::runtime_error);
  EXPECT_THROW(McapReader{temp_path("missing.mcap")}, std::runtime_error);
}

}  // namespace
}  // namespace pam::io
