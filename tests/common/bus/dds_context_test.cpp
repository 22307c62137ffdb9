// The project's DDS participant: loads the loopback profile, talks between two participants,
// binds nothing but 127.0.0.1, and refuses to run without its profile file.
#include "bus/dds_context.hpp"
#include "bus/reader_roster.hpp"
#include "util/udp_sockets.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <dirent.h>
#include <chrono>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "bus/topics.hpp"
#include "pam_plantPubSubTypes.h"

using namespace pam;

namespace {

bus::DdsOptions options() {
  bus::DdsOptions o;
  o.domain = 71;  // a domain of its own, so that parallel tests do not meet
  return o;
}

// Socket inodes of this process.
std::set<std::string> socket_inodes() { return util::socket_inodes("self"); }

// `done()` polled every 10 ms for at most 10 s (discovery over 127.0.0.1); its last answer.
template <typename F>
bool within_10s(const F& done) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!done() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return done();
}

// The next valid sample of `r` into `out`, waiting on `ctx` for at most 10 s.
template <typename T>
bool take_within_10s(bus::DdsContext& ctx, bus::Reader<T>& r, T& out) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < deadline) {
    if (r.take(out)) return true;
    ctx.wait(0.1);
  }
  return r.take(out);
}

}  // namespace

TEST(DdsContext, TwoParticipantsExchangeASampleOverTheLoopbackProfile) {
  bus::DdsContext a(options(), "test-a");
  bus::DdsContext b(options(), "test-b");
  auto w = a.writer<msg::PlantStatePubSubType>(bus::topic::plant_state(), "dds-test");
  auto r = b.reader<msg::PlantStatePubSubType>(bus::topic::plant_state(), "dds-test");
  within_10s([&] { return w.matched() > 0; });
  ASSERT_EQ(w.matched(), 1u) << "the participants did not discover each other over 127.0.0.1";
  msg::PlantState s;
  s.iteration(3);
  s.sample(42);
  s.x1(0.7);
  ASSERT_TRUE(w.write(s));
  msg::PlantState got;
  ASSERT_TRUE(take_within_10s(b, r, got));
  EXPECT_EQ(got.iteration(), 3u);
  EXPECT_EQ(got.sample(), 42u);
  EXPECT_DOUBLE_EQ(got.x1(), 0.7);
}

// What pam-controller waits for before its first iteration: the reader of a participant by name, not
// the first reader that matches (a dashboard's).
TEST(DdsContext, TheRosterNamesTheParticipantsWhoseReadersAreMatched) {
  bus::ReaderRoster roster;
  bus::DdsOptions o = options();
  o.listener = &roster;
  bus::DdsContext writer_side(o, "test-roster-writer");
  auto w = writer_side.writer<msg::PlantStatePubSubType>(bus::topic::plant_state(), "roster-test",
                                                         bus::History::Profile, &roster);
  bus::DdsContext dashboard(options(), "test-dashboard");
  [[maybe_unused]] auto r1 = dashboard.reader<msg::PlantStatePubSubType>(bus::topic::plant_state(), "roster-test");
  ASSERT_TRUE(within_10s([&] { return roster.matched_reader_of("test-dashboard"); })) << roster.describe();
  EXPECT_FALSE(roster.matched_reader_of("test-monitor")) << "a reader that is not there";
  EXPECT_EQ(w.matched(), 1u);
  {
    bus::DdsContext monitor(options(), "test-monitor");
    // A reader of another topic of the same participant is not one of the writer's.
    [[maybe_unused]] auto other = monitor.reader<msg::PlantStatePubSubType>(bus::topic::plant_state(), "another-rig");
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    EXPECT_FALSE(roster.matched_reader_of("test-monitor")) << roster.describe();
    [[maybe_unused]] auto r2 = monitor.reader<msg::PlantStatePubSubType>(bus::topic::plant_state(), "roster-test");
    ASSERT_TRUE(within_10s([&] { return roster.matched_reader_of("test-monitor"); })) << roster.describe();
    EXPECT_EQ(w.matched(), 2u);
    const std::string names = roster.describe();  // in GUID order
    EXPECT_TRUE(names == "test-dashboard, test-monitor" || names == "test-monitor, test-dashboard") << names;
  }
  // The monitor's participant gone: its reader is no longer counted.
  EXPECT_TRUE(within_10s([&] { return !roster.matched_reader_of("test-monitor"); })) << roster.describe();
  EXPECT_TRUE(roster.matched_reader_of("test-dashboard"));
}

// The loop's readers in real time (bus::kRealtimeLoopReaderProfile): best effort, and they match the
// reliable per_sample writers, which other readers (a recorder, a dashboard) need reliable.
TEST(DdsContext, TheRealtimeLoopReaderIsBestEffortAndMatchesTheReliableWriter) {
  bus::DdsContext a(options(), "test-rt-writer");
  bus::DdsContext b(options(), "test-rt-reader");
  auto w = a.writer<msg::ValveCommandPubSubType>(bus::topic::valve_command(), "rt-test");
  auto r = b.reader<msg::ValveCommandPubSubType>(bus::topic::valve_command(), "rt-test",
                                                 bus::kRealtimeLoopReaderProfile, bus::Transport::OwnPort);
  EXPECT_EQ(w.get()->get_qos().reliability().kind, bus::fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(r.get()->get_qos().reliability().kind, bus::fdds::BEST_EFFORT_RELIABILITY_QOS);
  EXPECT_EQ(r.get()->get_qos().durability().kind, bus::fdds::VOLATILE_DURABILITY_QOS);
  within_10s([&] { return w.matched() > 0 && r.matched() > 0; });
  ASSERT_EQ(w.matched(), 1u) << "a best-effort reader matches a reliable writer";
  msg::ValveCommand c;
  c.sample(7);
  c.u(1.25);
  ASSERT_TRUE(w.write(c));
  msg::ValveCommand got;
  ASSERT_TRUE(take_within_10s(b, r, got));
  EXPECT_EQ(got.sample(), 7u);
  EXPECT_DOUBLE_EQ(got.u(), 1.25);
}

TEST(DdsContext, BindsUdpOnLoopbackOnly) {
  bus::DdsContext a(options(), "test-sockets");
  auto w = a.writer<msg::PlantStatePubSubType>(bus::topic::plant_state(), "dds-sockets");
  ASSERT_NE(w.get(), nullptr);
  const auto mine = socket_inodes();
  std::ifstream udp("/proc/self/net/udp");
  std::string line;
  std::getline(udp, line);  // header
  int checked = 0;
  while (std::getline(udp, line)) {
    std::istringstream ss(line);
    std::string slot, local, remote, st, queues, tr, retr, uid, timeout, inode;
    ss >> slot >> local >> remote >> st >> queues >> tr >> retr >> uid >> timeout >> inode;
    if (!mine.count(inode)) continue;
    ++checked;
    EXPECT_EQ(local.substr(0, 8), "0100007F") << "a UDP socket is bound to " << local << ", not 127.0.0.1";
  }
  EXPECT_GT(checked, 0) << "found none of this process's UDP sockets; the check proved nothing";
}

TEST(DdsContext, RefusesToRunWithoutItsProfileFile) {
  bus::DdsOptions o = options();
  o.profiles_file = "/nonexistent/pam_loopback.xml";
  try {
    bus::DdsContext c(o, "test-missing");
    FAIL() << "created a participant without the profile file";
  } catch (const bus::DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/pam_loopback.xml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("refusing to run on built-in defaults"), std::string::npos) << e.what();
  }
}

TEST(DdsContext, RefusesAnUnknownParticipantProfile) {
  bus::DdsOptions o = options();
  o.participant_profile = "no_such_profile";
  EXPECT_THROW(bus::DdsContext(o, "test-profile"), bus::DdsError);
}

// A sample the caller leaves in its reader (another phase's topic, like the latched trial status
// while the controller waits for pam-memory) must not turn wait() into a busy loop: under
// SCHED_FIFO that starved the whole real-time loop on its CPU. 40 waits of up to 50 ms with the
// sample left there take at least 20 x 2 ms (every other wait sleeps), and taking it ends that.
TEST(DdsContext, WaitDoesNotSpinOnASampleTheCallerLeavesInItsReader) {
  bus::DdsContext a(options(), "test-spin-a");  // the file's domain, a topic of its own
  bus::DdsContext b(options(), "test-spin-b");
  auto w = a.writer<msg::PlantStatePubSubType>(bus::topic::plant_state("dds_spin"), "latched");
  auto r = b.reader<msg::PlantStatePubSubType>(bus::topic::plant_state("dds_spin"), "latched");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (w.matched() == 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(w.matched(), 1u);
  msg::PlantState s;
  s.sample(1);
  ASSERT_TRUE(w.write(s));
  while (r.get()->get_unread_count() == 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_EQ(r.get()->get_unread_count(), 1u);
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 40; ++i) b.wait(0.05);
  const double spent = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(spent, 0.040) << "wait() returned at once on a sample nobody takes: a busy loop";
  EXPECT_LT(spent, 1.0);  // and it still returns (it does not wait the whole timeout each time)
  msg::PlantState got;
  ASSERT_TRUE(r.take(got));
  EXPECT_EQ(got.sample(), 1u);
}
