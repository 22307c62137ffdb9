// The topic table (common/bus/topic_table.hpp) against what it summarises and others read by hand:
// deploy/security/access.conf (who may write and read), the governance pam-keys writes (each topic's
// protection), deploy/profiles/pam_loopback.xml (each profile) and idl/ (each type's file).
#include "bus/topic_table.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

namespace pam::bus {
namespace {

std::string read(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::ostringstream all;
  all << in.rdbuf();
  return all.str();
}

// (identity, publish|subscribe, topic) -> partition, from access.conf.
std::map<std::tuple<std::string, std::string, std::string>, std::string> grants() {
  std::map<std::tuple<std::string, std::string, std::string>, std::string> out;
  std::istringstream in(read(PAM_ACCESS_CONF));
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream w(line);
    std::string id, action, partition, t;
    if (!(w >> id >> action >> partition)) continue;
    while (w >> t) out[{id, action, t}] = partition == "-" ? "" : partition;
  }
  return out;
}

TEST(TopicTable, AccessConfGrantsWhatTheTableSaysAndNothingElse) {
  auto g = grants();
  ASSERT_FALSE(g.empty());
  for (const auto& r : topic_table()) {
    SCOPED_TRACE(r.what);
    for (const auto& w : r.writers) {
      auto it = g.find({w, "publish", r.what});
      ASSERT_NE(it, g.end()) << w << " may not publish it";
      EXPECT_EQ(it->second, r.partition);
      g.erase(it);
    }
    auto readers = r.readers;
    readers.push_back("recorder");  // pamctl record reads every topic
    for (const auto& id : readers) {
      auto it = g.find({id, "subscribe", r.what});
      ASSERT_NE(it, g.end()) << id << " may not read it";
      EXPECT_EQ(it->second, r.partition);
      g.erase(it);
    }
  }
  for (const auto& [k, partition] : g)
    ADD_FAILURE() << std::get<0>(k) << " " << std::get<1>(k) << " " << std::get<2>(k) << ": not in the table";
}

TEST(TopicTable, NoDashboardHoldsTheKeyOfATopicPlantOrControllerActOn) {
  // A reader gets its writer's payload key, and with it could make a payload the topic's other
  // readers take (DDS Security has no origin authentication for payloads): a topic the plant reads
  // is read by the plant and the recorder only, and still recorded by default; the controller's
  // states likewise.
  int commands = 0;
  for (const auto& r : topic_table()) {
    SCOPED_TRACE(r.what);
    const bool plant_reads = std::find(r.readers.begin(), r.readers.end(), "plant") != r.readers.end();
    if (plant_reads) {
      ++commands;
      EXPECT_FALSE(r.dashboard);
      EXPECT_EQ(r.readers, std::vector<std::string>{"plant"});
      EXPECT_TRUE(r.recorded);
    }
    if (r.dashboard) {
      EXPECT_TRUE(r.recorded);
    }
    EXPECT_EQ(std::find(r.readers.begin(), r.readers.end(), "dashboard") != r.readers.end(), r.dashboard);
  }
  EXPECT_EQ(commands, 3);  // valve/command, trial/command, operator/command
  // What the controller acts on (its states, the plant's statuses, memory's replies and chunks) is
  // read by the controller alone: no monitor, operator or dashboard key makes a message it takes.
  std::vector<std::string> controller_reads;
  for (const auto& r : topic_table()) {
    if (std::find(r.readers.begin(), r.readers.end(), "controller") == r.readers.end()) continue;
    SCOPED_TRACE(r.what);
    controller_reads.push_back(r.what);
    EXPECT_FALSE(r.dashboard);
    EXPECT_EQ(r.readers, std::vector<std::string>{"controller"});
  }
  EXPECT_EQ(controller_reads,
            (std::vector<std::string>{"plant/loop_state", "trial/loop_status", "memory/reply", "memory/download"}));
  // trial/status is the same statuses for the monitor, the operator (pamctl clear-fault) and dashboards.
  EXPECT_EQ(topic_row("trial/status").type, topic_row("trial/loop_status").type);
  EXPECT_EQ(topic_row("trial/status").profile, topic_row("trial/loop_status").profile);
  EXPECT_EQ(topic_row("trial/status").readers, (std::vector<std::string>{"monitor", "operator", "dashboard"}));
  EXPECT_FALSE(topic_row("valve/command").dashboard);
  // The states the controller acts on are its alone; plant/state is the same samples for dashboards,
  // which nothing of the loop reads.
  EXPECT_FALSE(topic_row("plant/loop_state").dashboard);
  EXPECT_EQ(topic_row("plant/loop_state").readers, std::vector<std::string>{"controller"});
  EXPECT_TRUE(topic_row("plant/state").dashboard);
  EXPECT_EQ(topic_row("plant/state").readers, std::vector<std::string>{"dashboard"});
  EXPECT_EQ(topic_row("plant/state").type, topic_row("plant/loop_state").type);
  EXPECT_FALSE(topic_row("memory/upload").recorded);
}

TEST(TopicTable, EachTopicsProtectionIsThatOfItsFirstGovernanceRule) {
  // The governance.xml heredoc of pam-keys: its topic rules in order.
  const std::string keys = read(PAM_KEYS_SCRIPT);
  const std::regex rule(
      "<topic_expression>([^<]*)</topic_expression>[\\s\\S]*?<metadata_protection_kind>([A-Z_]*)<"
      "/metadata_protection_kind>\\s*<data_protection_kind>([A-Z_]*)</data_protection_kind>");
  std::vector<std::tuple<std::string, std::string, std::string>> rules;
  for (auto it = std::sregex_iterator(keys.begin(), keys.end(), rule); it != std::sregex_iterator(); ++it)
    rules.emplace_back((*it)[1], (*it)[2], (*it)[3]);
  ASSERT_GE(rules.size(), 2u);
  // DDS Security's fnmatch: '*' any run of characters ('/' too); the rules hold letters, '/' and '*'.
  const auto matches = [](const std::string& glob, const std::string& name) {
    EXPECT_EQ(glob.find_first_not_of("abcdefghijklmnopqrstuvwxyz_/*"), std::string::npos) << glob;
    return std::regex_match(name, std::regex(std::regex_replace(glob, std::regex("\\*"), ".*")));
  };
  for (const auto& r : topic_table()) {
    SCOPED_TRACE(r.what);
    const std::string name = r.name("a_rig");
    const auto first =
        std::find_if(rules.begin(), rules.end(), [&](const auto& x) { return matches(std::get<0>(x), name); });
    ASSERT_NE(first, rules.end());
    EXPECT_EQ(std::get<1>(*first), r.metadata_protection);
    EXPECT_EQ(std::get<2>(*first), r.data_protection);
  }
}

TEST(TopicTable, EveryPayloadIsEncryptedAgainstAForgedPlainMessage) {
  // Fast DDS 2.9.1 takes an RTPS message without SRTPS protection as plain: only a protected payload
  // is refused when it comes unprotected (deploy/security/README.md, Distributed.security's forgery).
  for (const auto& r : topic_table()) EXPECT_EQ(r.data_protection, "ENCRYPT") << r.what;
  const std::string keys = read(PAM_KEYS_SCRIPT);
  EXPECT_EQ(keys.find("<data_protection_kind>NONE<"), std::string::npos) << "a governance rule without payload cipher";
  EXPECT_EQ(keys.find("<data_protection_kind>SIGN<"), std::string::npos)
      << "SIGN: twice as slow and slowing down on Fast DDS 2.9.1 (tests/README.md, Security cost)";
  // The message and submessage ciphers stop no forgery there (plain ones are taken) and cost 28 % of
  // a secured lockstep sample: off, for the domain and every topic.
  EXPECT_NE(keys.find("<rtps_protection_kind>NONE</rtps_protection_kind>"), std::string::npos);
  EXPECT_EQ(keys.find("<rtps_protection_kind>ENCRYPT"), std::string::npos);
  for (const auto& r : topic_table()) EXPECT_EQ(r.metadata_protection, "NONE") << r.what;
  EXPECT_EQ(keys.find("<metadata_protection_kind>ENCRYPT"), std::string::npos);
  EXPECT_EQ(keys.find("<metadata_protection_kind>SIGN"), std::string::npos);
}

TEST(TopicTable, EveryProfileAndTypeIsThere) {
  const std::string xml = read(PAM_PROFILES_DIR "/pam_loopback.xml");
  std::set<std::string> whats;
  for (const auto& r : topic_table()) {
    SCOPED_TRACE(r.what);
    EXPECT_TRUE(whats.insert(r.what).second) << "twice in the table";
    EXPECT_NE(xml.find("<data_writer profile_name=\"" + r.profile + "\""), std::string::npos);
    EXPECT_NE(xml.find("<data_reader profile_name=\"" + r.profile + "\""), std::string::npos);
    const std::string idl = read(PAM_IDL_DIR "/" + r.idl_file);
    EXPECT_NE(idl.find("struct " + r.type.substr(r.type.rfind(':') + 1) + " {"), std::string::npos) << r.idl_file;
    EXPECT_EQ(r.name("bench1"), "pam/bench1/" + r.what);
  }
  EXPECT_EQ(topic_row("plant/state").profile, "per_sample");
  EXPECT_THROW(topic_row("plant/nothing"), std::out_of_range);
}

}  // namespace
}  // namespace pam::bus
