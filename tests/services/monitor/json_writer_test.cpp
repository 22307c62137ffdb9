// The live page's JSON: hand-written documents, NaN and infinity as null, escaping, number format.
#include "services/monitor/json_writer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

namespace pam::services {
namespace {

TEST(JsonWriter, WritesObjectsArraysAndScalarsWithCommasInTheRightPlaces) {
  JsonWriter w;
  w.begin_object();
  w.field("a", 1).key("b").begin_array().value(1.5).value(2).end_array();
  w.field("c", "text").field("d", true).key("e").null();
  w.key("o").begin_object().end_object().key("l").begin_array().end_array();
  w.end_object();
  EXPECT_EQ(w.str(), R"({"a":1,"b":[1.5,2],"c":"text","d":true,"e":null,"o":{},"l":[]})");
}

TEST(JsonWriter, NonFiniteNumbersBecomeNull) {
  JsonWriter w;
  w.begin_array().value(std::nan("")).value(INFINITY).value(-INFINITY).value(0.25).end_array();
  EXPECT_EQ(w.str(), "[null,null,null,0.25]");
}

TEST(JsonWriter, DoublesKeepSixSignificantDigits) {
  JsonWriter w;
  w.begin_array().value(0.1 + 0.2).value(1.0 / 3.0).value(1e-7).value(70000.0).value(1234567.0).value(-0.0);
  w.value(6.9999).end_array();
  EXPECT_EQ(w.str(), "[0.3,0.333333,1e-07,70000,1.23457e+06,-0,6.9999]");
}

TEST(JsonWriter, IntegersAreExact) {
  JsonWriter w;
  w.begin_array().value(std::numeric_limits<std::uint64_t>::max()).value(std::int64_t{-3}).value(std::uint32_t{7});
  w.end_array();
  EXPECT_EQ(w.str(), "[18446744073709551615,-3,7]");
}

TEST(JsonWriter, EscapesQuotesBackslashesAndControlCharacters) {
  EXPECT_EQ(json_quote("a\"b\\c"), R"("a\"b\\c")");
  EXPECT_EQ(json_quote("line\nnext\ttab\r"), R"("line\nnext\ttab\r")");
  EXPECT_EQ(json_quote(std::string("\x01\x1f", 2)), R"("\u0001\u001f")");
  EXPECT_EQ(json_quote("s_\xcf\x86"), "\"s_\xcf\x86\"");  // UTF-8 passes through
  JsonWriter w;
  w.begin_object().field("k\"", "v").end_object();
  EXPECT_EQ(w.str(), R"({"k\"":"v"})");
}

}  // namespace
}  // namespace pam::services
