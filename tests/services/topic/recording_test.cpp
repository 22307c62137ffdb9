// The recording core (services/topic/recording.hpp): which topics, their schemas, the file's
// channels read back with McapReader, the checks a replay makes of a file, its pacing and the
// domains it refuses.
#include "services/topic/recording.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>

#include "io/mcap_reader.hpp"

namespace pam::services::topic {
namespace {

TEST(Recording, MonitoringTopicsByDefaultEveryTopicWithAll) {
  std::set<std::string> some, all;
  for (const auto& t : recorded_topics(false)) some.insert(t.what);
  for (const auto& t : recorded_topics(true)) all.insert(t.what);
  EXPECT_EQ(all.size(), catalog().size());
  EXPECT_TRUE(some.count("plant/state") && some.count("controller/telemetry") && some.count("controller/metrics"));
  // The plant's commands too (read with the recorder identity: no dashboard may read them).
  EXPECT_TRUE(some.count("valve/command") && some.count("trial/command") && some.count("operator/command"));
  EXPECT_FALSE(some.count("memory/upload") || some.count("memory/download") || some.count("memory/request"));
  EXPECT_TRUE(all.count("memory/upload") && all.count("memory/download"));
  EXPECT_FALSE(some.count("controller/telemetry_sample"));  // the batched telemetry holds its rows
  EXPECT_TRUE(all.count("controller/telemetry_sample"));
}

TEST(Recording, EveryTypeHasTheIdlFileThatDefinesItAsItsSchema) {
  for (const auto& t : catalog()) {
    const std::string idl = schema_of(t.type);
    const std::string name = t.type.substr(t.type.rfind(':') + 1);
    EXPECT_NE(idl.find("struct " + name + " {"), std::string::npos) << t.type << " in " << idl_file_of(t.type);
    EXPECT_NE(idl.find("module msg {"), std::string::npos);
  }
  EXPECT_EQ(idl_file_of("pam::msg::ValveCommand"), "pam_plant.idl");
  EXPECT_THROW(idl_file_of("pam::msg::Nothing"), std::invalid_argument);
}

TEST(Recording, TheFileHasOneSchemaPerTypeOneChannelPerTopicAndHowTheRunStarted) {
  const std::string path = (std::filesystem::temp_directory_path() / "pam_recording_test.mcap").string();
  {
    Recording r(path, "bench_1", "--set\nrig=bench_1");
    const TopicInfo state = resolve("plant/state", "x")->first;
    const uint16_t a = r.channel(state);
    EXPECT_EQ(r.channel(state), a);                                      // made once
    const uint16_t b = r.channel(resolve("valve/command", "x")->first);  // same file, same schema
    const uint16_t c = r.channel(resolve("controller/metrics", "x")->first);
    const uint8_t cdr[8] = {0, 1, 0, 0, 42, 0, 0, 0};
    r.write(a, 10, 9, cdr, sizeof cdr);
    r.write(c, 11, 10, cdr, sizeof cdr);
    EXPECT_NE(a, b);
    r.close();
  }
  io::McapReader in(path);
  int n = 0;
  while (in.next()) ++n;
  EXPECT_EQ(n, 2);
  EXPECT_EQ(in.metadata().at("pam-ilc").at("rig"), "bench_1");
  EXPECT_EQ(in.metadata().at("pam-ilc").at("args"), "--set\nrig=bench_1");
  ASSERT_EQ(in.channels().size(), 3u);
  ASSERT_EQ(in.schemas().size(), 3u);  // one per type (two of them with the text of pam_plant.idl)
  const auto& ch = in.channels().at(1);
  EXPECT_EQ(ch.topic, "pam/bench_1/plant/state");
  EXPECT_EQ(ch.message_encoding, "cdr");
  EXPECT_EQ(ch.metadata.at("qos_profile"), "per_sample");
  EXPECT_EQ(in.schemas().at(ch.schema_id).name, "pam::msg::PlantState");
  EXPECT_EQ(in.schemas().at(ch.schema_id).encoding, "omgidl");
  EXPECT_EQ(in.schemas().at(in.channels().at(2).schema_id).name, "pam::msg::ValveCommand");
  std::filesystem::remove(path);
}

TEST(Recording, AReplayChecksEachChannelAgainstTheCatalogue) {
  ReplayChannel c;
  EXPECT_FALSE(check_channel("pam/r1/plant/state", "pam::msg::PlantState", "cdr", c).has_value());
  EXPECT_EQ(c.topic, "pam/r1/plant/state");
  EXPECT_EQ(c.info.profile, "per_sample");
  EXPECT_NE(check_channel("pam/r1/plant/state", "pam::msg::Health", "cdr", c)->find("not pam::msg::PlantState"),
            std::string::npos);
  EXPECT_NE(check_channel("/rosout", "rcl_interfaces/Log", "cdr", c)->find("not a pam-ilc topic"), std::string::npos);
  EXPECT_NE(check_channel("pam/r1/plant/state", "pam::msg::PlantState", "json", c)->find("not cdr"), std::string::npos);
}

TEST(Recording, AReplayKeepsTheRecordedSpacingDividedByTheRate) {
  ReplayClock as_recorded(1.0), twice(2.0), fast(0.0);
  EXPECT_EQ(as_recorded.due(5'000'000'000), 0.0);  // the first message: at once
  EXPECT_DOUBLE_EQ(as_recorded.due(5'500'000'000), 0.5);
  EXPECT_DOUBLE_EQ(as_recorded.due(7'000'000'000), 2.0);
  EXPECT_EQ(as_recorded.due(4'000'000'000), 0.0);  // logged before the first one: at once
  twice.due(1'000'000'000);
  EXPECT_DOUBLE_EQ(twice.due(2'000'000'000), 0.5);
  fast.due(1);
  EXPECT_EQ(fast.due(9'000'000'000), 0.0);
}

TEST(Recording, AReplayRefusesTheLiveRunsDomainAndADomainWithWritersOfTheRig) {
  EXPECT_FALSE(replay_domain_refusal(9, 0, 0, "sim_rig").has_value());
  EXPECT_FALSE(replay_domain_refusal(9, std::nullopt, 0, "sim_rig").has_value());
  EXPECT_NE(replay_domain_refusal(0, 0, 0, "sim_rig")->find("domain 0 is the domain of the run"), std::string::npos);
  EXPECT_NE(replay_domain_refusal(9, 0, 3, "sim_rig")->find("3 writer(s) of pam/sim_rig/"), std::string::npos);
}

}  // namespace
}  // namespace pam::services::topic
