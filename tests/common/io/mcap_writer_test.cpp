// McapWriter: files read back record by record with a minimal reader written here from the spec
// (https://mcap.dev/spec), independent of the writer's code (chunks decompressed with libzstd).
#include "io/mcap_writer.hpp"

#include <gtest/gtest.h>
#include <zstd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace pam::io {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<uint8_t>;

const Bytes kMagic{0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum Op : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

std::string temp_path(const std::string& name) {
  const fs::path dir = fs::path(PAM_TEST_DATA_DIR) / "io_mcap_writer_test";
  fs::create_directories(dir);
  return (dir / name).string();
}

Bytes read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Bitwise CRC-32 (IEEE), written independently of the writer's table-driven one.
uint32_t crc32(const uint8_t* p, size_t n) {
  uint32_t crc = 0xFFFFFFFFU;
  for (size_t i = 0; i < n; ++i) {
    crc ^= p[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320U & (0U - (crc & 1U)));
  }
  return ~crc;
}

// Little-endian field reader over one record's content; throws past the end.
struct Cursor {
  const Bytes& b;
  size_t pos, end;
  uint64_t le(int bytes) {
    if (pos + static_cast<size_t>(bytes) > end) throw std::runtime_error("field past the end of the record");
    uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v |= static_cast<uint64_t>(b[pos++]) << (8 * i);
    return v;
  }
  uint8_t u8() { return static_cast<uint8_t>(le(1)); }
  uint16_t u16() { return static_cast<uint16_t>(le(2)); }
  uint32_t u32() { return static_cast<uint32_t>(le(4)); }
  uint64_t u64() { return le(8); }
  Bytes bytes(size_t n) {
    if (pos + n > end) throw std::runtime_error("bytes past the end of the record");
    Bytes out(b.begin() + static_cast<std::ptrdiff_t>(pos), b.begin() + static_cast<std::ptrdiff_t>(pos + n));
    pos += n;
    return out;
  }
  std::string str() {
    const Bytes s = bytes(u32());
    return std::string(s.begin(), s.end());
  }
  std::map<std::string, std::string> str_map() {
    const size_t stop = pos + u32();
    std::map<std::string, std::string> m;
    while (pos < stop) {
      std::string k = str();
      m[k] = str();
    }
    return m;
  }
  size_t left() const { return end - pos; }
};

struct Record {
  uint8_t opcode;
  uint64_t offset;  // of the opcode byte, from the start of the file
  uint64_t length;  // whole record: opcode + length field + content
  Cursor content(const Bytes& file) const { return Cursor{file, offset + 9, offset + length}; }
};

struct Parsed {
  Bytes file;
  std::vector<Record> records;  // Header ... Footer
  std::vector<uint8_t> opcodes() const {
    std::vector<uint8_t> ops;
    for (const Record& r : records) ops.push_back(r.opcode);
    return ops;
  }
  const Record* at(uint64_t offset) const {
    for (const Record& r : records)
      if (r.offset == offset) return &r;
    return nullptr;
  }
};

// Magic, then <opcode u8><length u64><content> records up to the Footer, then magic.
Parsed parse(const std::string& path) {
  Parsed p{read_file(path), {}};
  const Bytes& f = p.file;
  if (f.size() < 2 * kMagic.size() || !std::equal(kMagic.begin(), kMagic.end(), f.begin()))
    throw std::runtime_error("no leading magic in " + path);
  size_t pos = kMagic.size();
  while (true) {
    if (pos + 9 > f.size()) throw std::runtime_error("record header past the end at " + std::to_string(pos));
    Cursor c{f, pos + 1, pos + 9};
    const uint64_t length = 9 + c.u64();
    if (pos + length > f.size()) throw std::runtime_error("record past the end at " + std::to_string(pos));
    p.records.push_back({f[pos], pos, length});
    pos += length;
    if (p.records.back().opcode == kFooter) break;
  }
  if (f.size() - pos != kMagic.size() || !std::equal(kMagic.begin(), kMagic.end(), f.begin() + static_cast<long>(pos)))
    throw std::runtime_error("no trailing magic right after the Footer in " + path);
  return p;
}

// A chunk's records, decompressed (zstd) or as they are ("").
Bytes chunk_records(const Parsed& p, const Record& chunk) {
  Cursor c = chunk.content(p.file);
  c.u64();
  c.u64();
  const uint64_t uncompressed = c.u64();
  const uint32_t crc = c.u32();
  const std::string compression = c.str();
  const Bytes packed = c.bytes(c.u64());
  Bytes out(uncompressed);
  if (compression == "zstd") {
    const size_t n = ZSTD_decompress(out.data(), out.size(), packed.data(), packed.size());
    if (ZSTD_isError(n) != 0U || n != uncompressed) throw std::runtime_error("a chunk that does not decompress");
  } else {
    out = packed;
  }
  if (crc != crc32(out.data(), out.size())) throw std::runtime_error("a chunk's CRC");
  return out;
}

// The content of every Message record, in file order: in the data section or inside its chunks.
std::vector<Bytes> message_contents(const Parsed& p) {
  std::vector<Bytes> out;
  for (const Record& r : p.records) {
    if (r.opcode == kMessage) {
      Cursor c = r.content(p.file);
      out.push_back(c.bytes(c.left()));
    } else if (r.opcode == kChunk) {
      const Bytes inner = chunk_records(p, r);
      for (size_t pos = 0; pos < inner.size();) {
        Cursor h{inner, pos + 1, pos + 9};
        const uint64_t n = h.u64();
        if (inner[pos] != kMessage) throw std::runtime_error("a chunk record that is not a message");
        Cursor m{inner, pos + 9, pos + 9 + n};
        out.push_back(m.bytes(n));
        pos += 9 + n;
      }
    }
  }
  return out;
}

struct Written {
  uint16_t channel;
  uint64_t log_time, publish_time;
  Bytes data;
};

TEST(McapWriter, TestCrcMatchesTheStandardCheckValue) {
  const std::string check = "123456789";
  EXPECT_EQ(crc32(reinterpret_cast<const uint8_t*>(check.data()), check.size()), 0xCBF43926U);
}

// Unchunked (chunk size 0: as earlier releases wrote, and what replay still reads).
TEST(McapWriter, WritesRecordsSummaryStatisticsAndOffsets) {
  const std::string path = temp_path("three_channels.mcap");
  const std::string idl_a = "module pam { struct A { double x; }; };";
  const std::string idl_b = "module pam { struct B { long n; string s; }; };";
  std::vector<Written> written;
  std::vector<uint16_t> schemas, channels;
  {
    McapWriter w(path, 0);
    schemas.push_back(w.add_schema("pam::A", "omgidl", idl_a));
    schemas.push_back(w.add_schema("pam::B", "omgidl", idl_b));
    channels.push_back(w.add_channel(schemas[0], "rt/joint_state", "cdr", {{"qos", "reliable"}, {"rate", "1000"}}));
    channels.push_back(w.add_channel(schemas[0], "rt/joint_command", "cdr"));
    channels.push_back(w.add_channel(schemas[1], "rt/status", "cdr", {{"durability", "transient_local"}}));
    // Log times out of order on purpose: the Statistics must hold the minimum and maximum.
    const uint64_t times[] = {5000, 1000, 9000, 3000, 7000, 2000, 8000};
    for (size_t i = 0; i < std::size(times); ++i) {
      const uint16_t ch = channels[i % 2 == 0 ? 0 : (i % 3 == 0 ? 2 : 1)];
      Bytes data(3 + i, static_cast<uint8_t>(0xA0 + i));
      written.push_back({ch, times[i], times[i] - 10, data});
      w.write(ch, times[i], times[i] - 10, data.data(), data.size());
    }
    EXPECT_EQ(w.messages(), written.size());
    w.close();
  }
  ASSERT_EQ(schemas, (std::vector<uint16_t>{1, 2}));
  ASSERT_EQ(channels, (std::vector<uint16_t>{1, 2, 3}));

  const Parsed p = parse(path);
  const Bytes& f = p.file;

  // The record sequence.
  std::vector<uint8_t> expected{kHeader, kSchema, kSchema, kChannel, kChannel, kChannel};
  expected.insert(expected.end(), written.size(), kMessage);
  expected.insert(expected.end(), {kDataEnd, kSchema, kSchema, kChannel, kChannel, kChannel, kStatistics,
                                   kSummaryOffset, kSummaryOffset, kSummaryOffset, kFooter});
  ASSERT_EQ(p.opcodes(), expected);

  Cursor header = p.records[0].content(f);
  EXPECT_EQ(header.str(), "");
  EXPECT_EQ(header.str(), "pam-ilc");
  EXPECT_EQ(header.left(), 0U);

  Cursor schema_b = p.records[2].content(f);
  EXPECT_EQ(schema_b.u16(), 2);
  EXPECT_EQ(schema_b.str(), "pam::B");
  EXPECT_EQ(schema_b.str(), "omgidl");
  EXPECT_EQ(schema_b.str(), idl_b);
  EXPECT_EQ(schema_b.left(), 0U);

  Cursor channel_1 = p.records[3].content(f);
  EXPECT_EQ(channel_1.u16(), 1);
  EXPECT_EQ(channel_1.u16(), 1);
  EXPECT_EQ(channel_1.str(), "rt/joint_state");
  EXPECT_EQ(channel_1.str(), "cdr");
  EXPECT_EQ(channel_1.str_map(), (std::map<std::string, std::string>{{"qos", "reliable"}, {"rate", "1000"}}));
  EXPECT_EQ(channel_1.left(), 0U);
  Cursor channel_3 = p.records[5].content(f);
  EXPECT_EQ(channel_3.u16(), 3);
  EXPECT_EQ(channel_3.u16(), 2);
  EXPECT_EQ(channel_3.str(), "rt/status");

  // Messages: fields as written, each channel's sequence counting from 0.
  std::map<uint16_t, uint64_t> per_channel;
  for (size_t i = 0; i < written.size(); ++i) {
    SCOPED_TRACE("message " + std::to_string(i));
    Cursor m = p.records[6 + i].content(f);
    EXPECT_EQ(m.u16(), written[i].channel);
    EXPECT_EQ(m.u32(), per_channel[written[i].channel]++);
    EXPECT_EQ(m.u64(), written[i].log_time);
    EXPECT_EQ(m.u64(), written[i].publish_time);
    EXPECT_EQ(m.bytes(m.left()), written[i].data);
  }
  ASSERT_EQ(per_channel.size(), 3U);  // every channel got messages

  // Data End: CRC of every byte before it.
  const Record& data_end = p.records[6 + written.size()];
  Cursor de = data_end.content(f);
  EXPECT_EQ(de.u32(), crc32(f.data(), data_end.offset));
  EXPECT_EQ(de.left(), 0U);

  // The summary's Schema and Channel records repeat the data section's, byte for byte.
  const size_t summary = 7 + written.size();
  for (size_t i = 0; i < 5; ++i) {
    const Record& original = p.records[1 + i];
    const Record& copy = p.records[summary + i];
    ASSERT_EQ(copy.length, original.length);
    EXPECT_TRUE(std::equal(f.begin() + static_cast<long>(original.offset),
                           f.begin() + static_cast<long>(original.offset + original.length),
                           f.begin() + static_cast<long>(copy.offset)))
        << "summary record " << i;
  }

  // Statistics.
  Cursor st = p.records[summary + 5].content(f);
  EXPECT_EQ(st.u64(), written.size());  // message_count
  EXPECT_EQ(st.u16(), 2);               // schema_count
  EXPECT_EQ(st.u32(), 3U);              // channel_count
  EXPECT_EQ(st.u32(), 0U);              // attachment_count
  EXPECT_EQ(st.u32(), 0U);              // metadata_count
  EXPECT_EQ(st.u32(), 0U);              // chunk_count
  const auto [first, last] = std::minmax_element(
      written.begin(), written.end(), [](const Written& a, const Written& b) { return a.log_time < b.log_time; });
  EXPECT_EQ(st.u64(), first->log_time);
  EXPECT_EQ(st.u64(), last->log_time);
  EXPECT_EQ(st.u32(), 3U * (2 + 8));
  std::map<uint16_t, uint64_t> counts;
  while (st.left() > 0) {
    const uint16_t id = st.u16();
    counts[id] = st.u64();
  }
  EXPECT_EQ(counts, per_channel);

  // Summary Offsets: one per group, each pointing at the group's first record and spanning it.
  const Record& footer_record = p.records.back();
  Cursor footer = footer_record.content(f);
  const uint64_t summary_start = footer.u64();
  const uint64_t summary_offset_start = footer.u64();
  const uint32_t summary_crc = footer.u32();
  EXPECT_EQ(footer.left(), 0U);
  EXPECT_EQ(summary_start, p.records[summary].offset);
  EXPECT_EQ(summary_offset_start, p.records[summary + 6].offset);
  EXPECT_EQ(summary_crc, crc32(f.data() + summary_start, footer_record.offset + 9 + 16 - summary_start));

  std::map<uint8_t, size_t> group_sizes;
  for (size_t i = summary; i < summary + 6; ++i) ++group_sizes[p.records[i].opcode];
  std::vector<uint8_t> groups;
  for (size_t i = summary + 6; i < summary + 9; ++i) {
    Cursor so = p.records[i].content(f);
    const uint8_t opcode = so.u8();
    const uint64_t start = so.u64(), length = so.u64();
    SCOPED_TRACE("group of opcode " + std::to_string(opcode));
    groups.push_back(opcode);
    const Record* r = p.at(start);
    ASSERT_NE(r, nullptr) << "group_start " << start << " is not the start of a record";
    EXPECT_GE(start, summary_start);
    uint64_t spanned = 0;
    size_t n = 0;
    for (; r != nullptr && spanned < length; r = p.at(r->offset + r->length), ++n) {
      EXPECT_EQ(r->opcode, opcode);
      spanned += r->length;
    }
    EXPECT_EQ(spanned, length);
    EXPECT_EQ(n, group_sizes[opcode]);
    if (r != nullptr) {
      EXPECT_NE(r->opcode, opcode) << "the group goes on past group_length";
    }
  }
  EXPECT_EQ(groups, (std::vector<uint8_t>{kSchema, kChannel, kStatistics}));
}

// Chunked, as the recorder writes: zstd Chunk records, each followed by a Message Index per channel
// in it; the summary's Chunk Indexes and Metadata Index point at them; Statistics count the chunks.
TEST(McapWriter, WritesZstdChunksWithMessageAndChunkIndexes) {
  const std::string path = temp_path("chunked.mcap");
  std::vector<Written> written;
  {
    McapWriter w(path, 200);  // a chunk every 5 or 6 messages of 10 bytes
    const uint16_t s = w.add_schema("pam::A", "omgidl", "module pam { struct A { double x; }; };");
    const uint16_t a = w.add_channel(s, "rt/a", "cdr");
    const uint16_t b = w.add_channel(s, "rt/b", "cdr");
    w.add_metadata("pam-ilc", {{"args", "--set rig=r"}});
    for (uint64_t i = 0; i < 23; ++i) {
      const uint16_t ch = i % 3 == 0 ? b : a;
      const Bytes data(10, static_cast<uint8_t>(i));
      written.push_back({ch, 1000 + 10 * i, 990 + 10 * i, data});
      w.write(ch, 1000 + 10 * i, 990 + 10 * i, data.data(), data.size());
    }
    w.close();
    EXPECT_EQ(w.chunks(), 5U);  // 23 messages of 41 bytes, a chunk once 200 bytes are in it
  }
  const Parsed p = parse(path);
  const Bytes& f = p.file;
  std::vector<const Record*> chunks;
  std::map<const Record*, std::vector<const Record*>> indexes;  // each chunk's Message Indexes
  const Record* metadata = nullptr;
  std::vector<const Record*> chunk_index_records;
  const Record* statistics = nullptr;
  std::vector<uint8_t> groups;
  for (const Record& r : p.records) {
    if (r.opcode == kChunk) chunks.push_back(&r);
    if (r.opcode == kMessageIndex) {
      ASSERT_FALSE(chunks.empty()) << "a Message Index before any chunk";
      indexes[chunks.back()].push_back(&r);
    }
    if (r.opcode == kMetadata) metadata = &r;
    if (r.opcode == kChunkIndex) chunk_index_records.push_back(&r);
    if (r.opcode == kStatistics) statistics = &r;
    if (r.opcode == kSummaryOffset) groups.push_back(r.content(f).u8());
    EXPECT_NE(r.opcode, kMessage) << "a message outside the chunks";
  }
  ASSERT_EQ(chunks.size(), 5U);
  ASSERT_EQ(chunk_index_records.size(), chunks.size());
  EXPECT_EQ(groups, (std::vector<uint8_t>{kSchema, kChannel, kStatistics, kMetadataIndex, kChunkIndex}));

  size_t next_message = 0;
  for (size_t k = 0; k < chunks.size(); ++k) {
    SCOPED_TRACE("chunk " + std::to_string(k));
    const Record& chunk = *chunks[k];
    Cursor c = chunk.content(f);
    const uint64_t start = c.u64(), end = c.u64(), uncompressed = c.u64();
    c.u32();
    EXPECT_EQ(c.str(), "zstd");
    const uint64_t compressed = c.u64();
    const Bytes inner = chunk_records(p, chunk);  // checks the CRC too
    // Its messages, as written and in order; the Message Indexes give each one's time and offset.
    std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> expected_index;
    uint64_t lo = UINT64_MAX, hi = 0;
    for (size_t pos = 0; pos < inner.size(); ++next_message) {
      ASSERT_LT(next_message, written.size());
      const Written& want = written[next_message];
      Cursor h{inner, pos + 1, pos + 9};
      const uint64_t n = h.u64();
      Cursor m{inner, pos + 9, pos + 9 + n};
      EXPECT_EQ(m.u16(), want.channel);
      m.u32();
      EXPECT_EQ(m.u64(), want.log_time);
      EXPECT_EQ(m.u64(), want.publish_time);
      EXPECT_EQ(m.bytes(m.left()), want.data);
      expected_index[want.channel].emplace_back(want.log_time, pos);
      lo = std::min(lo, want.log_time);
      hi = std::max(hi, want.log_time);
      pos += 9 + n;
    }
    EXPECT_EQ(start, lo);
    EXPECT_EQ(end, hi);
    std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> index;
    std::map<uint16_t, uint64_t> index_offsets;
    for (const Record* mi : indexes[&chunk]) {
      Cursor x = mi->content(f);
      const uint16_t ch = x.u16();
      index_offsets[ch] = mi->offset;
      const uint32_t bytes = x.u32();
      EXPECT_EQ(bytes, x.left());
      while (x.left() > 0) {
        const uint64_t t = x.u64();
        index[ch].emplace_back(t, x.u64());
      }
    }
    EXPECT_EQ(index, expected_index);
    // Its Chunk Index.
    Cursor ci = chunk_index_records[k]->content(f);
    EXPECT_EQ(ci.u64(), start);
    EXPECT_EQ(ci.u64(), end);
    EXPECT_EQ(ci.u64(), chunk.offset);
    EXPECT_EQ(ci.u64(), chunk.length);
    const uint32_t map_bytes = ci.u32();
    EXPECT_EQ(map_bytes, index_offsets.size() * 10);
    std::map<uint16_t, uint64_t> offsets;
    for (uint32_t i = 0; i < map_bytes / 10; ++i) {
      const uint16_t ch = ci.u16();
      offsets[ch] = ci.u64();
    }
    EXPECT_EQ(offsets, index_offsets);
    const Record* last_index = indexes[&chunk].back();
    EXPECT_EQ(ci.u64(), last_index->offset + last_index->length - (chunk.offset + chunk.length));
    EXPECT_EQ(ci.str(), "zstd");
    EXPECT_EQ(ci.u64(), compressed);
    EXPECT_EQ(ci.u64(), uncompressed);
    EXPECT_EQ(ci.left(), 0U);
  }
  EXPECT_EQ(next_message, written.size());
  // Statistics: 23 messages, 1 metadata record, 5 chunks.
  ASSERT_NE(statistics, nullptr);
  Cursor st = statistics->content(f);
  EXPECT_EQ(st.u64(), written.size());
  st.u16();
  st.u32();
  EXPECT_EQ(st.u32(), 0U);  // attachments
  EXPECT_EQ(st.u32(), 1U);  // metadata
  EXPECT_EQ(st.u32(), 5U);  // chunks
  // The Metadata Index points at the Metadata record.
  ASSERT_NE(metadata, nullptr);
  for (const Record& r : p.records) {
    if (r.opcode != kMetadataIndex) continue;
    Cursor mi = r.content(f);
    EXPECT_EQ(mi.u64(), metadata->offset);
    EXPECT_EQ(mi.u64(), metadata->length);
    EXPECT_EQ(mi.str(), "pam-ilc");
  }
}

TEST(McapWriter, EmptyFileIsComplete) {
  const std::string path = temp_path("empty.mcap");
  McapWriter(path).close();
  const Parsed p = parse(path);
  ASSERT_EQ(p.opcodes(), (std::vector<uint8_t>{kHeader, kDataEnd, kStatistics, kSummaryOffset, kFooter}));
  Cursor st = p.records[2].content(p.file);
  EXPECT_EQ(st.u64(), 0U);
  EXPECT_EQ(st.u16(), 0U);
  EXPECT_EQ(st.u32(), 0U);
  st.bytes(12);
  EXPECT_EQ(st.u64(), 0U);  // message_start_time: zero without messages
  EXPECT_EQ(st.u64(), 0U);
  EXPECT_EQ(st.u32(), 0U);  // no channel counts
  Cursor so = p.records[3].content(p.file);
  EXPECT_EQ(so.u8(), kStatistics);
  EXPECT_EQ(so.u64(), p.records[2].offset);
  EXPECT_EQ(so.u64(), p.records[2].length);
}

TEST(McapWriter, MessageLargerThanTheBufferRoundTrips) {
  Bytes big(300 * 1024);
  for (size_t i = 0; i < big.size(); ++i) big[i] = static_cast<uint8_t>(i * 7 + i / 251);
  for (const size_t chunk : {size_t{0}, McapWriter::kDefaultChunkBytes, size_t{1000}}) {
    SCOPED_TRACE("chunks of " + std::to_string(chunk) + " bytes");
    const std::string path = temp_path("large.mcap");
    {
      McapWriter w(path, chunk);
      const uint16_t ch = w.add_channel(0, "rt/blob", "cdr");
      w.write(ch, 1, 1, big.data(), big.size());
      w.write(ch, 2, 2, nullptr, 0);
    }
    const std::vector<Bytes> m = message_contents(parse(path));
    ASSERT_EQ(m.size(), 2U);
    EXPECT_EQ(Bytes(m[0].begin() + 22, m[0].end()), big);
    EXPECT_EQ(m[1].size(), 22U);
  }
}

TEST(McapWriter, ConcurrentWritersLoseNothing) {
  const std::string path = temp_path("threads.mcap");
  constexpr int kThreads = 4, kEach = 10000;
  constexpr size_t kPayload = 200;
  {
    McapWriter w(path);
    std::vector<uint16_t> ids;
    for (int t = 0; t < kThreads; ++t) ids.push_back(w.add_channel(0, "rt/t" + std::to_string(t), "cdr"));
    std::atomic<int> ready{0};
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t)
      threads.emplace_back([&w, &ready, id = ids[static_cast<size_t>(t)]] {
        for (++ready; ready < kThreads;) std::this_thread::yield();  // start together
        for (uint32_t i = 0; i < kEach; ++i) {
          uint8_t payload[kPayload];  // long enough for the writes to overlap often without the lock
          for (size_t k = 0; k < kPayload; ++k) payload[k] = static_cast<uint8_t>(id * 31 + i + k);
          w.write(id, 1000U + i, 1000U + i, payload, sizeof payload);
        }
      });
    for (auto& th : threads) th.join();
    EXPECT_EQ(w.messages(), static_cast<uint64_t>(kThreads * kEach));
  }
  const Parsed p = parse(path);
  std::map<uint16_t, uint32_t> next;
  for (const Bytes& content : message_contents(p)) {  // zstd chunks of 1 MiB: 8 MiB of messages
    Cursor m{content, 0, content.size()};
    const uint16_t id = m.u16();
    const uint32_t seq = m.u32();
    ASSERT_EQ(seq, next[id]++) << "channel " << id;
    EXPECT_EQ(m.u64(), 1000U + seq);
    m.u64();
    const Bytes payload = m.bytes(m.left());
    ASSERT_EQ(payload.size(), kPayload);
    for (size_t k = 0; k < kPayload; ++k)
      ASSERT_EQ(payload[k], static_cast<uint8_t>(id * 31 + seq + k)) << "channel " << id;
  }
  ASSERT_EQ(next.size(), static_cast<size_t>(kThreads));
  for (const auto& [id, n] : next) EXPECT_EQ(n, static_cast<uint32_t>(kEach)) << "channel " << id;
}

TEST(McapWriter, OpenFailureNamesThePathAndTheReason) {
  const std::string path = temp_path("no_such_folder/sub/run.mcap");
  try {
    McapWriter w(path);
    FAIL() << "opened " << path;
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(std::strerror(ENOENT)), std::string::npos) << what;
  }
  EXPECT_FALSE(fs::exists(path));
}

TEST(McapWriter, CloseTwiceIsHarmless) {
  const std::string path = temp_path("close_twice.mcap");
  McapWriter w(path);
  const uint16_t ch = w.add_channel(0, "rt/x", "cdr");
  const uint8_t byte = 42;
  w.write(ch, 1, 1, &byte, 1);
  w.close();
  const Bytes after_first = read_file(path);
  EXPECT_NO_THROW(w.close());
  EXPECT_EQ(read_file(path), after_first);
  EXPECT_NO_THROW(parse(path));
  EXPECT_EQ(w.messages(), 1U);
  EXPECT_THROW(w.write(ch, 2, 2, &byte, 1), std::logic_error);
  EXPECT_THROW(w.add_channel(0, "rt/y", "cdr"), std::logic_error);
}

TEST(McapWriter, RejectsUnknownIds) {
  const std::string path = temp_path("unknown_ids.mcap");
  McapWriter w(path);
  const uint16_t schema = w.add_schema("pam::A", "omgidl", "struct A { double x; };");
  EXPECT_THROW(w.add_channel(static_cast<uint16_t>(schema + 1), "rt/x", "cdr"), std::invalid_argument);
  const uint16_t ch = w.add_channel(schema, "rt/x", "cdr");
  const uint8_t byte = 1;
  EXPECT_THROW(w.write(0, 1, 1, &byte, 1), std::invalid_argument);
  EXPECT_THROW(w.write(static_cast<uint16_t>(ch + 1), 1, 1, &byte, 1), std::invalid_argument);
  EXPECT_THROW(w.write(ch, 1, 1, nullptr, 4), std::invalid_argument);
  EXPECT_EQ(w.messages(), 0U);
  w.close();
  const std::vector<uint8_t> ops = parse(path).opcodes();
  EXPECT_EQ(std::count(ops.begin(), ops.end(), kChannel), 2);  // data section + summary
  EXPECT_EQ(std::count(ops.begin(), ops.end(), kMessage), 0);
}

TEST(McapWriter, DiskFullThrowsWithTheReason) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  McapWriter w("/dev/full");
  const uint16_t ch = w.add_channel(0, "rt/x", "cdr");
  Bytes data(4096);  // not compressible: the chunks stay as large as what was written
  uint32_t x = 12345;
  std::string what;
  try {
    for (int i = 0; i < 512; ++i) {  // 2 MiB: past a chunk, each message new (zstd finds repeats)
      for (uint8_t& b : data) b = static_cast<uint8_t>((x = x * 1664525U + 1013904223U) >> 24);
      w.write(ch, 1, 1, data.data(), data.size());
    }
  } catch (const std::runtime_error& e) {
    what = e.what();
  }
  EXPECT_NE(what.find("/dev/full"), std::string::npos) << what;
  EXPECT_NE(what.find(std::strerror(ENOSPC)), std::string::npos) << what;
  EXPECT_THROW(w.write(ch, 1, 1, data.data(), data.size()), std::runtime_error);
  EXPECT_THROW(w.close(), std::runtime_error);  // the file has no summary: say so
  EXPECT_NO_THROW(w.close());
}

}  // namespace
}  // namespace pam::io
