#include "services/controller/controller_core.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "config/experiment_config.hpp"
#include "math/law_factory.hpp"

namespace pam::services {

ControllerCore::ControllerCore(const config::Experiment& e)
    : e_(e),
      law_(math::make_law(e.law)),
      reference_(config::make_reference(e)),
      metrics_(e.metrics_params()),
      samples_(e.trial.samples()) {
  prev_.assign(samples_ * width(), 0.0);
  next_.assign(samples_ * width(), 0.0);
}

void ControllerCore::set_previous(std::vector<double> profile) {
  if (profile.size() != prev_.size())
    throw std::runtime_error("controller: a profile of " + std::to_string(profile.size()) + " values, expected " +
                             std::to_string(prev_.size()));
  prev_ = std::move(profile);
}

void ControllerCore::begin(std::uint32_t iteration) {
  law_->begin_iteration();
  metrics_.begin(iteration);
  std::fill(next_.begin(), next_.end(), 0.0);
  next_sample_ = 0;
  skipped_ = 0;
}

void ControllerCore::skip_to(std::uint64_t n) {
  if (n > samples_)
    throw std::out_of_range("controller: skip to sample " + std::to_string(n) + " of " + std::to_string(samples_));
  if (n <= next_sample_) return;
  const std::size_t w = width();
  std::copy(prev_.begin() + static_cast<std::ptrdiff_t>(next_sample_ * w),
            prev_.begin() + static_cast<std::ptrdiff_t>(n * w),
            next_.begin() + static_cast<std::ptrdiff_t>(next_sample_ * w));
  skipped_ += n - next_sample_;
  next_sample_ = n;
}

sim::ControlSample ControllerCore::step(std::uint64_t n, const math::PlantState& x) {
  const std::size_t w = width();
  const double t = static_cast<double>(n) * e_.trial.period;
  const sim::ControlSample c = sim::control_sample(*law_, *reference_, e_.plant.pam, e_.plant.valves, t, x,
                                                   prev_.data() + n * w, next_.data() + n * w);
  metrics_.add(sim::metrics_sample(c));
  next_sample_ = n + 1;
  return c;
}

math::IterationMetrics ControllerCore::finish() {
  law_->end_iteration(next_.data(), samples_);
  return metrics_.result();
}

}  // namespace pam::services
