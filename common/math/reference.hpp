// Desired trajectories: the Section V cosine and a user trajectory sampled in a table.
#pragma once

#include <vector>

#include "math/filtering_error.hpp"

namespace pam::math {

class Reference {
 public:
  virtual ~Reference() = default;
  // The desired angle, velocity and acceleration at time t. No allocation, no throw.
  virtual ReferenceSample at(double t) const noexcept = 0;
};

// x1d = offset + amplitude cos(2 pi t / period); Section V: 0.5 cos(pi t / 2.5).
class CosineReference final : public Reference {
 public:
  CosineReference(double amplitude, double period, double offset = 0.0);
  ReferenceSample at(double t) const noexcept override;

 private:
  double amplitude_;
  double omega_;
  double offset_;
};

// A trajectory given at increasing times. Angle, velocity and acceleration are interpolated
// linearly between the given times and held constant outside them. Velocity and acceleration
// not given are derived by central differences (one-sided at the ends), the velocity from the
// angle and the acceleration from the velocity.
class TableReference final : public Reference {
 public:
  // Throws std::invalid_argument if fewer than 2 points, times not strictly increasing, sizes
  // differ, or a value is not finite. Empty velocity/acceleration means "derive it".
  TableReference(std::vector<double> time, std::vector<double> angle, std::vector<double> velocity = {},
                 std::vector<double> acceleration = {});
  ReferenceSample at(double t) const noexcept override;
  double start_time() const noexcept { return t_.front(); }
  double end_time() const noexcept { return t_.back(); }

 private:
  std::vector<double> t_, x_, v_, a_;
};

// Central differences of y(t) (one-sided at the ends); exposed for tests.
std::vector<double> differentiate(const std::vector<double>& t, const std::vector<double>& y);

}  // namespace pam::math
