// pam-topic's type dispatch (with_type, services/topic/topic_dds.hpp) knows the type of every row of
// the topic table: a topic added to the table with a new type and no dispatch line fails here, not
// when someone runs `pamctl echo` on it. No participant is made.
#include <gtest/gtest.h>

#include "bus/topic_table.hpp"
#include "services/topic/topic_dds.hpp"

namespace pam::services::topic {
namespace {

TEST(TopicDispatch, EveryTableTypeHasItsPubSubType) {
  for (const auto& r : bus::topic_table()) {
    std::string got;
    with_type(r.type, [&](auto p) { got = p.getName(); });
    EXPECT_EQ(got, r.type) << r.what;
  }
  EXPECT_THROW(with_type("pam::msg::Nothing", [](auto) {}), std::invalid_argument);
}

}  // namespace
}  // namespace pam::services::topic
