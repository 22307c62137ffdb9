// The IDL subset parser and its ros2msg form (services/topic/idl_schema.hpp), against definitions
// written out by hand from idl/ and from small texts.
#include "services/topic/idl_schema.hpp"

#include <gtest/gtest.h>

#include "services/topic/recording.hpp"

namespace pam::services::topic {
namespace {

TEST(IdlSchema, PlantStateInRos2msg) {
  // idl/pam_plant.idl: unsigned long -> uint32, unsigned long long -> uint64, double -> float64.
  EXPECT_EQ(ros2msg_schema_of("pam::msg::PlantState").value(),
            "uint32 iteration\nuint64 sample\nfloat64 t\nfloat64 x1\nfloat64 x2\nuint32 flags\n");
  EXPECT_EQ(ros2msg_name("pam::msg::PlantState"), "pam/msg/PlantState");
}

TEST(IdlSchema, BoundedStringsAndNestedArraysInRos2msg) {
  EXPECT_EQ(ros2msg_schema_of("pam::msg::Health").value(),
            "string<=32 service\nuint32 pid\nuint32 kind\nuint32 iteration\nstring<=255 message\n");
  // A struct held in an array: the field names pam/TelemetryRow, whose definition follows (rosbag2's layout).
  const std::string t = ros2msg_schema_of("pam::msg::ControllerTelemetry").value();
  const std::string head = "uint32 iteration\nuint32 count\npam/TelemetryRow[100] rows\n" + std::string(80, '=') +
                           "\nMSG: pam/TelemetryRow\nuint64 sample\nfloat64 t\n";
  EXPECT_EQ(t.substr(0, head.size()), head);
  EXPECT_NE(t.find("float64 varrho\nbool fault\nbool clipped\n"), std::string::npos);
  EXPECT_EQ(t.find("MSG:"), t.rfind("MSG:"));  // the row's definition once
}

TEST(IdlSchema, SequencesConstantsAndAnnotations) {
  const auto s = parse_idl(R"(
    // a comment with struct in it
    module a { module b {
    const unsigned long N = 3;  /* a block
                                   comment */
    struct Inner { @key long long id; octet raw[4]; };
    struct Outer {
      sequence<double, 8> bounded; sequence<float> free;
      string name; Inner one, two; boolean ok;
      sequence<Inner> many;
    };
    }; };)");
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].name, "a::b::Inner");
  ASSERT_EQ(s[1].members.size(), 7u);
  EXPECT_EQ(s[1].members[3].name, "one");
  EXPECT_EQ(s[1].members[4].name, "two");
  EXPECT_EQ(ros2msg_of(s, "a::b::Outer").value(),
            "float64[<=8] bounded\nfloat32[] free\nstring name\na/Inner one\na/Inner two\nbool ok\na/Inner[] many\n" +
                std::string(80, '=') + "\nMSG: a/Inner\nint64 id\nbyte[4] raw\n");
  EXPECT_FALSE(ros2msg_of(s, "a::b::Missing"));
}

TEST(IdlSchema, WhatTheSubsetDoesNotHoldIsSaidWithItsLine) {
  try {
    parse_idl("module m {\nstruct S { long a; };\nenum E { X, Y };\n};");
    FAIL() << "an enum was parsed";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("enum"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_idl("module m { struct S { long a; };"), std::invalid_argument);  // unbalanced
  EXPECT_THROW(parse_idl("struct S { long a[2][3]; };"), std::invalid_argument);
  // wstring has no ros2msg type: no ros2msg form (the omgidl one still serves).
  EXPECT_FALSE(ros2msg_of(parse_idl("struct W { wstring w; };"), "W"));
}

TEST(IdlSchema, EveryCatalogueTypeParsesAndAllButTheSummaryMap) {
  for (const auto& t : catalog()) {
    SCOPED_TRACE(t.type);
    const auto structs = parse_idl(schema_of(t.type));
    EXPECT_FALSE(structs.empty());
    // IterationSummary's field J is not a ROS 2 field name (lower case only): no ros2msg form.
    EXPECT_EQ(ros2msg_schema_of(t.type).has_value(), t.type != "pam::msg::IterationSummary");
  }
}

TEST(IdlSchema, OnlyFieldNamesRos2AcceptsMap) {
  for (const char* bad : {"J", "xY", "_a", "a_", "a__b", "9a"}) {
    SCOPED_TRACE(bad);
    EXPECT_FALSE(ros2msg_of(parse_idl(std::string("struct S { double ") + bad + "; };"), "S"));
  }
  EXPECT_EQ(ros2msg_of(parse_idl("struct S { double a_b2; };"), "S").value(), "float64 a_b2\n");
}

}  // namespace
}  // namespace pam::services::topic
