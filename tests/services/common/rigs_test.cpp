// pam-memory / pam-monitor --rigs: one experiment per rig, each checked as its rig.
#include "services/common/rigs.hpp"

#include <gtest/gtest.h>

using namespace pam;

namespace {
std::string error_of(const std::string& list) {
  try {
    services::experiments_for_rigs(config::Experiment{}, list);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Rigs, NoListIsTheExperimentsOwnRig) {
  config::Experiment e;
  e.rig = "bench1";
  const auto out = services::experiments_for_rigs(e, "");
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].rig, "bench1");
}

TEST(Rigs, EachNameGetsTheSameSettingsUnderItsName) {
  config::Experiment e;
  e.trial.iterations = 7;
  const auto out = services::experiments_for_rigs(e, "a, b,c_3");
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].rig, "a");
  EXPECT_EQ(out[1].rig, "b");
  EXPECT_EQ(out[2].rig, "c_3");
  for (const auto& r : out) EXPECT_EQ(r.trial.iterations, 7u);
}

TEST(Rigs, BadListsAreRefusedWithTheReason) {
  EXPECT_NE(error_of("a,,b").find("an empty rig name"), std::string::npos);
  EXPECT_NE(error_of("a,").find("an empty rig name"), std::string::npos);
  EXPECT_NE(error_of("a,b,a").find("the rig 'a' is named twice"), std::string::npos);
  EXPECT_NE(error_of("a,b-c").find("rig = 'b-c'"), std::string::npos);
}
