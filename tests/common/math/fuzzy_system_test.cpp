// Fuzzy logic system (7)-(9) with the Section V sets.
#include "math/fuzzy_system.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <stdexcept>
#include <vector>

namespace pam::math {
namespace {

// Memberships of the Section V sets at x = 0, by hand:
//   c = 0:    exp(0) = 1
//   c = ±0.5: exp(-0.5 (0.5/0.7)^2) = exp(-0.255102) = 0.774837
//   c = ±1:   exp(-0.5 (1/0.7)^2)   = exp(-1.020408) = 0.360448
//   c = ±1.5: exp(-0.5 (1.5/0.7)^2) = exp(-2.295918) = 0.100669
//   sum = 1 + 2 (0.774837 + 0.360448 + 0.100669) = 3.471908
constexpr double kMuHalf = 0.774837;
constexpr double kMuOne = 0.360448;
constexpr double kMuOneHalf = 0.100669;
constexpr double kSumAtZero = 3.471908;

FuzzyBasis section5_basis() { return FuzzyBasis({section5_fuzzy_sets(), section5_fuzzy_sets()}); }

TEST(FuzzySets, Section5HasSevenCentresFromMinus1p5To1p5AndWidth0p7) {
  const FuzzyInputSets s = section5_fuzzy_sets();
  ASSERT_EQ(s.centres.size(), 7u);
  const double expected[7] = {-1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 1.5};
  for (std::size_t j = 0; j < 7; ++j) EXPECT_NEAR(s.centres[j], expected[j], 1e-15) << j;
  EXPECT_DOUBLE_EQ(s.width, 0.7);
}

TEST(FuzzyBasis, Section5HasFortyNineRulesOnTwoInputs) {
  const FuzzyBasis b = section5_basis();
  EXPECT_EQ(b.input_count(), 2);
  EXPECT_EQ(b.rule_count(), 49);  // 7 * 7
}

TEST(FuzzyBasis, CentreRuleAtOriginMatchesHandComputation) {
  const FuzzyBasis b = section5_basis();
  Eigen::VectorXd z(49);
  const double chi[2] = {0.0, 0.0};
  b.evaluate(chi, z);
  // Centre rule (j1 = 3, j2 = 3) -> index 3 * 7 + 3 = 24: (1 / 3.471908)^2 = 0.0829590
  EXPECT_NEAR(z[24], (1.0 / kSumAtZero) * (1.0 / kSumAtZero), 1e-6);
  // Rule (j1 = 3, j2 = 4): (1 / S) (0.774837 / S)
  EXPECT_NEAR(z[25], kMuHalf / (kSumAtZero * kSumAtZero), 1e-6);
  // Rule (j1 = 0, j2 = 0), corner: (0.100669 / S)^2
  EXPECT_NEAR(z[0], (kMuOneHalf / kSumAtZero) * (kMuOneHalf / kSumAtZero), 1e-7);
  // Rule (j1 = 5, j2 = 3): (0.360448 / S) (1 / S)
  EXPECT_NEAR(z[5 * 7 + 3], kMuOne / (kSumAtZero * kSumAtZero), 1e-6);
}

TEST(FuzzyBasis, SingleInputMembershipsNormaliseToHandValues) {
  const FuzzyBasis b({section5_fuzzy_sets()});
  ASSERT_EQ(b.rule_count(), 7);
  Eigen::VectorXd z(7);
  const double chi[1] = {0.0};
  b.evaluate(chi, z);
  const double mu[7] = {kMuOneHalf, kMuOne, kMuHalf, 1.0, kMuHalf, kMuOne, kMuOneHalf};
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(z[j], mu[j] / kSumAtZero, 1e-6) << j;
}

TEST(FuzzyBasis, SumsToOneAtAnyPoint) {
  const FuzzyBasis b = section5_basis();
  Eigen::VectorXd z(49);
  const double points[][2] = {{0.0, 0.0},   {0.3, -0.7},     {1.5, 1.5}, {-2.0, 0.9},
                              {100.0, 0.0}, {-100.0, 100.0}, {5.0, -5.0}};
  for (const auto& p : points) {
    b.evaluate(p, z);
    EXPECT_NEAR(z.sum(), 1.0, 1e-12) << p[0] << "," << p[1];
    EXPECT_GE(z.minCoeff(), 0.0);
  }
}

TEST(FuzzyBasis, FarOutsideEverySetTheNearestEdgeSetTakesAll) {
  const FuzzyBasis b = section5_basis();
  Eigen::VectorXd z(49);
  // x1 = 100 is far above c = 1.5 (all memberships underflow); x2 = -100 far below c = -1.5.
  const double chi[2] = {100.0, -100.0};
  b.evaluate(chi, z);
  EXPECT_DOUBLE_EQ(z[6 * 7 + 0], 1.0);  // j1 = 6 (last), j2 = 0 (first)
}

TEST(FuzzyBasis, RulesAreOrderedWithLastInputFastest) {
  // Two sets on x1 (centres 0, 10) and three on x2 (centres 0, 10, 20), narrow width so that a
  // point on a centre activates one set only: rule l = j1 * 3 + j2.
  const FuzzyBasis b({{{0.0, 10.0}, 0.5}, {{0.0, 10.0, 20.0}, 0.5}});
  ASSERT_EQ(b.rule_count(), 6);
  Eigen::VectorXd z(6);
  const double chi[2] = {10.0, 0.0};  // j1 = 1, j2 = 0 -> l = 3
  b.evaluate(chi, z);
  // neighbours: exp(-0.5 (10/0.5)^2) = exp(-200) ~ 1.4e-87, negligible
  EXPECT_NEAR(z[3], 1.0, 1e-12);
  const double chi2[2] = {0.0, 20.0};  // j1 = 0, j2 = 2 -> l = 2
  b.evaluate(chi2, z);
  EXPECT_NEAR(z[2], 1.0, 1e-12);
}

TEST(FuzzyBasis, OutputIsDotProductOfWeightsAndBasis) {
  const FuzzyBasis b = section5_basis();
  Eigen::VectorXd p(49), z(49), z_check(49);
  for (int l = 0; l < 49; ++l) p[l] = 0.1 * l - 2.0;
  const double chi[2] = {0.4, -0.2};
  const double y = b.output(chi, p, z);
  b.evaluate(chi, z_check);
  double dot = 0.0;
  for (int l = 0; l < 49; ++l) dot += p[l] * z_check[l];
  EXPECT_NEAR(y, dot, 1e-12);
  // A constant weight vector reproduces the constant, since z sums to 1.
  Eigen::VectorXd c = Eigen::VectorXd::Constant(49, 2.5);
  EXPECT_NEAR(b.output(chi, c, z), 2.5, 1e-12);
}

TEST(FuzzyBasis, ConstructorRejectsNoInputs) {
  EXPECT_THROW(FuzzyBasis(std::vector<FuzzyInputSets>{}), std::invalid_argument);
}

TEST(FuzzyBasis, ConstructorRejectsAnInputWithoutSets) {
  EXPECT_THROW(FuzzyBasis({section5_fuzzy_sets(), {{}, 0.7}}), std::invalid_argument);
}

TEST(FuzzyBasis, ConstructorRejectsNonPositiveWidth) {
  EXPECT_THROW(FuzzyBasis({{{0.0, 1.0}, 0.0}}), std::invalid_argument);
  EXPECT_THROW(FuzzyBasis({{{0.0, 1.0}, -0.7}}), std::invalid_argument);
}

}  // namespace
}  // namespace pam::math
