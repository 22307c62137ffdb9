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
#include "services/topic/topic_tool.hpp"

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
            R"({"service":"plant","pid":0,"kind":0,"iteration":0,"message":"a \"quoted\"\\ line\u000a"})");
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

// --- the same JSON as the hand-written printers (topic_tool.hpp's to_json), over random samples of
// every type: each field a random value, strings with quotes, backslashes and control characters.
class RandomCdr {
 public:
  RandomCdr(const std::vector<IdlStruct>& structs, std::uint64_t seed) : structs_(structs), rng_(seed) {}
  std::vector<std::uint8_t> of(const std::string& type) {
    b_ = {0, 1, 0, 0};
    structure(find(type));
    return b_;
  }

 private:
  const IdlStruct& find(const std::string& type) {
    for (const auto& s : structs_)
      if (s.name == type || s.name == "pam::msg::" + type) return s;
    throw std::invalid_argument(type);
  }
  void structure(const IdlStruct& s) {
    for (const auto& m : s.members) {
      std::uint64_t n = m.array > 0 ? m.array : 1;
      if (m.sequence) {
        n = rng_() % 4;
        put(n, 4);
      }
      for (std::uint64_t k = 0; k < n; ++k) value(m);
    }
  }
  void value(const IdlMember& m) {
    const std::string& t = m.type;
    if (t == "boolean") return put(rng_() % 2, 1);
    if (t == "unsigned long" || t == "long") return put(m.name == "count" ? rng_() % 150 : rng_() & 0xffffffff, 4);
    if (t == "unsigned long long" || t == "long long") return put(rng_(), 8);
    if (t == "double") {
      double d = std::uniform_real_distribution<double>(-1e3, 1e3)(rng_);
      if (rng_() % 10 == 0) d = std::nan("");
      std::uint64_t u;
      std::memcpy(&u, &d, sizeof u);
      return put(u, 8);
    }
    if (t == "string") {
      const std::string chars = "abc \"\\\n\x01z";
      const std::size_t len = rng_() % (m.bound > 0 ? std::min<std::uint32_t>(m.bound, 40) : 40);
      put(len + 1, 4);
      for (std::size_t i = 0; i < len; ++i) b_.push_back(static_cast<std::uint8_t>(chars[rng_() % chars.size()]));
      b_.push_back(0);
      return;
    }
    structure(find(t));
  }
  void put(std::uint64_t v, std::size_t n) {
    while ((b_.size() - 4) % n != 0) b_.push_back(0);
    for (std::size_t i = 0; i < n; ++i) b_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  const std::vector<IdlStruct>& structs_;
  std::mt19937_64 rng_;
  std::vector<std::uint8_t> b_;
};

template <typename PubSub>
void same_as_hand_written(std::uint64_t seed) {
  PubSub t;
  const std::string type = t.getName();
  const CdrJson print = json_printer(type);
  const std::vector<IdlStruct> structs = parse_idl(schema_of(type));
  RandomCdr gen(structs, seed);
  for (int i = 0; i < 50; ++i) {
    std::vector<std::uint8_t> bytes = gen.of(type);
    eprosima::fastrtps::rtps::SerializedPayload_t p(static_cast<std::uint32_t>(bytes.size()));
    std::memcpy(p.data, bytes.data(), bytes.size());
    p.length = static_cast<std::uint32_t>(bytes.size());
    typename PubSub::type m;
    ASSERT_TRUE(t.deserialize(&p, &m)) << type;
    const std::vector<std::uint8_t> again = cdr_of<PubSub>(m);
    EXPECT_EQ(print(again.data(), again.size()), to_json(m)) << type << " sample " << i;
  }
}

TEST(CdrJson, EveryTypeOfTheTopicTablePrintsAsItsHandWrittenPrinterDid) {
  same_as_hand_written<msg::PlantStatePubSubType>(1);
  same_as_hand_written<msg::ValveCommandPubSubType>(2);
  same_as_hand_written<msg::TrialCommandPubSubType>(3);
  same_as_hand_written<msg::TrialStatusPubSubType>(4);
  same_as_hand_written<msg::OperatorCommandPubSubType>(5);
  same_as_hand_written<msg::ControllerTelemetryPubSubType>(6);
  same_as_hand_written<msg::TelemetrySamplePubSubType>(7);
  same_as_hand_written<msg::IterationSummaryPubSubType>(8);
  same_as_hand_written<msg::StoreStatusPubSubType>(9);
  same_as_hand_written<msg::HealthPubSubType>(10);
  same_as_hand_written<msg::MemoryRequestPubSubType>(11);
  same_as_hand_written<msg::MemoryReplyPubSubType>(12);
}

}  // namespace
}  // namespace pam::services::topic
