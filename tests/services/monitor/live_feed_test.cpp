// The live page's feed apart from DDS and HTTP: decimated rows per iteration, resets on a new
// iteration or a rerun, what each client has not seen yet, the running max |s_phi|, NaN as null,
// the services' state and ages, the store, the per-iteration metrics, the client limit.
// The JSON is compared in full with documents worked out by hand.
#include "services/monitor/live_feed.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace pam::services {
namespace {

// 20 samples of 1 ms, 5 points per chart: stride 4.
LiveSettings small_settings() {
  LiveSettings s;
  s.rig = "r";
  s.law = "blf";
  s.period = 1e-3;
  s.samples = 20;
  s.iterations = 3;
  s.b_s = 0.25;
  s.settle_time = 2.0;
  s.points = 5;
  s.max_clients = 2;
  s.rate = 20;
  return s;
}

// Sample k: t = k ms, x1 = k, x1d = k + 0.5, x2 = 2k, s_phi = 0.01, e1 = 0.5, u = 1 (u_l 3.5, u_r 1.5).
TelemetrySample sample(std::uint32_t iteration, std::uint64_t k, double s_phi = 0.01) {
  TelemetrySample s;
  s.iteration = iteration;
  s.sample = k;
  const double x = static_cast<double>(k);
  s.row = {x * 1e-3, x, 2 * x, x + 0.5, 0.0, 0.5, 0.0, 0.0, s_phi, 0.0, 0.0, 1.0, 3.5, 1.5};
  return s;
}

void feed_samples(LiveFeed& f, std::uint32_t iteration, std::uint64_t from, std::uint64_t to) {
  for (std::uint64_t k = from; k < to; ++k) f.add(sample(iteration, k));
}

const std::string kMeta =
    R"("meta":{"rig":"r","law":"blf","period":0.001,"samples":20,"iterations":3,"duration":0.02,"b_s":0.25,"settle_time":2,)"
    R"("points":5,"stride":4,"max_clients":2,"rate":20})";
const std::string kNoSummary =
    R"("summary":{"iteration":[],"J":[],"max_abs_e1":[],"e1_after_settle":[],"rms_e1":[],"max_abs_u":[],)"
    R"("rms_u":[],"constraint_ok":[],"theorem_ok":[],"clipped":[],"recomputed":[]})";
const std::string kNoStatus =
    R"("status":{"services":[],"plant":null,"store":null,"monitor":{"gaps":0,"mismatches":0,"clients":0}})";

TEST(LiveFeed, FirstUpdateHasTheRunTheDecimatedRowsAndTheRunningMaxOfSPhi) {
  LiveFeed f(small_settings());
  for (std::uint64_t k = 0; k < 10; ++k) f.add(sample(1, k, k == 5 ? -0.2 : 0.01));  // spike between kept rows
  FeedCursor c;
  const auto u = f.update(c, 100.0);
  ASSERT_TRUE(u);
  EXPECT_EQ(*u, "{" + kMeta +
                    R"(,"generation":1,"iteration":1,"reset":true,"rows":{"sample":[0,4,8],)"
                    R"("t":[0,0.004,0.008],"x1":[0,4,8],"x1d":[0.5,4.5,8.5],"x2":[0,8,16],"x2d":[0,0,0],)"
                    R"("e1":[0.5,0.5,0.5],"e2":[0,0,0],"u":[1,1,1],"u_l":[3.5,3.5,3.5],"u_r":[1.5,1.5,1.5],)"
                    R"("s_phi":[0.01,0.01,0.01]},"progress":{"sample":8,"t":0.008,"J_so_far":0.2},)" +
                    kNoSummary + "," + kNoStatus + "}");
}

TEST(LiveFeed, NextUpdatesCarryOnlyWhatTheClientHasNotSeen) {
  LiveFeed f(small_settings());
  feed_samples(f, 1, 0, 10);
  FeedCursor c;
  ASSERT_TRUE(f.update(c, 100.0));
  EXPECT_FALSE(f.update(c, 100.5)) << "nothing new within a second";
  feed_samples(f, 1, 10, 20);  // kept: 12, 16; the last sample (19) moves the progress
  const auto u = f.update(c, 100.6);
  ASSERT_TRUE(u);
  EXPECT_EQ(
      *u,
      R"({"generation":1,"iteration":1,"reset":false,"rows":{"sample":[12,16],"t":[0.012,0.016],)"
      R"("x1":[12,16],"x1d":[12.5,16.5],"x2":[24,32],"x2d":[0,0],"e1":[0.5,0.5],"e2":[0,0],"u":[1,1],)"
      R"("u_l":[3.5,3.5],"u_r":[1.5,1.5],"s_phi":[0.01,0.01]},"progress":{"sample":19,"t":0.019,"J_so_far":0.01}})");
  // A second client sees the whole iteration at once.
  FeedCursor other;
  EXPECT_NE(f.update(other, 100.6)->find(R"("reset":true,"rows":{"sample":[0,4,8,12,16],)"), std::string::npos);
}

TEST(LiveFeed, ANewIterationOrARerunStartsTheChartsAgain) {
  LiveFeed f(small_settings());
  feed_samples(f, 1, 0, 20);
  FeedCursor c;
  ASSERT_TRUE(f.update(c, 100.0));
  feed_samples(f, 2, 0, 6);
  auto u = f.update(c, 100.1);
  ASSERT_TRUE(u);
  EXPECT_EQ(u->rfind(R"({"generation":2,"iteration":2,"reset":true,"rows":{"sample":[0,4],)", 0), 0u) << *u;
  feed_samples(f, 2, 0, 2);  // the controller reran iteration 2 from the start
  u = f.update(c, 100.2);
  ASSERT_TRUE(u);
  EXPECT_EQ(u->rfind(R"({"generation":3,"iteration":2,"reset":true,"rows":{"sample":[0],)", 0), 0u) << *u;
}

TEST(LiveFeed, AMonitorThatJoinsMidIterationKeepsTheSameSamples) {
  LiveFeed f(small_settings());
  feed_samples(f, 3, 6, 14);
  FeedCursor c;
  const auto u = f.update(c, 1.0);
  EXPECT_NE(u->find(R"("iteration":3,"reset":true,"rows":{"sample":[8,12],)"), std::string::npos) << *u;
}

TEST(LiveFeed, NeverMoreRowsThanPointsEvenIfTheIterationIsLongerThanConfigured) {
  LiveFeed f(small_settings());
  feed_samples(f, 1, 0, 40);  // 40 samples, 20 expected: only the first 5 kept rows fit
  FeedCursor c;
  EXPECT_NE(f.update(c, 1.0)->find(R"("rows":{"sample":[0,4,8,12,16],)"), std::string::npos);
}

TEST(LiveFeed, NotFiniteValuesAreNullAndDoNotBecomeTheMaxOfSPhi) {
  LiveFeed f(small_settings());
  f.add(sample(1, 0, 0.03));
  f.add(sample(1, 4, std::nan("")));
  FeedCursor c;
  const auto u = f.update(c, 1.0);
  EXPECT_NE(u->find(R"("s_phi":[0.03,null]})"), std::string::npos) << *u;
  EXPECT_NE(u->find(R"("J_so_far":0.03})"), std::string::npos) << *u;
}

TEST(LiveFeed, MetricsPerIterationInOrderWithNullForNaNAndOnlyTheLatestKept) {
  LiveSettings s = small_settings();
  s.max_summaries = 2;
  LiveFeed f(s);
  math::IterationMetrics m;
  m.iteration = 2;
  m.J = 0.001;
  m.max_abs_e1 = 0.3;
  m.max_abs_e1_after_settle = 0.005;
  m.rms_e1 = 0.05;
  m.max_abs_u = 1.5;
  m.rms_u = 0.25;
  m.valve_clipped_samples = 1;
  f.summary(m);
  m.iteration = 1;
  m.J = std::nan("");
  m.constraint_ok = false;
  f.summary(m);
  FeedCursor c;
  std::string u = *f.update(c, 1.0);
  EXPECT_NE(
      u.find(R"("summary":{"iteration":[1,2],"J":[null,0.001],"max_abs_e1":[0.3,0.3],)"
             R"("e1_after_settle":[0.005,0.005],"rms_e1":[0.05,0.05],"max_abs_u":[1.5,1.5],"rms_u":[0.25,0.25],)"
             R"("constraint_ok":[false,true],"theorem_ok":[true,true],"clipped":[1,1],"recomputed":[true,true]})"),
      std::string::npos)
      << u;
  EXPECT_FALSE(f.update(c, 1.5));
  m.iteration = 3;
  f.summary(m);  // beyond max_summaries: iteration 1 goes
  u = *f.update(c, 1.6);
  EXPECT_NE(u.find(R"("summary":{"iteration":[2,3],)"), std::string::npos) << u;
}

TEST(LiveFeed, ServicesAreAliveUntilSilentForThreeSecondsAndCountTheirEventsAndFaults) {
  LiveFeed f(small_settings());
  f.health({"controller", 42, 0, 3, "alive"}, 100.0);
  f.health({"controller", 42, 1, 3, "committed iteration 1"}, 100.0);
  f.health({"controller", 42, 2, 3, "the plant went \"safe\""}, 100.0);
  FeedCursor c;
  std::string u = *f.update(c, 101.0);
  EXPECT_NE(u.find(R"("services":[{"name":"controller","pid":42,"alive":true,"age":1,"iteration":3,"events":1,)"
                   R"("faults":1,"last_event":"committed iteration 1","last_fault":"the plant went \"safe\""}])"),
            std::string::npos)
      << u;
  EXPECT_FALSE(f.update(c, 101.5)) << "the status waits a second when nothing changed";
  u = *f.update(c, 104.0);
  EXPECT_EQ(u, R"({"generation":0,"iteration":0,"status":{"services":[{"name":"controller","pid":42,"alive":false,)"
               R"("age":4,"iteration":3,"events":1,"faults":1,"last_event":"committed iteration 1",)"
               R"("last_fault":"the plant went \"safe\""}],"plant":null,"store":null,)"
               R"("monitor":{"gaps":0,"mismatches":0,"clients":0}}})");
}

TEST(LiveFeed, PlantStoreAndMonitorStateAsReceived) {
  LiveFeed f(small_settings());
  FeedCursor c;
  ASSERT_TRUE(f.update(c, 1.0));
  f.plant({3, 2, 100, 5000, 1, 2, 1, 4, 1});
  f.store({"/tmp/m.sqlite", 1, 7, 3, 30800000, 3, 0});
  f.monitor_counts(1, 2);
  ASSERT_TRUE(f.try_join());
  const auto u = f.update(c, 1.1);  // changed: sent at once
  ASSERT_TRUE(u);
  EXPECT_EQ(
      *u,
      R"({"generation":0,"iteration":0,"status":{"services":[],"plant":{"state":"safe","iteration":2,)"
      R"("samples_done":100,"samples_total":5000,"late":1,"dropped":2,"safe_events":1,)"
      R"("safe_reason":"watchdog","clipped":4},"store":{"database":"/tmp/m.sqlite","lineages":1,)"
      R"("lineage":7,"latest_iteration":3,"latest_bytes":30800000,"commits":3,"rejected_chunks":0,"quarantined":0},)"
      R"("monitor":{"gaps":1,"mismatches":2,"clients":1}}})");
}

TEST(LiveFeed, AtMostMaxClientsAtOnce) {
  LiveFeed f(small_settings());  // max_clients 2
  EXPECT_TRUE(f.try_join());
  EXPECT_TRUE(f.try_join());
  EXPECT_FALSE(f.try_join());
  EXPECT_EQ(f.clients(), 2u);
  f.leave();
  EXPECT_TRUE(f.try_join());
}

TEST(LiveFeed, SnapshotIsTheWholeState) {
  LiveFeed f(small_settings());
  feed_samples(f, 1, 0, 5);
  const std::string s = f.snapshot(1.0);
  EXPECT_EQ(s.rfind("{" + kMeta + R"(,"generation":1,"iteration":1,"reset":true,"rows":{"sample":[0,4],)", 0), 0u) << s;
  EXPECT_EQ(s, f.snapshot(1.0)) << "a snapshot changes nothing";
}

TEST(LiveFeed, StateNames) {
  EXPECT_STREQ(plant_state_name(1), "running");
  EXPECT_STREQ(plant_state_name(3), "safe");
  EXPECT_STREQ(plant_state_name(99), "unknown");
  EXPECT_STREQ(safe_reason_name(1), "watchdog");
  EXPECT_STREQ(safe_reason_name(2), "state fault");
}

}  // namespace
}  // namespace pam::services
