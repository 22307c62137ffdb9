// The identity of what a profile was learned under: the lineage hash.
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>

#include "config/experiment_config.hpp"
#include "config/schema.hpp"
#include "util/fnv1a.hpp"

namespace pam::config {

using namespace schema_detail;

std::string law_config_hash(const Experiment& e) {
  const bool pd = e.law.kind == math::LawKind::PdIlc;
  std::string text;
  static const Experiment defaults;
  for (const auto& entry : schema()) {
    const std::string& k = entry.key;
    if (entry.hashed_only_if_changed && entry.get(e) == entry.get(defaults)) continue;
    const bool law_key = k.rfind("law.", 0) == 0;
    const bool pd_key = k.rfind("law.pd_ilc.", 0) == 0;
    bool relevant = k == "trial.period" || k == "trial.duration" || k.rfind("reference.", 0) == 0 ||
                    k == "valves.u_o" || k == "valves.alpha_u";
    if (law_key) relevant = k == "law.name" || (pd ? (pd_key || k == "law.lambda" || k == "law.mu") : !pd_key);
    if (k == "reference.file") continue;
    if (relevant) text += k + "=" + entry.get(e) + "\n";
  }
  if (e.reference.kind == "csv") {
    std::ifstream in(e.reference.file, std::ios::binary);
    text += "reference.file.content=" + std::string(std::istreambuf_iterator<char>(in), {}) + "\n";
  }
  const std::uint64_t h = util::fnv1a(text.data(), text.size());
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace pam::config
