// The topic tools' core (services/topic/topic_tool.hpp): names, JSON lines, the rate meter.
#include "services/topic/topic_tool.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

namespace pam::services::topic {
namespace {

TEST(TopicTool, AShortOrAFullNameResolvesToTheCatalogue) {
  const auto a = resolve("plant/state", "sim_rig");
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->second, "pam/sim_rig/plant/state");
  EXPECT_EQ(a->first.type, "pam::msg::PlantState");
  EXPECT_EQ(a->first.profile, "per_sample");
  const auto b = resolve("pam/bench_2/controller/metrics", "ignored");
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(b->second, "pam/bench_2/controller/metrics");
  EXPECT_EQ(b->first.profile, "latched");
  EXPECT_FALSE(resolve("plant/nothing", "r").has_value());
  EXPECT_FALSE(resolve("pam/norig", "r").has_value());
  EXPECT_FALSE(resolve("memory/upload", "r")->first.dashboard);  // as deploy/security/access.conf says
  EXPECT_EQ(catalog().size(), 16u);  // plant/loop_state besides plant/state, trial/loop_status besides trial/status
  EXPECT_FALSE(resolve("plant/loop_state", "r")->first.dashboard);
}

// The catalogue's "the dashboard may read it" is what deploy/security/access.conf grants.
TEST(TopicTool, TheDashboardReadsWhatTheAccessTableGrantsIt) {
  std::ifstream in(PAM_ACCESS_CONF);
  ASSERT_TRUE(in) << PAM_ACCESS_CONF;
  std::set<std::string> granted;
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::string id, action, partition, t;
    if (!(words >> id >> action >> partition) || id != "dashboard" || action != "subscribe") continue;
    while (words >> t) granted.insert(t);
  }
  ASSERT_FALSE(granted.empty());
  std::set<std::string> readable;
  for (const auto& t : catalog())
    if (t.dashboard) readable.insert(t.what);
  EXPECT_EQ(readable, granted);
}

// Each sample as JSON: tests/services/topic/cdr_json_test.cpp.

TEST(TopicTool, TheRateIsSamplesPerSecondOverTheWindow) {
  RateMeter m(2.0);
  EXPECT_EQ(m.rate(0.0), 0.0);
  for (int i = 0; i <= 10; ++i) m.add(0.1 * i);  // 10 Hz for 1 s
  EXPECT_NEAR(m.rate(1.0), 10.0, 1e-9);
  EXPECT_EQ(m.total(), 11u);
  // The writer stopped at 1.0: at 2.5 the window (0.5, 2.5] holds the samples at 0.6 .. 1.0, 5 in 2 s.
  EXPECT_NEAR(m.rate(2.5), 2.5, 1e-9);
  EXPECT_EQ(m.rate(5.0), 0.0);  // all older than the window
}

TEST(TopicTool, TheRateOfAWriterThatStopsFallsWithTheWindow) {
  // 10 Hz for 10 s, then nothing (the plant between two iterations): 10 Hz at 10 s, 5 Hz at 11 s
  // (the window (9, 11] holds the 10 samples of (9, 10]), 0 at 12 s. (The span from the first arrival
  // to the last said 10 Hz until 12 s: a check of hz against its own counts failed on it, 7.9 % off.)
  RateMeter m(2.0);
  for (int i = 0; i <= 100; ++i) m.add(0.1 * i);
  EXPECT_NEAR(m.rate(10.0), 10.0, 1e-9);
  EXPECT_NEAR(m.rate(11.0), 5.0, 1e-9);
  EXPECT_EQ(m.rate(12.0), 0.0);
}

TEST(TopicTool, TheRateCountsEverySamplePublishedNotOnlyThoseKept) {
  // hz looks every 10 ms and learns from the sequence numbers how many were published since: 50
  // per look is 5,000 Hz, whatever the reader's history kept.
  RateMeter m(2.0);
  for (int i = 0; i <= 100; ++i) m.add(0.01 * i, 50);
  EXPECT_NEAR(m.rate(1.0), 5000.0, 1e-6);
  EXPECT_EQ(m.total(), 101u * 50u);
  m.add(1.01, 0);  // a look that found nothing adds nothing
  EXPECT_EQ(m.total(), 101u * 50u);
}

}  // namespace
}  // namespace pam::services::topic
