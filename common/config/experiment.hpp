// The experiment: one struct with every parameter a service needs, loaded from one YAML file
// (see experiment_config.hpp for the schema: keys, defaults, units, ranges). The settings of the
// components that need no math (the reference, the plant and controller services, the gateway) are
// in specs.hpp, which a component includes instead of this header when that is all it takes.
#pragma once

#include <stdexcept>
#include <string>

#include "config/specs.hpp"
#include "math/law_params.hpp"
#include "math/metrics.hpp"
#include "math/pam_plant.hpp"
#include "sim/trial.hpp"

namespace pam::config {

struct Experiment {
  std::string rig = "sim_rig";
  sim::TrialParams trial;
  ReferenceSpec reference;
  math::LawParams law;
  math::PlantParams plant;
  PlantServiceSpec plant_service;
  ControllerServiceSpec controller_service;
  GatewaySpec gateway;
  MetricsSpec metrics;      // metrics.*
  SecuritySpec security;    // security.*; not part of any lineage
  RetentionSpec retention;  // memory.retention.*; not part of any lineage

  // What the metrics of an iteration need: metrics.* with the law's b_s and mu.
  math::MetricsParams metrics_params() const { return {law.adaptive.b_s, law.adaptive.mu, metrics.settle_time}; }
};

// A bad configuration value: what() names the key, the value and what is accepted.
class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string key, const std::string& message) : std::runtime_error(message), key_(std::move(key)) {}
  const std::string& key() const noexcept { return key_; }

 private:
  std::string key_;
};

}  // namespace pam::config
