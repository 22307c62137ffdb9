#include "services/common/rigs.hpp"

#include <algorithm>

namespace pam::services {

std::vector<config::Experiment> experiments_for_rigs(const config::Experiment& e, const std::string& list) {
  if (list.empty()) return {e};
  std::vector<config::Experiment> out;
  std::vector<std::string> names;
  std::string cur;
  for (char c : list + ",") {
    if (c != ',') {
      if (c != ' ') cur += c;
      continue;
    }
    if (cur.empty()) throw config::ConfigError("rigs", "--rigs '" + list + "': an empty rig name (a,b,c)");
    if (std::find(names.begin(), names.end(), cur) != names.end())
      throw config::ConfigError("rigs", "--rigs '" + list + "': the rig '" + cur + "' is named twice");
    names.push_back(cur);
    config::Experiment r = e;
    r.rig = cur;
    try {
      config::validate(r);
    } catch (const config::ConfigError& x) {
      throw config::ConfigError("rigs", "--rigs: " + std::string(x.what()));
    }
    out.push_back(std::move(r));
    cur.clear();
  }
  return out;
}

}  // namespace pam::services
