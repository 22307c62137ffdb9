// One pam-memory or pam-monitor for several rigs (--rigs a,b,c; issue 15, part 4): the experiment
// once per rig, the same settings under each rig's name. Each rig keeps its own topics
// (pam/<rig>/...) and, in the store, its own lineages (keyed by rig, law and configuration).
#pragma once

#include <string>
#include <vector>

#include "config/experiment_config.hpp"

namespace pam::services {

// `list` empty: {e}. Otherwise one copy of e per name of the comma-separated list, each validated
// as its rig (config::ConfigError naming --rigs for a bad or repeated name).
std::vector<config::Experiment> experiments_for_rigs(const config::Experiment& e, const std::string& list);

}  // namespace pam::services
