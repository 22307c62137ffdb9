// The identity of what a profile was learned under (the lineage key's hash), and the former
// formula, kept so that lineages stored before the identity changed are found and continued.
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>

#include "config/experiment_config.hpp"
#include "config/law_config.hpp"
#include "config/schema.hpp"
#include "util/fnv1a.hpp"

namespace pam::config {

using namespace schema_detail;

namespace {

std::string hex(const std::string& text) {
  const std::uint64_t h = util::fnv1a(text.data(), text.size());
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// The reference file's content (its name does not matter, what it holds does).
std::string reference_content(const Experiment& e) {
  if (e.reference.kind != "csv") return "";
  std::ifstream in(e.reference.file, std::ios::binary);
  return "reference.file.content=" + std::string(std::istreambuf_iterator<char>(in), {}) + "\n";
}

// What defines every law's profile: the law itself, the time grid, the trajectory (the file's
// content, not its name) and the valve mapping.
bool defines_every_profile(const std::string& k) {
  return k == "law.name" || k == "trial.period" || k == "trial.duration" ||
         (k.rfind("reference.", 0) == 0 && k != "reference.file") || k == "valves.u_o" || k == "valves.alpha_u";
}

}  // namespace

std::string lineage_identity(const Experiment& e) {
  // What a profile means: which law's parameters, on which time grid and trajectory, through which
  // valve mapping (every law), and what the law's row in the law table (keys_law.cpp) says defines
  // it: for the adaptive laws the filtering error (lambda), the layer (mu, part of w's target mu/g1),
  // the fuzzy sets (what each theta weighs) and the robust variant. Not the gains, bounds or
  // safeguard settings: they change how a profile is learned, not what it holds. Keys added after
  // lineages were stored (hashed_only_if_changed: the robust variant's) count only when they differ
  // from their default: a robust profile is filtered between iterations, so it starts a lineage of
  // its own.
  const LawConfig& law = law_config(e.law.kind);
  static const Experiment defaults;
  std::string text = "lineage identity 2\n";
  for (const auto& entry : schema()) {
    const std::string& k = entry.key;
    if (!(defines_every_profile(k) || law.defines_lineage(k))) continue;
    if (entry.hashed_only_if_changed && entry.get(e) == entry.get(defaults)) continue;
    text += k + "=" + entry.get(e) + "\n";
  }
  return hex(text + reference_content(e));
}

std::string law_config_hash(const Experiment& e) {
  const LawConfig& law = law_config(e.law.kind);
  const auto law_keys = law.in_former_hash ? law.in_former_hash : law.defines_lineage;
  std::string text;
  static const Experiment defaults;
  for (const auto& entry : schema()) {
    const std::string& k = entry.key;
    if (!(defines_every_profile(k) || law_keys(k))) continue;
    if (entry.hashed_only_if_changed && entry.get(e) == entry.get(defaults)) continue;
    text += k + "=" + entry.get(e) + "\n";
  }
  return hex(text + reference_content(e));
}

}  // namespace pam::config
