// The experiment: one struct with every parameter a service needs, loaded from one YAML file
// (see experiment_config.hpp for the schema: keys, defaults, units, ranges).
#pragma once

#include <stdexcept>
#include <string>

#include "math/law_factory.hpp"
#include "math/metrics.hpp"
#include "math/pam_plant.hpp"
#include "sim/sim_runner.hpp"

namespace pam::config {

struct ReferenceSpec {
  std::string kind = "cosine";  // cosine | csv
  double amplitude = 0.5;       // [rad]
  double period = 5.0;          // [s]; Section V: x1d = 0.5 cos(pi t / 2.5)
  double offset = 0.0;          // [rad]
  std::string file;             // csv: columns time, angle[, velocity[, acceleration]]
};

// How the plant service runs (pam-plant; pam-sim ignores it).
struct PlantServiceSpec {
  std::string clock = "lockstep";  // lockstep | realtime
  double watchdog = 0.0;           // [s] no valid command for this long -> safe output; 0 = auto
  // The watchdog deadline in force: lockstep 0.5 s, realtime 5 periods, unless set.
  double watchdog_deadline(double period) const {
    if (watchdog > 0.0) return watchdog;
    return clock == "realtime" ? 5.0 * period : 0.5;
  }
};

struct Experiment {
  std::string rig = "sim-rig";
  sim::TrialParams trial;
  ReferenceSpec reference;
  math::LawParams law;
  math::PlantParams plant;
  PlantServiceSpec plant_service;
  double settle_time = 2.0;  // metrics.settle_time [s]

  math::MetricsParams metrics() const {
    return {law.adaptive.b_s, law.adaptive.mu, settle_time};
  }
};

// A bad configuration value: what() names the key, the value and what is accepted.
class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string key, const std::string& message)
      : std::runtime_error(message), key_(std::move(key)) {}
  const std::string& key() const noexcept { return key_; }

 private:
  std::string key_;
};

}  // namespace pam::config
