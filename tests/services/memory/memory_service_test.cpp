// pam-memory's service loop and its tools against a fake port: requests answered, uploads
// committed, downloads cut into chunks that re-assemble, status after each change and once a
// second; list / export / delete on a database file. No DDS.
#include "services/memory/memory_service.hpp"

#include <gtest/gtest.h>

#include <deque>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "services/common/wire.hpp"
#include "services/memory/store_tool.hpp"
#include "support/fake_queue.hpp"
#include "util/fnv1a.hpp"

namespace pam::services {
namespace {

namespace fs = std::filesystem;

constexpr std::uint32_t kWidth = 55;  // blf: the tool names its columns
constexpr std::uint64_t kSamples = 100;

class FakeMemoryPort final : public MemoryPort, public HealthSink {
 public:
  std::deque<msg::MemoryRequest> requests;
  std::deque<msg::ProfileChunk> uploads;
  std::vector<msg::MemoryReply> replies;
  std::vector<msg::StoreStatus> statuses;
  std::vector<msg::ProfileChunk> downloads;
  std::vector<std::string> events;
  int refuse_downloads = 0;

  // The port speaks the domain; the fake keeps what it carries as the wire's messages (through
  // services/common/wire, as pam-memory's app does), so the checks below read what a peer reads.
  void send(std::uint64_t request_id, const Reply& r) override { replies.push_back(wire::to_wire(request_id, r)); }
  void send(const StoreView& s) override { statuses.push_back(wire::to_wire(s)); }
  bool send(const Chunk& c) override {
    if (refuse_downloads > 0) return --refuse_downloads, false;
    downloads.emplace_back();
    wire::to_wire(c, downloads.back());
    return true;
  }
  bool take(MemoryRequestView& r) override {
    msg::MemoryRequest m;
    if (!testing_support::take_front(requests, m)) return false;
    r = wire::from_wire(m);
    source = sources.empty() ? 0 : sources.front();
    if (!sources.empty()) sources.pop_front();
    return true;
  }
  std::uint64_t request_source() const override { return source; }
  std::deque<std::uint64_t> sources;  // the sender of each request, in order (none: one session)
  std::uint64_t source = 0;
  bool take(Chunk& c) override {
    if (!testing_support::take_front(uploads, upload)) return false;
    c = wire::view(upload);  // valid until the next take, as the app's
    return true;
  }
  msg::ProfileChunk upload;  // the upload taken last
  void sleep(double) override {}
  HealthSink& health() override { return *this; }
  void tick(std::uint32_t) override {}
  void event(std::uint32_t, const std::string& t) override { events.push_back(t); }
  void fault(std::uint32_t, const std::string& t) override { events.push_back(t); }
};

msg::MemoryRequest request(std::uint64_t id, std::uint32_t kind) {
  msg::MemoryRequest r;
  r.request_id(id);
  r.kind(kind);
  return r;
}

std::vector<double> profile(double base) {
  std::vector<double> v(kWidth * kSamples);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = base + 0.5 * static_cast<double>(i);
  return v;
}

class MemoryServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(PAM_TEST_DATA_DIR) /
           ("memory_service_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    db_ = (dir_ / "memory.sqlite").string();
    store_ = std::make_unique<store::ProfileStore>(db_);
    service_ = std::make_unique<MemoryService>(*store_, "rig-a", db_, port_);
    service_->start(0.0);
  }
  void TearDown() override {
    service_.reset();
    store_.reset();
    fs::remove_all(dir_);
  }
  std::uint64_t open() {
    msg::MemoryRequest r = request(1, msg::MEM_OPEN);
    r.law("blf");
    r.config_hash("0123456789abcdef");
    r.width(kWidth);
    r.samples(kSamples);
    port_.requests.push_back(r);
    service_->poll(0.1);
    EXPECT_TRUE(port_.replies.back().ok()) << port_.replies.back().error().to_string();
    return port_.replies.back().lineage_id();
  }
  // Uploads `data` as iteration k (transfer 100 + k) and commits it; returns the reply.
  msg::MemoryReply commit(std::uint64_t lineage, std::uint32_t k, const std::vector<double>& data) {
    wire::send_profile([&](const msg::ProfileChunk& c) { return port_.uploads.push_back(c), true; }, [] {}, lineage, k,
                       100 + k, data);
    msg::MemoryRequest r = request(10 + k, msg::MEM_COMMIT);
    r.lineage_id(lineage);
    r.iteration(k);
    r.transfer_id(100 + k);
    r.checksum(util::profile_checksum(data.data(), data.size()));
    port_.requests.push_back(r);
    service_->poll(0.2);
    return port_.replies.back();
  }

  fs::path dir_;
  std::string db_;
  FakeMemoryPort port_;
  std::unique_ptr<store::ProfileStore> store_;
  std::unique_ptr<MemoryService> service_;
};

TEST_F(MemoryServiceTest, OpenCommitAndLoadTheLatestRoundTripThroughChunks) {
  ASSERT_EQ(port_.statuses.size(), 1u);  // at start
  const std::uint64_t lineage = open();
  EXPECT_EQ(port_.replies.back().request_id(), 1u);
  EXPECT_EQ(port_.replies.back().iteration(), 0u);
  const std::vector<double> p = profile(1.0);
  const msg::MemoryReply c = commit(lineage, 1, p);
  ASSERT_TRUE(c.ok()) << c.error().to_string();
  EXPECT_EQ(c.request_id(), 11u);
  ASSERT_EQ(port_.events.size(), 1u);
  EXPECT_EQ(port_.events[0], "committed iteration 1 of lineage " + std::to_string(lineage));
  const msg::StoreStatus& st = port_.statuses.back();
  EXPECT_EQ(st.latest_iteration(), 1u);
  EXPECT_EQ(st.lineage_id(), lineage);
  EXPECT_EQ(st.commits(), 1u);
  EXPECT_EQ(st.latest_checksum(), util::profile_checksum(p.data(), p.size()));
  EXPECT_EQ(st.database().to_string(), db_);

  msg::MemoryRequest load = request(20, msg::MEM_LOAD_LATEST);
  load.lineage_id(lineage);
  port_.requests.push_back(load);
  port_.refuse_downloads = 3;  // a full history for a moment: tried again
  service_->poll(0.3);
  const msg::MemoryReply& r = port_.replies.back();
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.iteration(), 1u);
  ProfileAssembler a;
  a.expect(r.transfer_id(), p.size(), lineage, 1);
  for (const auto& d : port_.downloads) a.offer(wire::view(d));
  ASSERT_TRUE(a.complete());
  EXPECT_EQ(a.data(), p);
  EXPECT_EQ(util::profile_checksum(a.data().data(), a.data().size()), r.checksum());
}

TEST_F(MemoryServiceTest, ACorruptChunkIsRejectedCountedAndTheCommitRefused) {
  const std::uint64_t lineage = open();
  std::vector<double> p = profile(2.0);
  wire::send_profile([&](const msg::ProfileChunk& c) { return port_.uploads.push_back(c), true; }, [] {}, lineage, 1,
                     101, p);
  port_.uploads.front().data()[3] += 1.0;
  msg::MemoryRequest r = request(11, msg::MEM_COMMIT);
  r.lineage_id(lineage);
  r.iteration(1);
  r.transfer_id(101);
  r.checksum(util::profile_checksum(p.data(), p.size()));
  port_.requests.push_back(r);
  service_->poll(0.2);
  EXPECT_FALSE(port_.replies.back().ok());
  EXPECT_NE(port_.replies.back().error().to_string().find("fails its checksum"), std::string::npos);
  EXPECT_EQ(port_.statuses.back().rejected_chunks(), 1u);
  EXPECT_TRUE(store_->iterations(static_cast<std::int64_t>(lineage)).empty());
}

TEST_F(MemoryServiceTest, AWholeProfileThatDoesNotMatchItsChecksumIsRefused) {
  const std::uint64_t lineage = open();
  const std::vector<double> p = profile(3.0);
  wire::send_profile([&](const msg::ProfileChunk& c) { return port_.uploads.push_back(c), true; }, [] {}, lineage, 1,
                     101, p);
  msg::MemoryRequest r = request(11, msg::MEM_COMMIT);
  r.lineage_id(lineage);
  r.iteration(1);
  r.transfer_id(101);
  r.checksum(util::profile_checksum(p.data(), p.size()) ^ 1u);
  port_.requests.push_back(r);
  service_->poll(0.2);
  EXPECT_FALSE(port_.replies.back().ok());
  EXPECT_NE(port_.replies.back().error().to_string().find("does not match its checksum"), std::string::npos);
  EXPECT_TRUE(store_->iterations(static_cast<std::int64_t>(lineage)).empty());
}

TEST_F(MemoryServiceTest, ARepeatedRequestGetsTheSameReplyAndNoSecondDownload) {
  // A slow memory: the controller sent its load request again before the reply came (issue 11:
  // the profile served twice, the second copy never drained, memory blocked).
  const std::uint64_t lineage = open();
  ASSERT_TRUE(commit(lineage, 1, profile(1.0)).ok());
  msg::MemoryRequest load = request(20, msg::MEM_LOAD_LATEST);
  load.lineage_id(lineage);
  port_.requests.push_back(load);
  port_.requests.push_back(load);
  service_->poll(0.3);
  port_.requests.push_back(load);
  service_->poll(0.4);
  ASSERT_GE(port_.replies.size(), 3u);
  const auto n = port_.replies.size();
  EXPECT_EQ(port_.replies[n - 1].transfer_id(), port_.replies[n - 3].transfer_id());
  EXPECT_EQ(port_.replies[n - 2].transfer_id(), port_.replies[n - 3].transfer_id());
  EXPECT_TRUE(port_.replies[n - 1].ok());
  EXPECT_EQ(port_.downloads.size(), wire::chunk_count(profile(1.0).size()));  // served once
  EXPECT_EQ(service_->repeated_requests(), 2u);
  // A repeated commit: the same answer, one commit.
  const std::size_t replies = port_.replies.size();
  msg::MemoryRequest again = request(11, msg::MEM_COMMIT);  // the id commit() used for iteration 1
  port_.requests.push_back(again);
  service_->poll(0.5);
  ASSERT_EQ(port_.replies.size(), replies + 1);
  EXPECT_TRUE(port_.replies.back().ok());
  EXPECT_EQ(port_.replies.back().iteration(), 1u);
  EXPECT_EQ(service_->server().commits(), 1u);
}

// Issue 26: the cache of answers is keyed by session and request id. Two controllers (a restarted
// one, another rig's by mistake) whose ids collide each get their own answer and download; the
// same session's repeat still gets the first answer and no second download.
TEST_F(MemoryServiceTest, TheSameRequestIdFromAnotherSessionIsAnsweredOnItsOwn) {
  const std::uint64_t lineage = open();
  ASSERT_TRUE(commit(lineage, 1, profile(1.0)).ok());
  msg::MemoryRequest load = request(30, msg::MEM_LOAD_LATEST);
  load.lineage_id(lineage);
  const std::size_t replies = port_.replies.size(), downloads = port_.downloads.size();
  for (std::uint64_t who : {111u, 222u, 111u}) {
    port_.requests.push_back(load);
    port_.sources.push_back(who);
  }
  service_->poll(0.3);
  ASSERT_EQ(port_.replies.size(), replies + 3);
  const std::size_t chunks = wire::chunk_count(profile(1.0).size());
  EXPECT_EQ(port_.downloads.size(), downloads + 2 * chunks) << "session 222 got no download of its own";
  EXPECT_NE(port_.replies[replies].transfer_id(), port_.replies[replies + 1].transfer_id());
  EXPECT_EQ(port_.replies[replies + 2].transfer_id(), port_.replies[replies].transfer_id()) << "111's repeat";
  EXPECT_EQ(service_->repeated_requests(), 1u);
}

TEST_F(MemoryServiceTest, AnUnknownRequestKindGetsAnError) {
  port_.requests.push_back(request(5, 99));
  service_->poll(0.1);
  ASSERT_EQ(port_.replies.size(), 1u);
  EXPECT_FALSE(port_.replies[0].ok());
  EXPECT_EQ(port_.replies[0].error().to_string(), "memory: unknown request kind 99");
}

TEST_F(MemoryServiceTest, TheStatusGoesOutOnceASecondWithoutRequests) {
  const std::size_t before = port_.statuses.size();
  service_->poll(0.5);
  EXPECT_EQ(port_.statuses.size(), before);
  service_->poll(1.1);
  EXPECT_EQ(port_.statuses.size(), before + 1);
  service_->poll(1.5);
  EXPECT_EQ(port_.statuses.size(), before + 1);
  service_->poll(2.2);
  EXPECT_EQ(port_.statuses.size(), before + 2);
}

TEST_F(MemoryServiceTest, TheToolsListExportAndDeleteOnTheFile) {
  const std::uint64_t lineage = open();
  ASSERT_TRUE(commit(lineage, 1, profile(1.0)).ok());
  ASSERT_TRUE(commit(lineage, 2, profile(2.0)).ok());
  std::ostringstream out, err;
  StoreToolArgs a;
  a.database = db_;
  a.command = "list";
  a.lineage = static_cast<std::int64_t>(lineage);
  EXPECT_EQ(run_store_tool(a, out, err), 0);
  EXPECT_NE(out.str().find("config_hash"), std::string::npos);
  EXPECT_NE(out.str().find("0123456789abcdef"), std::string::npos);
  EXPECT_NE(out.str().find("iteration    2"), std::string::npos);

  a.command = "export";
  a.out = (dir_ / "p.csv").string();
  out.str("");
  EXPECT_EQ(run_store_tool(a, out, err), 0);  // the latest: iteration 2
  std::ifstream f(a.out);
  std::string header, first;
  std::getline(f, header);
  std::getline(f, first);
  EXPECT_NE(header.find("rho"), std::string::npos) << header;  // blf's layout names the columns
  EXPECT_NE(first.find("2"), std::string::npos);

  a.command = "verify";
  out.str("");
  EXPECT_EQ(run_store_tool(a, out, err), 0);
  EXPECT_NE(out.str().find("2 iterations checked, 0 damaged"), std::string::npos) << out.str();
  StoreToolArgs typo = a;
  typo.database = (dir_ / "typo.sqlite").string();
  EXPECT_THROW(run_store_tool(typo, out, err), store::StoreError);  // pam-memory: exit 1 with the message
  EXPECT_FALSE(fs::exists(typo.database));

  a.command = "delete";
  EXPECT_EQ(run_store_tool(a, out, err), 0);
  EXPECT_EQ(run_store_tool(a, out, err), 1);
  EXPECT_NE(err.str().find("no lineage"), std::string::npos);
  a.lineage = 0;
  EXPECT_EQ(run_store_tool(a, out, err), 2);
  EXPECT_NE(err.str().find("--lineage ID is required"), std::string::npos);
  EXPECT_TRUE(is_store_tool_command("list"));
  EXPECT_TRUE(is_store_tool_command("verify"));
  EXPECT_FALSE(is_store_tool_command("run"));
}

}  // namespace
}  // namespace pam::services
