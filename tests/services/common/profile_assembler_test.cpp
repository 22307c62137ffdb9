// The receiving end of a profile transfer (the one re-assembler, for uploads and downloads): chunks
// put back in place, each checked against its checksum and its place; chunks of other transfers
// ignored. And the sending end: wire::send_profile's retries.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include "services/common/profile_assembly.hpp"
#include "services/common/wire.hpp"
#include "util/fnv1a.hpp"

namespace pam::services {
namespace {

// Two full chunks and a short one.
const std::size_t kSize = 2 * msg::CHUNK_DOUBLES + 100;

std::vector<double> profile() {
  std::vector<double> v(kSize);
  for (std::size_t i = 0; i < kSize; ++i) v[i] = 0.5 * static_cast<double>(i) - 7.0;
  return v;
}

// Chunk i of a transfer, cut as send_profile does.
msg::ProfileChunk chunk_of(const std::vector<double>& data, std::uint64_t transfer, std::uint32_t i) {
  msg::ProfileChunk c;
  wire::fill_chunk(c, 1, 3, transfer, data, i);
  return c;
}

// The assembler's input is a view of the message (wire::view).
class Assembler : public ProfileAssembler {
 public:
  bool add(const msg::ProfileChunk& c) { return ProfileAssembler::add(wire::view(c)); }
};

TEST(ProfileAssembler, IsCompleteAfterAllChunksWithTheSameData) {
  const std::vector<double> data = profile();
  Assembler a;
  a.expect(9, kSize);
  EXPECT_FALSE(a.complete());
  EXPECT_FALSE(a.add(chunk_of(data, 9, 0)));
  EXPECT_FALSE(a.add(chunk_of(data, 9, 1)));
  EXPECT_FALSE(a.complete());
  EXPECT_TRUE(a.add(chunk_of(data, 9, 2)));
  EXPECT_TRUE(a.complete());
  EXPECT_FALSE(a.bad());
  EXPECT_EQ(a.data(), data);
  // In order, the whole profile's checksum was computed on the way (pam-memory commits with it).
  ASSERT_TRUE(a.checksum().has_value());
  EXPECT_EQ(*a.checksum(), util::profile_checksum(data.data(), data.size()));
}

TEST(ProfileAssembler, ChunksOutOfOrderAndRepeatedStillComplete) {
  const std::vector<double> data = profile();
  Assembler a;
  a.expect(9, kSize);
  EXPECT_FALSE(a.add(chunk_of(data, 9, 2)));
  EXPECT_FALSE(a.add(chunk_of(data, 9, 2)));  // a repeat does not count twice
  EXPECT_FALSE(a.add(chunk_of(data, 9, 0)));
  EXPECT_TRUE(a.add(chunk_of(data, 9, 1)));
  EXPECT_EQ(a.data(), data);
  EXPECT_FALSE(a.checksum().has_value()) << "out of order: the receiver computes it from the data";
  // A new transfer in order again, after one chunk came twice: not in order either.
  a.expect(10, kSize);
  EXPECT_FALSE(a.add(chunk_of(data, 10, 0)));
  EXPECT_FALSE(a.add(chunk_of(data, 10, 0)));
  EXPECT_FALSE(a.checksum().has_value()) << "incomplete";
  EXPECT_FALSE(a.add(chunk_of(data, 10, 1)));
  EXPECT_TRUE(a.add(chunk_of(data, 10, 2)));
  EXPECT_FALSE(a.checksum().has_value());
  a.expect(11, kSize);
  for (std::uint32_t i = 0; i < 3; ++i) a.add(chunk_of(data, 11, i));
  ASSERT_TRUE(a.checksum().has_value());
  EXPECT_EQ(*a.checksum(), util::profile_checksum(data.data(), data.size()));
}

TEST(ProfileAssembler, AChunkWithABadChecksumMarksItBad) {
  const std::vector<double> data = profile();
  Assembler a;
  a.expect(9, kSize);
  msg::ProfileChunk c = chunk_of(data, 9, 1);
  c.data()[5] += 1.0;  // corrupted on the way
  EXPECT_FALSE(a.add(chunk_of(data, 9, 0)));
  EXPECT_FALSE(a.add(c));
  EXPECT_TRUE(a.bad());
  EXPECT_FALSE(a.add(chunk_of(data, 9, 1)));
  EXPECT_FALSE(a.add(chunk_of(data, 9, 2)));
  EXPECT_FALSE(a.complete());  // bad stays bad until the next expect()
}

TEST(ProfileAssembler, AChunkOfAnotherTransferIsIgnored) {
  const std::vector<double> data = profile();
  std::vector<double> other = data;
  for (double& x : other) x += 100.0;
  Assembler a;
  a.expect(9, kSize);
  EXPECT_FALSE(a.add(chunk_of(other, 8, 0)));
  EXPECT_FALSE(a.add(chunk_of(other, 8, 1)));
  EXPECT_FALSE(a.add(chunk_of(other, 8, 2)));
  EXPECT_FALSE(a.bad());
  EXPECT_FALSE(a.complete());
  EXPECT_FALSE(a.add(chunk_of(data, 9, 0)));
  EXPECT_FALSE(a.add(chunk_of(data, 9, 1)));
  EXPECT_TRUE(a.add(chunk_of(data, 9, 2)));
  EXPECT_EQ(a.data(), data);
}

TEST(ProfileAssembler, AChunkPastTheEndOrOutOfItsCountMarksItBad) {
  const std::vector<double> data = profile();
  {
    Assembler a;
    a.expect(9, kSize - 1);  // one value shorter than what is sent
    EXPECT_FALSE(a.add(chunk_of(data, 9, 2)));
    EXPECT_TRUE(a.bad());
  }
  {
    Assembler a;
    a.expect(9, kSize);
    msg::ProfileChunk c = chunk_of(data, 9, 1);
    c.chunk(3);  // of 3
    EXPECT_FALSE(a.add(c));
    EXPECT_TRUE(a.bad());
  }
  {
    Assembler a;
    a.expect(9, kSize);
    EXPECT_FALSE(a.add(chunk_of(data, 9, 0)));
    msg::ProfileChunk c = chunk_of(data, 9, 1);
    c.chunks(4);  // disagrees with the first chunk
    EXPECT_FALSE(a.add(c));
    EXPECT_TRUE(a.bad());
  }
}

TEST(ProfileAssembler, ExpectStartsAFreshTransfer) {
  const std::vector<double> data = profile();
  Assembler a;
  a.expect(9, kSize);
  msg::ProfileChunk c = chunk_of(data, 9, 0);
  c.checksum(c.checksum() + 1);
  EXPECT_FALSE(a.add(c));
  ASSERT_TRUE(a.bad());
  a.expect(10, kSize);
  EXPECT_FALSE(a.bad());
  EXPECT_FALSE(a.complete());
  EXPECT_FALSE(a.add(chunk_of(data, 10, 0)));
  EXPECT_FALSE(a.add(chunk_of(data, 10, 1)));
  EXPECT_TRUE(a.add(chunk_of(data, 10, 2)));
  EXPECT_EQ(a.data(), data);
}

TEST(ProfileAssembler, AnEmptyProfileIsOneEmptyChunk) {
  const std::vector<double> none;
  Assembler a;
  a.expect(4, 0);
  msg::ProfileChunk c;
  c.transfer_id(4);
  c.chunk(0);
  c.chunks(1);
  c.count(0);
  c.offset(0);
  c.checksum(util::profile_checksum(none.data(), 0));
  EXPECT_TRUE(a.add(c));
  EXPECT_TRUE(a.data().empty());
}

// Last in the file on purpose: if the bounds check wraps, the chunk is written before the buffer.
TEST(ProfileAssembler, AChunkWhoseOffsetWrapsAroundMarksItBad) {
  const std::vector<double> data = profile();
  Assembler a;
  a.expect(9, kSize);
  msg::ProfileChunk c = chunk_of(data, 9, 2);                // 100 values
  c.offset(std::numeric_limits<std::uint64_t>::max() - 49);  // offset + count wraps to 50
  EXPECT_FALSE(a.add(c));
  EXPECT_TRUE(a.bad());
}

TEST(ProfileAssembler, AChunkOfAnotherLineageOrIterationMarksItBad) {
  const std::vector<double> data = profile();
  Assembler a;
  a.expect(9, kSize, 1, 3);  // chunk_of cuts for lineage 1, iteration 3
  EXPECT_FALSE(a.add(chunk_of(data, 9, 0)));
  EXPECT_FALSE(a.bad());
  msg::ProfileChunk c = chunk_of(data, 9, 1);
  c.iteration(4);
  EXPECT_EQ(a.offer(wire::view(c)), ChunkResult::Rejected);
  EXPECT_TRUE(a.bad());
  EXPECT_NE(a.why().find("does not belong to this transfer"), std::string::npos);
  // Without a lineage and iteration given, the first chunk's are the transfer's.
  Assembler b;
  b.expect(9, kSize);
  c = chunk_of(data, 9, 0);
  c.lineage_id(5);
  EXPECT_EQ(b.offer(wire::view(c)), ChunkResult::Accepted);
  EXPECT_EQ(b.lineage_id(), 5u);
  EXPECT_EQ(b.offer(wire::view(chunk_of(data, 9, 1))), ChunkResult::Rejected);  // lineage 1
}

TEST(SendProfile, CutsTheProfileAndRetriesAWriteThatFailsUntilItIsTaken) {
  const std::vector<double> data = profile();
  std::vector<msg::ProfileChunk> sent;
  int refusals = 2, pauses = 0;
  auto write = [&](const msg::ProfileChunk& c) {
    if (refusals > 0) {
      --refusals;
      return false;
    }
    sent.push_back(c);
    return true;
  };
  EXPECT_TRUE(wire::send_profile(
      write, [&] { ++pauses; }, 1, 3, 9, data));
  EXPECT_EQ(pauses, 2);
  ASSERT_EQ(sent.size(), 3u);
  Assembler a;
  a.expect(9, kSize);
  for (const auto& c : sent) a.add(c);
  EXPECT_TRUE(a.complete());
  EXPECT_EQ(a.data(), data);
}

TEST(SendProfile, GivesUpAfterFiveHundredRefusalsOfOneChunk) {
  int writes = 0, pauses = 0;
  EXPECT_FALSE(wire::send_profile([&](const msg::ProfileChunk&) { return ++writes, false; }, [&] { ++pauses; }, 1, 3, 9,
                                  profile()));
  EXPECT_EQ(writes, 500);
  EXPECT_EQ(pauses, 500);
}

}  // namespace
}  // namespace pam::services
