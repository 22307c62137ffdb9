// The controller's per-iteration work, apart from DDS: the law's step for each state sample
// (the same control_sample() as pam-sim), the metrics, and the two profiles (k-1 read, k written).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "config/experiment.hpp"
#include "math/control_law.hpp"
#include "math/metrics.hpp"
#include "math/reference.hpp"
#include "sim/sim_runner.hpp"

namespace pam::services {

class ControllerCore {
 public:
  explicit ControllerCore(const config::Experiment& e);

  std::uint32_t width() const noexcept { return static_cast<std::uint32_t>(law_->profile_width()); }
  std::uint64_t samples() const noexcept { return samples_; }
  const char* law_name() const noexcept { return law_->name(); }
  // The column of a named profile value (math::ProfileLayout), or -1 if the law has none.
  int column(const std::string& name) const { return law_->layout().index(name); }

  // The profile of iteration k-1 (all zeros before the first iteration). Throws on a wrong size.
  void set_previous(std::vector<double> profile);
  const std::vector<double>& previous() const noexcept { return prev_; }

  void begin(std::uint32_t iteration);
  // Sample n of the running iteration. Requires n == next_sample().
  sim::ControlSample step(std::uint64_t n, const math::PlantState& x);
  std::uint64_t next_sample() const noexcept { return next_sample_; }
  // Realtime: the plant skipped samples next_sample()..n-1 (it slept through their periods, or their
  // states never came): nothing was learned there, so those rows of this iteration's profile keep
  // the previous iteration's values, and the next step is sample n. n <= samples().
  void skip_to(std::uint64_t n);
  std::uint64_t skipped() const noexcept { return skipped_; }  // samples skipped in this iteration
  // After the last sample: the law's end-of-iteration pass; returns the iteration's metrics.
  math::IterationMetrics finish();
  // The profile of the iteration just finished.
  const std::vector<double>& current() const noexcept { return next_; }
  // Makes the finished iteration the previous one (after it was committed).
  void advance() { prev_.swap(next_); }

 private:
  config::Experiment e_;
  std::unique_ptr<math::ControlLaw> law_;
  std::unique_ptr<math::Reference> reference_;
  math::MetricsAccumulator metrics_;
  std::uint64_t samples_;
  std::vector<double> prev_, next_;
  std::uint64_t next_sample_ = 0;
  std::uint64_t skipped_ = 0;
};

}  // namespace pam::services
