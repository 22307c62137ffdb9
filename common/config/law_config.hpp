// The config side of the law registry (internal to common/config): one row per law of
// math::law_table(), in common/config/keys_law.cpp beside the law's keys. A row says which of the
// law's keys define its lineage (lineage.cpp), which ones made up the former hash, the values the
// law shares with the trial, the plant and the other laws' keys, and the law's cross-key checks
// (validate.cpp). Every law of the math registry has exactly one row (tests/common/config).
#pragma once

#include <string>
#include <vector>

#include "config/experiment.hpp"

namespace pam::config {

struct LawConfig {
  math::LawKind kind;
  // The law.* keys that define what the law's profile holds and means: part of its lineage
  // identity (lineage_identity). law.name, the trial, the reference and the valve mapping count for
  // every law; a key marked hashed_only_if_changed counts only when it differs from its default.
  bool (*defines_lineage)(const std::string& key);
  // The law.* keys of the former hash (law_config_hash, before 2026-12-16's identity), kept so that
  // lineages stored under it are found. nullptr = defines_lineage: a law added after that date has
  // no lineage stored under the former formula.
  bool (*in_former_hash)(const std::string& key);
  // Copies the values the law shares with the trial, the valves and other keys into its parameters
  // (validate(), after the checks). nullptr = none.
  void (*share)(Experiment& e);
  // The law's cross-key checks (validate(), before the law is made for its width; throws ConfigError
  // through schema_detail::fail). nullptr = none. Every law's run, as every law's keys are set.
  void (*check)(const Experiment& e);
};

// Every row, in the order of math::law_names().
const std::vector<LawConfig>& law_configs();
// The row of a law; throws std::logic_error when the math registry has a law without a row.
const LawConfig& law_config(math::LawKind kind);

}  // namespace pam::config
