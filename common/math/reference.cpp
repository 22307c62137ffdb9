#include "math/reference.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pam::math {

CosineReference::CosineReference(double amplitude, double period, double offset)
    : amplitude_(amplitude), omega_(2.0 * M_PI / period), offset_(offset) {
  if (!(period > 0.0)) throw std::invalid_argument("cosine reference period must be > 0");
}

ReferenceSample CosineReference::at(double t) const noexcept {
  const double c = std::cos(omega_ * t);
  const double s = std::sin(omega_ * t);
  return {offset_ + amplitude_ * c, -amplitude_ * omega_ * s, -amplitude_ * omega_ * omega_ * c};
}

std::vector<double> differentiate(const std::vector<double>& t, const std::vector<double>& y) {
  const std::size_t n = t.size();
  std::vector<double> d(n, 0.0);
  if (n < 2) return d;
  d[0] = (y[1] - y[0]) / (t[1] - t[0]);
  d[n - 1] = (y[n - 1] - y[n - 2]) / (t[n - 1] - t[n - 2]);
  for (std::size_t i = 1; i + 1 < n; ++i) d[i] = (y[i + 1] - y[i - 1]) / (t[i + 1] - t[i - 1]);
  return d;
}

TableReference::TableReference(std::vector<double> time, std::vector<double> angle, std::vector<double> velocity,
                               std::vector<double> acceleration)
    : t_(std::move(time)), x_(std::move(angle)), v_(std::move(velocity)), a_(std::move(acceleration)) {
  if (t_.size() < 2) throw std::invalid_argument("a trajectory needs at least 2 points");
  if (x_.size() != t_.size()) throw std::invalid_argument("trajectory: angle and time differ in length");
  for (std::size_t i = 0; i < t_.size(); ++i) {
    if (!std::isfinite(t_[i]) || !std::isfinite(x_[i]))
      throw std::invalid_argument("trajectory: value at point " + std::to_string(i + 1) + " is not finite");
    if (i > 0 && !(t_[i] > t_[i - 1]))
      throw std::invalid_argument("trajectory: time is not strictly increasing at point " + std::to_string(i + 1));
  }
  if (v_.empty()) v_ = differentiate(t_, x_);
  if (a_.empty()) a_ = differentiate(t_, v_);
  if (v_.size() != t_.size() || a_.size() != t_.size())
    throw std::invalid_argument("trajectory: velocity or acceleration differ in length from time");
}

ReferenceSample TableReference::at(double t) const noexcept {
  if (t <= t_.front()) return {x_.front(), v_.front(), a_.front()};
  if (t >= t_.back()) return {x_.back(), v_.back(), a_.back()};
  const std::size_t hi = static_cast<std::size_t>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin());
  const std::size_t lo = hi - 1;
  const double f = (t - t_[lo]) / (t_[hi] - t_[lo]);
  auto lerp = [f, lo, hi](const std::vector<double>& y) { return y[lo] + f * (y[hi] - y[lo]); };
  return {lerp(x_), lerp(v_), lerp(a_)};
}

}  // namespace pam::math
