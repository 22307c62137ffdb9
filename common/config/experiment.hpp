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

// Where a key lands: in a field named as the key's last part (tests/style/key_fields.py checks it),
// in the struct of its section (trial.* in trial, gateway.* in gateway, metrics.*, security.*),
// except where a key belongs to a struct the paper's equations take whole:
//   law.* (but law.pd_ilc.*)            -> law.adaptive.*: the three adaptive laws' parameters, with
//                                          law.bounds.* and law.safeguard.* (mode -> safeguard) flat
//   plant.<Table 1 constant>            -> plant.pam.* (alpha0..3, eps0, b_v, r, l0, J), which (6) takes
//   valves.u_o, valves.alpha_u          -> plant.pam.*: Table 1's u_p and k_u, in the map (1) and in (6)
//   valves.v_min, valves.v_max          -> plant.valves.*
//   plant.<service key>, controller.*   -> plant_service.*, controller_service.* (clock, watchdog, CPUs)
//   memory.retention.*                  -> retention.*
// (Naming those fields as the keys would split the model's structs or merge the services into them.)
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
