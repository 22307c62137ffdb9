// pam-memory's request handling apart from DDS, over a real store file: lineages, uploads
// assembled from checksummed chunks, what makes a transfer fail, commits and loads.
// (Over 15 KB: one case per way a transfer or a commit can fail, over one fixture.)
#include "services/memory/memory_server.hpp"
#include "support/process_rss.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "config/experiment_config.hpp"
#include "math/law_factory.hpp"
#include "sim/sim_runner.hpp"
#include "store/profile_store.hpp"

#include <sqlite3.h>

namespace pam::services {
namespace {

namespace fs = std::filesystem;

// A lineage of 4 samples x 3 doubles: a profile of 12 values.
constexpr std::uint32_t kWidth = 3;
constexpr std::uint64_t kSamples = 4;
constexpr std::size_t kSize = kWidth * kSamples;

std::vector<double> profile(double base) {
  std::vector<double> v(kSize);
  for (std::size_t i = 0; i < kSize; ++i) v[i] = base + 0.25 * static_cast<double>(i);
  return v;
}

// The chunks of one upload, `per` doubles each (the last one shorter), pointing into data.
std::vector<Chunk> cut(std::uint64_t lineage, std::uint32_t iteration, std::uint64_t transfer,
                       const std::vector<double>& data, std::size_t per) {
  const std::size_t chunks = (data.size() + per - 1) / per;
  std::vector<Chunk> out;
  for (std::size_t i = 0; i < chunks; ++i) {
    Chunk c;
    c.lineage_id = lineage;
    c.iteration = iteration;
    c.transfer_id = transfer;
    c.chunk = static_cast<std::uint32_t>(i);
    c.chunks = static_cast<std::uint32_t>(chunks);
    c.offset = i * per;
    c.count = static_cast<std::uint32_t>(std::min(per, data.size() - i * per));
    c.data = data.data() + c.offset;
    c.checksum = store::profile_checksum(c.data, c.count);
    out.push_back(c);
  }
  return out;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

class MemoryServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(PAM_TEST_DATA_DIR) /
           ("memory_server_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    store_ = std::make_unique<store::ProfileStore>((dir_ / "memory.sqlite").string());
    server_ = std::make_unique<MemoryServer>(*store_, "rig-a");
  }
  void TearDown() override {
    server_.reset();
    store_.reset();
    fs::remove_all(dir_);
  }

  std::uint64_t open_lineage() {
    const Reply r = server_->open("blf", "0123456789abcdef", kWidth, kSamples);
    EXPECT_TRUE(r.ok) << r.error;
    return r.lineage_id;
  }
  // Sends every chunk; returns how many were accepted.
  std::size_t send(const std::vector<Chunk>& chunks) {
    std::size_t accepted = 0;
    for (const Chunk& c : chunks) accepted += server_->chunk(c) ? 1 : 0;
    return accepted;
  }
  std::size_t committed(std::uint64_t lineage) { return store_->iterations(static_cast<std::int64_t>(lineage)).size(); }

  fs::path dir_;
  std::unique_ptr<store::ProfileStore> store_;
  std::unique_ptr<MemoryServer> server_;
};

TEST_F(MemoryServerTest, OpenCreatesALineageWithNoIterationAndReturnsItAgain) {
  const Reply a = server_->open("blf", "0123456789abcdef", kWidth, kSamples);
  ASSERT_TRUE(a.ok) << a.error;
  EXPECT_GT(a.lineage_id, 0u);
  EXPECT_EQ(a.iteration, 0u);
  EXPECT_EQ(a.checksum, 0u);
  EXPECT_EQ(server_->last_lineage(), a.lineage_id);
  const Reply b = server_->open("blf", "0123456789abcdef", kWidth, kSamples);
  ASSERT_TRUE(b.ok) << b.error;
  EXPECT_EQ(b.lineage_id, a.lineage_id);
  EXPECT_EQ(store_->lineages().size(), 1u);
}

TEST_F(MemoryServerTest, AnotherConfigHashOrLawGetsAnotherLineage) {
  const Reply a = server_->open("blf", "0123456789abcdef", kWidth, kSamples);
  const Reply b = server_->open("blf", "fedcba9876543210", kWidth, kSamples);
  const Reply c = server_->open("pd-ilc", "0123456789abcdef", 1, kSamples);
  ASSERT_TRUE(a.ok && b.ok && c.ok) << a.error << b.error << c.error;
  EXPECT_NE(a.lineage_id, b.lineage_id);
  EXPECT_NE(a.lineage_id, c.lineage_id);
  EXPECT_NE(b.lineage_id, c.lineage_id);
  EXPECT_EQ(server_->last_lineage(), c.lineage_id);
  EXPECT_EQ(store_->lineages().size(), 3u);
}

TEST_F(MemoryServerTest, ALineageStoredUnderTheFormerHashIsReKeyedAndContinued) {
  const Reply old = server_->open("blf", "former0000000001", kWidth, kSamples);
  ASSERT_TRUE(old.ok);
  const auto data = profile(1.0);
  send(cut(old.lineage_id, 1, 5, data, 5));
  ASSERT_TRUE(server_->commit(old.lineage_id, 1, 5, store::profile_checksum(data.data(), data.size())).ok);
  const Reply r = server_->open("blf", "identity00000001", kWidth, kSamples, "former0000000001");
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.lineage_id, old.lineage_id);
  EXPECT_EQ(r.iteration, 1u);
  EXPECT_TRUE(server_->last_open_migrated());
  EXPECT_FALSE(store_->find_lineage({"rig-a", "blf", "former0000000001"}).has_value());
  // Another law never takes it, and a former hash nobody has gives a new lineage.
  const Reply other = server_->open("unconstrained", "identity00000001", kWidth, kSamples, "identity00000001");
  EXPECT_NE(other.lineage_id, old.lineage_id);
  const Reply fresh = server_->open("blf", "identity00000002", kWidth, kSamples, "nobody0000000000");
  EXPECT_NE(fresh.lineage_id, old.lineage_id);
  EXPECT_EQ(fresh.iteration, 0u);
  EXPECT_FALSE(server_->last_open_migrated());
}

TEST_F(MemoryServerTest, ALineageOfTheRigsFormerNameWithADashIsRelabelledAndContinued) {
  // Stored by a release that allowed '-' in rig names (sim-rig, now sim_rig).
  MemoryServer old_server(*store_, "sim-rig");
  const Reply old = old_server.open("blf", "former0000000001", kWidth, kSamples);
  ASSERT_TRUE(old.ok);
  const auto data = profile(2.0);
  for (const Chunk& c : cut(old.lineage_id, 1, 5, data, 5)) old_server.chunk(c);
  ASSERT_TRUE(old_server.commit(old.lineage_id, 1, 5, store::profile_checksum(data.data(), data.size())).ok);
  MemoryServer server(*store_, "sim_rig");
  // The same hash under the new name: found, relabelled, its iteration kept.
  const Reply r = server.open("blf", "former0000000001", kWidth, kSamples);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.lineage_id, old.lineage_id);
  EXPECT_EQ(r.iteration, 1u);
  EXPECT_TRUE(server.last_open_migrated());
  EXPECT_EQ(server.last_open_former_rig(), "sim-rig");
  EXPECT_TRUE(store_->find_lineage({"sim_rig", "blf", "former0000000001"}).has_value());
  EXPECT_FALSE(store_->find_lineage({"sim-rig", "blf", "former0000000001"}).has_value());
  // Opened again: nothing more to migrate.
  EXPECT_EQ(server.open("blf", "former0000000001", kWidth, kSamples).lineage_id, old.lineage_id);
  EXPECT_FALSE(server.last_open_migrated());
}

TEST_F(MemoryServerTest, TheFormerRigNameAndTheFormerHashTogetherAreFound) {
  MemoryServer old_server(*store_, "bench-2");
  const Reply old = old_server.open("blf", "former0000000001", kWidth, kSamples);
  MemoryServer server(*store_, "bench_2");
  const Reply r = server.open("blf", "identity00000001", kWidth, kSamples, "former0000000001");
  EXPECT_EQ(r.lineage_id, old.lineage_id);
  EXPECT_TRUE(store_->find_lineage({"bench_2", "blf", "identity00000001"}).has_value());
  // Another rig, whose name differs by more than the dash, never takes it.
  MemoryServer other(*store_, "bench_3");
  EXPECT_NE(other.open("blf", "identity00000001", kWidth, kSamples, "former0000000001").lineage_id, old.lineage_id);
}

TEST_F(MemoryServerTest, WhenTheIdentityHasALineageTheFormerHashIsNotLookedAt) {
  const Reply former = server_->open("blf", "former0000000001", kWidth, kSamples);
  const Reply current = server_->open("blf", "identity00000001", kWidth, kSamples);
  const Reply r = server_->open("blf", "identity00000001", kWidth, kSamples, "former0000000001");
  EXPECT_EQ(r.lineage_id, current.lineage_id);
  EXPECT_FALSE(server_->last_open_migrated());
  EXPECT_TRUE(store_->find_lineage({"rig-a", "blf", "former0000000001"}).has_value());
  EXPECT_NE(former.lineage_id, current.lineage_id);
}

TEST_F(MemoryServerTest, AnotherWidthForTheSameKeyIsRefusedWithAReason) {
  const std::uint64_t lineage = open_lineage();
  const Reply r = server_->open("blf", "0123456789abcdef", kWidth + 1, kSamples);
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.error.empty());
  EXPECT_EQ(r.lineage_id, 0u);
  EXPECT_EQ(server_->last_lineage(), lineage);  // the refused open does not replace it
  EXPECT_EQ(store_->lineages().size(), 1u);
}

TEST_F(MemoryServerTest, UploadInChunksThenCommitStoresTheIteration) {
  const std::uint64_t lineage = open_lineage();
  const std::vector<double> data = profile(1.0);
  const auto chunks = cut(lineage, 1, 42, data, 5);  // 5 + 5 + 2
  ASSERT_EQ(chunks.size(), 3u);
  EXPECT_EQ(send(chunks), 3u);
  EXPECT_EQ(server_->rejected_chunks(), 0u);
  const std::uint64_t sum = store::profile_checksum(data.data(), data.size());
  const Reply r = server_->commit(lineage, 1, 42, sum);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.iteration, 1u);
  EXPECT_EQ(r.checksum, sum);
  EXPECT_EQ(r.transfer_id, 42u);
  EXPECT_EQ(server_->commits(), 1u);

  std::vector<double> out;
  const Reply l = server_->load(lineage, 1, out);
  ASSERT_TRUE(l.ok) << l.error;
  EXPECT_EQ(out, data);
  EXPECT_EQ(l.iteration, 1u);
  EXPECT_EQ(l.checksum, sum);
  // Open now tells the latest iteration and its checksum.
  const Reply o = server_->open("blf", "0123456789abcdef", kWidth, kSamples);
  ASSERT_TRUE(o.ok) << o.error;
  EXPECT_EQ(o.iteration, 1u);
  EXPECT_EQ(o.checksum, sum);
}

TEST_F(MemoryServerTest, ChunksInAnyOrderAndRepeatedAssembleTheSameProfile) {
  const std::uint64_t lineage = open_lineage();
  const std::vector<double> data = profile(-3.0);
  const auto chunks = cut(lineage, 1, 7, data, 4);
  ASSERT_EQ(chunks.size(), 3u);
  EXPECT_EQ(send({chunks[2], chunks[0], chunks[2], chunks[1]}), 4u);
  const Reply r = server_->commit(lineage, 1, 7, store::profile_checksum(data.data(), data.size()));
  ASSERT_TRUE(r.ok) << r.error;
  std::vector<double> out;
  ASSERT_TRUE(server_->load(lineage, 1, out).ok);
  EXPECT_EQ(out, data);
}

TEST_F(MemoryServerTest, CommittingTheSameTransferAgainIsAnUnknownTransfer) {
  const std::uint64_t lineage = open_lineage();
  const std::vector<double> data = profile(1.0);
  send(cut(lineage, 1, 42, data, 5));
  const std::uint64_t sum = store::profile_checksum(data.data(), data.size());
  ASSERT_TRUE(server_->commit(lineage, 1, 42, sum).ok);
  const Reply again = server_->commit(lineage, 1, 42, sum);
  EXPECT_FALSE(again.ok);
  EXPECT_TRUE(contains(again.error, "unknown transfer")) << again.error;
  EXPECT_EQ(server_->commits(), 1u);
  EXPECT_EQ(committed(lineage), 1u);
}

TEST_F(MemoryServerTest, ReuploadOfTheCommittedIterationIsAcceptedWithoutANewCommit) {
  const std::uint64_t lineage = open_lineage();
  const std::vector<double> data = profile(1.0);
  const std::uint64_t sum = store::profile_checksum(data.data(), data.size());
  send(cut(lineage, 1, 42, data, 5));
  ASSERT_TRUE(server_->commit(lineage, 1, 42, sum).ok);
  send(cut(lineage, 1, 43, data, 5));  // the controller did not get the reply and sends again
  const Reply r = server_->commit(lineage, 1, 43, sum);
  EXPECT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.iteration, 1u);
  EXPECT_EQ(server_->commits(), 1u);
  EXPECT_EQ(committed(lineage), 1u);
}

TEST_F(MemoryServerTest, ADifferentProfileForACommittedIterationIsRefused) {
  const std::uint64_t lineage = open_lineage();
  const std::vector<double> a = profile(1.0), b = profile(2.0);
  send(cut(lineage, 1, 42, a, 5));
  ASSERT_TRUE(server_->commit(lineage, 1, 42, store::profile_checksum(a.data(), a.size())).ok);
  send(cut(lineage, 1, 43, b, 5));
  const Reply r = server_->commit(lineage, 1, 43, store::profile_checksum(b.data(), b.size()));
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.error.empty());
  std::vector<double> out;
  ASSERT_TRUE(server_->load(lineage, 1, out).ok);
  EXPECT_EQ(out, a);
}

TEST_F(MemoryServerTest, ChunkWithAWrongChecksumIsRejectedAndTheCommitIsCorrupt) {
  const std::uint64_t lineage = open_lineage();
  const std::vector<double> data = profile(1.0);
  auto chunks = cut(lineage, 1, 42, data, 5);
  chunks[1].checksum ^= 1u;
  EXPECT_EQ(send(chunks), 2u);
  EXPECT_EQ(server_->rejected_chunks(), 1u);
  const Reply r = server_->commit(lineage, 1, 42, store::profile_checksum(data.data(), data.size()));
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(contains(r.error, "corrupt")) << r.error;
  EXPECT_TRUE(contains(r.error, "chunk 1")) << r.error;
  EXPECT_EQ(server_->commits(), 0u);
  EXPECT_EQ(committed(lineage), 0u);
  // A corrupt transfer is forgotten: it must be sent again under a new id.
  EXPECT_TRUE(contains(server_->commit(lineage, 1, 42, 0).error, "unknown transfer"));
}

TEST_F(MemoryServerTest, AMissingChunkMakesTheCommitIncomplete) {
  const std::uint64_t lineage = open_lineage();
  const std::vector<double> data = profile(1.0);
  const auto chunks = cut(lineage, 1, 42, data, 5);
  EXPECT_EQ(send({chunks[0], chunks[2]}), 2u);
  const std::uint64_t sum = store::profile_checksum(data.data(), data.size());
  const Reply r = server_->commit(lineage, 1, 42, sum);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(contains(r.error, "incomplete")) << r.error;
  EXPECT_TRUE(contains(r.error, "2 of 3")) << r.error;
  EXPECT_EQ(committed(lineage), 0u);
  // The transfer is kept: the missing chunk completes it.
  EXPECT_TRUE(server_->chunk(chunks[1]));
  const Reply done = server_->commit(lineage, 1, 42, sum);
  EXPECT_TRUE(done.ok) << done.error;
  EXPECT_EQ(committed(lineage), 1u);
}

TEST_F(MemoryServerTest, AWrongWholeChecksumFailsTheCommit) {
  const std::uint64_t lineage = open_lineage();
  const std::vector<double> data = profile(1.0);
  send(cut(lineage, 1, 42, data, 5));
  const std::uint64_t sum = store::profile_checksum(data.data(), data.size());
  const Reply r = server_->commit(lineage, 1, 42, sum + 1);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(contains(r.error, "checksum")) << r.error;
  EXPECT_EQ(server_->commits(), 0u);
  EXPECT_EQ(committed(lineage), 0u);
  std::vector<double> out;
  EXPECT_FALSE(server_->load(lineage, 0, out).ok);
}

TEST_F(MemoryServerTest, CommitOfAnUnknownTransferFails) {
  const std::uint64_t lineage = open_lineage();
  const Reply r = server_->commit(lineage, 1, 999, 0);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(contains(r.error, "unknown transfer")) << r.error;
  EXPECT_TRUE(contains(r.error, "999")) << r.error;
  EXPECT_EQ(committed(lineage), 0u);
}

TEST_F(MemoryServerTest, CommitForAnotherIterationThanTheTransferFails) {
  const std::uint64_t lineage = open_lineage();
  const std::vector<double> data = profile(1.0);
  send(cut(lineage, 1, 42, data, 5));
  const Reply r = server_->commit(lineage, 2, 42, store::profile_checksum(data.data(), data.size()));
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(contains(r.error, "another lineage or iteration")) << r.error;
  EXPECT_EQ(committed(lineage), 0u);
}

TEST_F(MemoryServerTest, AChunkPastTheProfileEndIsRejectedAndCorruptsTheTransfer) {
  const std::uint64_t lineage = open_lineage();
  const std::vector<double> data = profile(1.0);
  auto chunks = cut(lineage, 1, 42, data, 5);
  chunks[2].offset = 11;  // 11 + 2 > 12
  EXPECT_EQ(send(chunks), 2u);
  EXPECT_EQ(server_->rejected_chunks(), 1u);
  const Reply r = server_->commit(lineage, 1, 42, store::profile_checksum(data.data(), data.size()));
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(contains(r.error, "corrupt")) << r.error;
  EXPECT_TRUE(contains(r.error, "past the profile")) << r.error;
  EXPECT_EQ(committed(lineage), 0u);
}

TEST_F(MemoryServerTest, AChunkThatDoesNotBelongToItsTransferCorruptsIt) {
  const std::uint64_t lineage = open_lineage();
  const std::vector<double> data = profile(1.0);
  auto chunks = cut(lineage, 1, 42, data, 5);
  chunks[1].iteration = 2;
  EXPECT_EQ(send(chunks), 2u);
  const Reply r = server_->commit(lineage, 1, 42, store::profile_checksum(data.data(), data.size()));
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(contains(r.error, "corrupt")) << r.error;
  EXPECT_EQ(committed(lineage), 0u);
}

TEST_F(MemoryServerTest, MalformedChunksAndChunksOfAnUnknownLineageAreRejected) {
  const std::uint64_t lineage = open_lineage();
  const std::vector<double> data = profile(1.0);
  const Chunk good = cut(lineage, 1, 42, data, 5)[0];
  Chunk no_chunks = good;
  no_chunks.chunks = 0;
  Chunk out_of_range = good;
  out_of_range.chunk = 3;
  Chunk no_data = good;
  no_data.data = nullptr;
  Chunk unknown = good;
  unknown.lineage_id = lineage + 100;
  unknown.transfer_id = 43;
  EXPECT_FALSE(server_->chunk(no_chunks));
  EXPECT_FALSE(server_->chunk(out_of_range));
  EXPECT_FALSE(server_->chunk(no_data));
  EXPECT_FALSE(server_->chunk(unknown));
  EXPECT_EQ(server_->rejected_chunks(), 4u);
  EXPECT_FALSE(server_->commit(lineage + 100, 1, 43, 0).ok);
  EXPECT_EQ(committed(lineage), 0u);
}

TEST_F(MemoryServerTest, AnIterationThatDoesNotFollowTheLatestIsRefused) {
  const std::uint64_t lineage = open_lineage();
  const std::vector<double> data = profile(1.0);
  send(cut(lineage, 2, 42, data, 5));
  const Reply r = server_->commit(lineage, 2, 42, store::profile_checksum(data.data(), data.size()));
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.error.empty());
  EXPECT_EQ(server_->commits(), 0u);
  EXPECT_EQ(committed(lineage), 0u);
}

TEST_F(MemoryServerTest, LoadOfIterationZeroServesTheLatest) {
  const std::uint64_t lineage = open_lineage();
  const std::vector<double> a = profile(1.0), b = profile(5.0);
  send(cut(lineage, 1, 1, a, 5));
  ASSERT_TRUE(server_->commit(lineage, 1, 1, store::profile_checksum(a.data(), a.size())).ok);
  send(cut(lineage, 2, 2, b, 5));
  ASSERT_TRUE(server_->commit(lineage, 2, 2, store::profile_checksum(b.data(), b.size())).ok);
  EXPECT_EQ(server_->commits(), 2u);
  std::vector<double> out;
  const Reply latest = server_->load(lineage, 0, out);
  ASSERT_TRUE(latest.ok) << latest.error;
  EXPECT_EQ(latest.iteration, 2u);
  EXPECT_EQ(latest.checksum, store::profile_checksum(b.data(), b.size()));
  EXPECT_EQ(out, b);
  const Reply first = server_->load(lineage, 1, out);
  ASSERT_TRUE(first.ok) << first.error;
  EXPECT_EQ(out, a);
}

TEST_F(MemoryServerTest, LoadOfAnAbsentIterationIsAnError) {
  const std::uint64_t lineage = open_lineage();
  std::vector<double> out{1.0, 2.0};
  const Reply none = server_->load(lineage, 0, out);
  EXPECT_FALSE(none.ok);
  EXPECT_TRUE(contains(none.error, "no iteration committed")) << none.error;
  const Reply absent = server_->load(lineage, 5, out);
  EXPECT_FALSE(absent.ok);
  EXPECT_TRUE(contains(absent.error, "no iteration 5")) << absent.error;
  EXPECT_EQ(out, (std::vector<double>{1.0, 2.0}));  // untouched
}

TEST_F(MemoryServerTest, AFifthOpenTransferEvictsTheOldest) {
  const std::uint64_t lineage = open_lineage();
  const std::vector<double> data = profile(1.0);
  for (std::uint64_t t = 1; t <= 5; ++t) {
    const auto chunks = cut(lineage, 1, t, data, 5);
    EXPECT_TRUE(server_->chunk(chunks[0]));
  }
  EXPECT_TRUE(contains(server_->commit(lineage, 1, 1, 0).error, "unknown transfer"));
  EXPECT_TRUE(contains(server_->commit(lineage, 1, 2, 0).error, "incomplete"));
}

TEST_F(MemoryServerTest, OpenQuarantinesADamagedLatestIterationAndAnswersTheLastGoodOne) {
  const std::uint64_t lineage = open_lineage();
  for (std::uint32_t k = 1; k <= 2; ++k) {
    const std::vector<double> data = profile(static_cast<double>(k));
    ASSERT_EQ(send(cut(lineage, k, 40 + k, data, 5)), 3u);
    ASSERT_TRUE(server_->commit(lineage, k, 40 + k, store::profile_checksum(data.data(), data.size())).ok);
  }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir_ / "memory.sqlite").c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "UPDATE iteration SET data = zeroblob(96) WHERE iteration = 2", nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  const Reply r = server_->open("blf", "0123456789abcdef", kWidth, kSamples);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.iteration, 1u);
  const auto q = server_->take_quarantined();
  ASSERT_EQ(q.size(), 1u);
  EXPECT_EQ(q[0].iteration, 2u);
  EXPECT_TRUE(server_->take_quarantined().empty());  // taken once
}

TEST_F(MemoryServerTest, ACommitOnAFullDiskIsAFatalReply) {
  const Reply o = server_->open("blf", "fedcba9876543210", 55, 1000);  // 440 KB a profile
  ASSERT_TRUE(o.ok) << o.error;
  store_->limit_size(1);                // no page more than the file has
  std::vector<double> data(55 * 1000);  // random: it does not compress into the file's free pages
  std::mt19937_64 rng(41);
  for (auto& v : data) v = std::uniform_real_distribution<double>(-1, 1)(rng);
  const auto chunks = cut(o.lineage_id, 1, 41, data, 4096);
  ASSERT_EQ(send(chunks), chunks.size());
  const Reply r = server_->commit(o.lineage_id, 1, 41, store::profile_checksum(data.data(), data.size()));
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.fatal);
  EXPECT_TRUE(contains(r.error, "is full")) << r.error;
}

TEST_F(MemoryServerTest, AChunkCountBeyondTheLineagesShapeIsRejectedBeforeAllocating) {
  const std::uint64_t lineage = open_lineage();
  Chunk c = cut(lineage, 1, 42, profile(1.0), 5)[0];
  c.chunks = std::numeric_limits<std::uint32_t>::max();
  EXPECT_FALSE(server_->chunk(c));
  EXPECT_EQ(server_->rejected_chunks(), 1u);
}

// Last in the file on purpose: if the bounds check wraps, the chunk is written before the buffer.
TEST_F(MemoryServerTest, AChunkWhoseOffsetWrapsAroundIsRejected) {
  const std::uint64_t lineage = open_lineage();
  const std::vector<double> data = profile(1.0);
  Chunk c = cut(lineage, 1, 42, data, 5)[2];             // 2 values
  c.offset = std::numeric_limits<std::uint64_t>::max();  // offset + count wraps to 1
  fs::remove_all(dir_);  // the files stay open; nothing is left behind if the process aborts
  EXPECT_FALSE(server_->chunk(c));
  EXPECT_EQ(server_->rejected_chunks(), 1u);
}

}  // namespace
}  // namespace pam::services

// A database written by the release of 2026-12-16 (fixtures/README.md): today's code finds its
// lineage from the same experiment and continues it, bit for bit as an uninterrupted run would.
namespace pam::services {
namespace {

TEST(LineageFixture, TodaysCodeFindsAndContinuesTheLineageOfTheReleaseOf20261216) {
  const fs::path dir = fs::path(PAM_TEST_DATA_DIR) / "lineage_fixture";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path db = dir / "memory.sqlite";
  fs::copy_file(fs::path(PAM_FIXTURES_DIR) / "lineage-2026-12-16.sqlite", db);
  const std::vector<std::string> sets = {"rig=fixture_rig", "trial.period=0.001", "trial.duration=0.02",
                                         "trial.iterations=3", "law.safeguard.mode=cap"};
  const config::Experiment e = config::load_experiment("", sets);
  const auto law = math::make_law(e.law);
  const auto width = static_cast<std::uint32_t>(law->profile_width());
  const std::uint64_t samples = e.trial.samples();

  store::ProfileStore store(db.string());  // migrated: the encoding column added (0: raw doubles)
  store.set_retention(retention_of(e));    // as pam-memory does: the file switched to incremental vacuum
  MemoryServer server(store, e.rig);
  // The fixture's lineage is keyed by the former hash; the controller sends the identity and it.
  const Reply open = server.open(law->name(), config::lineage_identity(e), width, samples, config::law_config_hash(e));
  ASSERT_TRUE(open.ok) << open.error;
  EXPECT_EQ(open.lineage_id, 1u);
  ASSERT_EQ(open.iteration, 2u) << "the lineage of the fixture was not found (a new, empty one was opened)";
  EXPECT_TRUE(server.last_open_migrated());
  // Re-keyed: the identity alone finds it now, and no second lineage was made.
  const Reply again = server.open(law->name(), config::lineage_identity(e), width, samples);
  EXPECT_EQ(again.lineage_id, 1u);
  EXPECT_EQ(again.iteration, 2u);
  EXPECT_FALSE(server.last_open_migrated());
  EXPECT_EQ(store.lineages().size(), 1u);

  std::vector<double> latest;
  ASSERT_TRUE(server.load(open.lineage_id, 0, latest).ok);
  ASSERT_EQ(latest.size(), samples * width);

  // Iteration 3 from the stored iteration 2, as the controller would run it ...
  const auto reference = config::make_reference(e);
  sim::SimRunner runner(e.plant, *law, *reference, e.trial, e.metrics_params());
  std::vector<double> next(latest.size(), 0.0);
  runner.run_iteration(3, latest.data(), next.data(), nullptr);
  // ... equals iteration 3 of an uninterrupted run of today's code: the stored profile is the same.
  const auto fresh_law = math::make_law(e.law);
  sim::SimRunner fresh(e.plant, *fresh_law, *reference, e.trial, e.metrics_params());
  fresh.run(nullptr);
  EXPECT_EQ(next, fresh.profile());

  // And the lineage continues: iteration 3 commits after the release's 1 and 2.
  std::size_t accepted = 0;
  for (const Chunk& c : cut(open.lineage_id, 3, 7, next, 256)) accepted += server.chunk(c) ? 1 : 0;
  EXPECT_GT(accepted, 0u);
  const Reply commit = server.commit(open.lineage_id, 3, 7, store::profile_checksum(next.data(), next.size()));
  ASSERT_TRUE(commit.ok) << commit.error;
  // The release's iterations stay raw (8 bytes a value), the new one is encoded, and all three come
  // back (the defaults' 48 MB keep them all).
  const auto info = store.iterations(static_cast<std::int64_t>(open.lineage_id));
  ASSERT_EQ(info.size(), 3u);
  EXPECT_EQ(info[0].bytes, samples * width * 8);
  EXPECT_EQ(info[1].bytes, samples * width * 8);
  EXPECT_LT(info[2].bytes, samples * width * 8);
  EXPECT_EQ(store.load(static_cast<std::int64_t>(open.lineage_id), 3)->data, next);
  EXPECT_EQ(store.load(static_cast<std::int64_t>(open.lineage_id), 2)->data, latest);
  EXPECT_TRUE(store.verify().empty());
}

}  // namespace
}  // namespace pam::services

// The short version of tests/bench/store_bench's long run: many commits of real learned profiles
// through MemoryServer with the experiment's retention keep the database (memory.sqlite + -wal)
// within the retention's size and the process's memory flat, and the latest iterations whole.
namespace pam::services {
namespace {

using test::rss_mb;  // tests/support/process_rss.hpp

std::uint64_t files_bytes(const fs::path& db) {
  std::error_code ec;
  std::uint64_t b = fs::file_size(db, ec);
  if (ec) b = 0;
  const auto wal = fs::file_size(db.string() + "-wal", ec);
  return b + (ec ? 0 : wal);
}

TEST(MemoryFootprint, ManyCommitsStayWithinTheRetentionsSizeWithFlatMemory) {
  const fs::path dir = fs::path(PAM_TEST_DATA_DIR) / "memory_footprint";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path db = dir / "memory.sqlite";
  // blf at 0.1 ms for 0.7 s: 7,000 x 55 values, 3.1 MB raw (a tenth of the default run's), 8 MB kept.
  const config::Experiment e = config::load_experiment("", {"trial.duration=0.7", "memory.retention.max_mb=8"});
  const auto law = math::make_law(e.law);
  const auto width = static_cast<std::uint32_t>(law->profile_width());
  const std::uint64_t samples = e.trial.samples();
  const auto reference = config::make_reference(e);
  sim::SimRunner runner(e.plant, *law, *reference, e.trial, e.metrics_params());
  std::vector<std::vector<double>> profiles;
  std::vector<double> prev(samples * width, 0.0);
  for (std::uint32_t k = 1; k <= 3; ++k) {
    std::vector<double> next(prev.size(), 0.0);
    runner.run_iteration(k, prev.data(), next.data(), nullptr);
    profiles.push_back(next);
    prev = next;
  }
  store::ProfileStore store(db.string());
  store.set_retention(retention_of(e));
  MemoryServer server(store, e.rig);
  const Reply open = server.open(law->name(), config::lineage_identity(e), width, samples);
  ASSERT_TRUE(open.ok) << open.error;
  const std::uint64_t raw = samples * width * 8;
  const std::uint64_t cap = static_cast<std::uint64_t>(e.retention.max_mb) * 1000000u;
  double rss_early = 0;
  std::uint64_t largest = 0;
  const std::uint32_t n = 120;
  for (std::uint32_t k = 1; k <= n; ++k) {
    const std::vector<double>& p = profiles[(k - 1) % profiles.size()];
    for (const Chunk& c : cut(open.lineage_id, k, 5000 + k, p, 4096)) ASSERT_TRUE(server.chunk(c));
    const Reply r = server.commit(open.lineage_id, k, 5000 + k, store::profile_checksum(p.data(), p.size()));
    ASSERT_TRUE(r.ok) << r.error;
    // Before the checkpoint the WAL holds this iteration (at most its raw size and a few pages).
    largest = std::max(largest, files_bytes(db));
    store.wait_for_checkpoint();
    largest = std::max(largest, files_bytes(db));
    if (k == 20) rss_early = rss_mb();
  }
  // The kept iterations (at most the cap) plus one iteration in the WAL, and page slack.
  EXPECT_LT(largest, cap + raw + 2000000u) << largest;
  EXPECT_LT(files_bytes(db), cap + 2000000u) << files_bytes(db);
  // 100 commits of 3.1 MB each: a leak of even 1 % of a profile per commit would be 3 MB.
  EXPECT_LT(rss_mb() - rss_early, 3.0) << rss_early << " MB at commit 20, " << rss_mb() << " MB at commit " << n;
  const auto kept = store.iterations(static_cast<std::int64_t>(open.lineage_id));
  ASSERT_GE(kept.size(), 2u);
  EXPECT_LT(kept.size(), 10u) << "the cap keeps a few of the 120";
  EXPECT_EQ(kept.back().iteration, n);
  EXPECT_EQ(store.load(static_cast<std::int64_t>(open.lineage_id), n)->data, profiles[(n - 1) % profiles.size()]);
  EXPECT_EQ(store.load(static_cast<std::int64_t>(open.lineage_id), n - 1)->data, profiles[(n - 2) % profiles.size()]);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pam::services
