// The JSON of a sample printed from its CDR bytes and its idl/ description (cdr_json.hpp): what
// echo prints, for every type of the topic table, and bytes that lie about their sizes.
#include "services/topic/cdr_json.hpp"

#include <gtest/gtest.h>

#include <fastdds/rtps/common/SerializedPayload.h>

#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "pam_healthPubSubTypes.h"
#include "pam_memoryPubSubTypes.h"
#include "pam_plantPubSubTypes.h"
#include "pam_telemetryPubSubTypes.h"
#include "pam_trialPubSubTypes.h"
#include "services/topic/recording.hpp"

namespace pam::services::topic {
namespace {

template <typename PubSub>
std::vector<std::uint8_t> cdr_of(typename PubSub::type& m) {
  PubSub t;
  eprosima::fastrtps::rtps::SerializedPayload_t p(t.getSerializedSizeProvider(&m)());
  EXPECT_TRUE(t.serialize(&m, &p));
  return {p.data, p.data + p.length};
}

template <typename PubSub>
std::string json_of(typename PubSub::type m) {
  const std::vector<std::uint8_t> b = cdr_of<PubSub>(m);
  return json_printer(PubSub().getName())(b.data(), b.size());
}

TEST(CdrJson, ASampleIsOneJsonLineThatReadsBackExactly) {
  msg::PlantState s;
  s.iteration(3);
  s.sample(42);
  s.t(0.0042);
  s.x1(0.1);
  s.x2(std::nan(""));
  s.flags(4);
  EXPECT_EQ(json_of<msg::PlantStatePubSubType>(s),
            R"({"iteration":3,"sample":42,"t":0.0041999999999999997,"x1":0.10000000000000001,"x2":null,"flags":4})");
  EXPECT_EQ(std::strtod("0.0041999999999999997", nullptr), 0.0042);  // 17 digits: the same double
  msg::Health h;
  h.service("plant");
  h.message("a \"quoted\"\\ line\n");
  EXPECT_EQ(json_of<msg::HealthPubSubType>(h),
            R"({"service":"plant","pid":0,"kind":0,"iteration":0,"message":"a \"quoted\"\\ line\n"})");
}

TEST(CdrJson, TelemetryCarriesItsValidRowsOnly) {
  msg::ControllerTelemetry t;
  t.iteration(2);
  t.count(2);
  t.rows()[0].sample(10);
  t.rows()[1].sample(11);
  t.rows()[1].clipped(true);
  t.rows()[2].sample(12);
  const std::string j = json_of<msg::ControllerTelemetryPubSubType>(t);
  EXPECT_NE(j.find(R"("count":2,"rows":[{"sample":10,)"), std::string::npos) << j;
  EXPECT_NE(j.find(R"("clipped":true}]})"), std::string::npos) << j;
  EXPECT_EQ(j.find(R"("sample":12,)"), std::string::npos) << j;  // row 3 on is not sent
  t.count(1000);                                                 // more than the array: all 100
  const std::string all = json_of<msg::ControllerTelemetryPubSubType>(t);
  std::size_t rows = 0;
  for (std::size_t at = all.find("\"sample\":"); at != std::string::npos; at = all.find("\"sample\":", at + 1)) ++rows;
  EXPECT_EQ(rows, msg::TELEMETRY_ROWS);
}

TEST(CdrJson, SignedIntegersBoolsAndFloatsOfTheIdlSubset) {
  const auto structs = parse_idl(
      "module m { struct Inner { short a; boolean b; }; struct S { long x; long long y; float f; Inner in[2]; "
      "sequence<unsigned short, 4> q; }; };");
  const CdrJson print(structs, "m::S");
  // x = -2, y = -3, f = 0.5, in = {(-1, true), (7, false)}, q = {1, 2} (little endian, XCDR1 alignment)
  const std::vector<std::uint8_t> b = {0,    1,    0,    0,                             // header
                                       0xfe, 0xff, 0xff, 0xff, 0,    0,    0,    0,     // x, pad to 8
                                       0xfd, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff,  // y
                                       0,    0,    0,    0x3f,                          // f
                                       0xff, 0xff, 1,    0,    7,    0,    0,    0,     // in[0], in[1], pad to 4
                                       2,    0,    0,    0,    1,    0,    2,    0};    // q
  EXPECT_EQ(print(b.data(), b.size()),
            R"({"x":-2,"y":-3,"f":0.5,"in":[{"a":-1,"b":true},{"a":7,"b":false}],"q":[1,2]})");
  EXPECT_THROW(CdrJson(structs, "m::Missing"), std::invalid_argument);
  EXPECT_THROW(CdrJson(parse_idl("module m { struct S { Nowhere n; }; };"), "m::S"), std::invalid_argument);
}

TEST(CdrJson, BytesThatEndEarlyOrLieAboutASizeAreRefusedNeverReadPast) {
  msg::MemoryRequest r;
  r.law("blf");
  r.config_hash("0123456789abcdef");
  const std::vector<std::uint8_t> full = cdr_of<msg::MemoryRequestPubSubType>(r);
  const CdrJson print = json_printer("pam::msg::MemoryRequest");
  EXPECT_NO_THROW(print(full.data(), full.size()));
  // Cut at every length: refused (the copy is exactly that long, so a read past it is ASan's to see).
  for (std::size_t n = 0; n < full.size(); ++n) {
    const std::vector<std::uint8_t> cut(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));
    bool refused = false;
    try {
      print(cut.data(), cut.size());
    } catch (const std::invalid_argument&) {
      refused = true;
    }
    // Only the padding after the last string's NUL (at most 3 bytes) may be missing.
    if (n + 3 < full.size()) {
      EXPECT_TRUE(refused) << "cut at " << n;
    }
  }
  // The law's length (after request_id and kind: at byte 4 + 12) says 2^31: past its bound and the bytes.
  std::vector<std::uint8_t> lie = full;
  lie[4 + 12 + 3] = 0x80;
  EXPECT_THROW(print(lie.data(), lie.size()), std::invalid_argument);
  lie = full;
  lie[4 + 12] = 66;  // 65 characters: past string<64>, within the bytes
  EXPECT_THROW(print(lie.data(), lie.size()), std::invalid_argument);
  lie = full;
  lie[1] = 7;  // not CDR
  EXPECT_THROW(print(lie.data(), lie.size()), std::invalid_argument);
  // Random bytes after a good header: a JSON object or a refusal, for a thousand of them.
  std::mt19937_64 rng(28);
  for (int i = 0; i < 1000; ++i) {
    std::vector<std::uint8_t> junk(4 + rng() % 200);
    for (auto& c : junk) c = static_cast<std::uint8_t>(rng());
    junk[0] = 0;
    junk[1] = 1;
    try {
      const std::string j = print(junk.data(), junk.size());
      EXPECT_EQ(j.front(), '{');
    } catch (const std::invalid_argument&) {
    }
  }
}

TEST(CdrJson, StatusesAndRequestsAsEchoPrintsThem) {
  msg::TrialStatus st;
  st.request_id(9);
  st.state(3);
  st.iteration(2);
  st.samples_done(100);
  st.samples_total(200);
  st.late_commands(1);
  st.dropped_commands(2);
  st.safe_events(3);
  st.valve_clipped(4);
  st.safe_reason(5);
  EXPECT_EQ(json_of<msg::TrialStatusPubSubType>(st),
            R"({"request_id":9,"state":3,"iteration":2,"samples_done":100,"samples_total":200,"late_commands":1,)"
            R"("dropped_commands":2,"safe_events":3,"valve_clipped":4,"safe_reason":5})");
  msg::MemoryRequest r;
  r.request_id(1);
  r.kind(4);
  r.law("blf");
  r.config_hash("39266f47a6093e59");
  r.width(7);
  r.samples(20000);
  r.lineage_id(3);
  r.iteration(2);
  r.transfer_id(11);
  r.checksum(12);
  EXPECT_EQ(json_of<msg::MemoryRequestPubSubType>(r),
            R"({"request_id":1,"kind":4,"law":"blf","config_hash":"39266f47a6093e59","width":7,"samples":20000,)"
            R"("lineage_id":3,"iteration":2,"transfer_id":11,"checksum":12,"former_config_hash":""})");
  msg::IterationSummary m;
  m.iteration(15);
  m.J(0.5);
  m.constraint_ok(true);
  m.theorem_bound_ok(false);
  m.samples(20000);
  EXPECT_EQ(json_of<msg::IterationSummaryPubSubType>(m),
            R"({"iteration":15,"J":0.5,"constraint_ok":true,"theorem_bound_ok":false,"max_abs_e1":0,)"
            R"("max_abs_e1_after_2s":0,"rms_e1":0,"max_abs_u":0,"rms_u":0,"valve_clipped_samples":0,"samples":20000})");
}

// The top-level keys of a JSON object, in order (objects and arrays inside skipped).
std::vector<std::string> keys_of(const std::string& j) {
  std::vector<std::string> keys;
  int depth = 0;
  bool in_string = false;
  std::string current;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const char c = j[i];
    if (in_string) {
      if (c == '\\') {
        current += j[++i];
        continue;
      }
      if (c == '"') {
        in_string = false;
        if (depth == 1 && i + 1 < j.size() && j[i + 1] == ':') keys.push_back(current);
        continue;
      }
      current += c;
      continue;
    }
    if (c == '"') {
      in_string = true;
      current.clear();
    } else if (c == '{' || c == '[') {
      ++depth;
    } else if (c == '}' || c == ']') {
      --depth;
    }
  }
  return keys;
}

// Every type of the topic table (but the chunks, which echo counts): a sample made by Fast DDS's
// own serializer prints as one JSON object whose keys are the IDL's members in order.
template <typename PubSub>
void keys_are_the_idl_members() {
  PubSub t;
  const std::string type = t.getName();
  typename PubSub::type m;
  const std::string j = json_of<PubSub>(m);
  std::vector<std::string> members;
  for (const auto& s : parse_idl(schema_of(type)))
    if (s.name == type)
      for (const auto& x : s.members) members.push_back(x.name);
  ASSERT_FALSE(members.empty()) << type;
  EXPECT_EQ(keys_of(j), members) << type << ": " << j;
}

TEST(CdrJson, EveryTypeOfTheTopicTablePrintsItsIdlMembersInOrder) {
  keys_are_the_idl_members<msg::PlantStatePubSubType>();
  keys_are_the_idl_members<msg::ValveCommandPubSubType>();
  keys_are_the_idl_members<msg::TrialCommandPubSubType>();
  keys_are_the_idl_members<msg::TrialStatusPubSubType>();
  keys_are_the_idl_members<msg::OperatorCommandPubSubType>();
  keys_are_the_idl_members<msg::ControllerTelemetryPubSubType>();
  keys_are_the_idl_members<msg::TelemetrySamplePubSubType>();
  keys_are_the_idl_members<msg::IterationSummaryPubSubType>();
  keys_are_the_idl_members<msg::StoreStatusPubSubType>();
  keys_are_the_idl_members<msg::HealthPubSubType>();
  keys_are_the_idl_members<msg::MemoryRequestPubSubType>();
  keys_are_the_idl_members<msg::MemoryReplyPubSubType>();
}

}  // namespace
}  // namespace pam::services::topic
