// Shared by the tests that compare a run with pam-sim's: two iterations' metrics are the same,
// field by field and bit for bit; and the names of tests run once per law.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "math/metrics.hpp"

namespace pam::testing_support {

inline void expect_same_metrics(const math::IterationMetrics& a, const math::IterationMetrics& b) {
  EXPECT_EQ(a.iteration, b.iteration);
  EXPECT_EQ(a.J, b.J);
  EXPECT_EQ(a.constraint_ok, b.constraint_ok);
  EXPECT_EQ(a.theorem_bound_ok, b.theorem_bound_ok);
  EXPECT_EQ(a.max_abs_e1, b.max_abs_e1);
  EXPECT_EQ(a.max_abs_e1_after_settle, b.max_abs_e1_after_settle);
  EXPECT_EQ(a.rms_e1, b.rms_e1);
  EXPECT_EQ(a.max_abs_u, b.max_abs_u);
  EXPECT_EQ(a.rms_u, b.rms_u);
  EXPECT_EQ(a.valve_clipped_samples, b.valve_clipped_samples);
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.fault_samples, b.fault_samples);
}

// Test-name suffix for a law name: "fixed-layer" -> "fixed_layer".
inline std::string law_param_name(const ::testing::TestParamInfo<const char*>& info) {
  std::string s = info.param;
  for (char& ch : s)
    if (ch == '-') ch = '_';
  return s;
}

}  // namespace pam::testing_support
