// The generated DDS types exist, carry the fields the services rely on, and round-trip through
// their CDR serialisation (proves fastddsgen ran from CMake and the output compiles and links).
#include <gtest/gtest.h>

#include <fastrtps/rtps/common/SerializedPayload.h>

#include "pam_plantPubSubTypes.h"

TEST(IdlTypes, PlantStateRoundTripsThroughCdr) {
  pam::msg::PlantState in;
  in.iteration(7);
  in.sample(123456789ULL);
  in.t(0.25);
  in.x1(0.7);
  in.x2(-0.05);
  in.flags(3);
  pam::msg::PlantStatePubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  ASSERT_TRUE(type.serialize(&in, &payload));
  pam::msg::PlantState out;
  ASSERT_TRUE(type.deserialize(&payload, &out));
  EXPECT_EQ(out.iteration(), 7u);
  EXPECT_EQ(out.sample(), 123456789ULL);
  EXPECT_DOUBLE_EQ(out.t(), 0.25);
  EXPECT_DOUBLE_EQ(out.x1(), 0.7);
  EXPECT_DOUBLE_EQ(out.x2(), -0.05);
  EXPECT_EQ(out.flags(), 3u);
}

TEST(IdlTypes, PerSampleTypesArePlainAndUnkeyed) {
  // Plain (bounded, fixed size) and unkeyed: the conditions for zero-copy data-sharing.
  pam::msg::PlantStatePubSubType state;
  pam::msg::ValveCommandPubSubType command;
  EXPECT_FALSE(state.m_isGetKeyDefined);
  EXPECT_FALSE(command.m_isGetKeyDefined);
  EXPECT_TRUE(state.is_plain());
  EXPECT_TRUE(command.is_plain());
}

TEST(IdlTypes, ValveCommandRoundTripsThroughCdr) {
  pam::msg::ValveCommand in;
  in.iteration(2);
  in.sample(41);
  in.u(-1.25);
  in.u_l(1.25);
  in.u_r(3.75);
  pam::msg::ValveCommandPubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  ASSERT_TRUE(type.serialize(&in, &payload));
  pam::msg::ValveCommand out;
  ASSERT_TRUE(type.deserialize(&payload, &out));
  EXPECT_EQ(out.sample(), 41u);
  EXPECT_DOUBLE_EQ(out.u(), -1.25);
  EXPECT_DOUBLE_EQ(out.u_l(), 1.25);
  EXPECT_DOUBLE_EQ(out.u_r(), 3.75);
}
