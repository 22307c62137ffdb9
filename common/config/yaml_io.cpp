// YAML in and out: loading an experiment file or string over the defaults (unknown keys refused),
// single-key overrides, the printed experiment (pam-sim --print-config), and load_experiment.
#include <yaml-cpp/yaml.h>

#include <sstream>

#include "config/experiment_config.hpp"
#include "config/schema.hpp"

namespace pam::config {

using namespace schema_detail;

namespace {

void walk(Experiment& x, const YAML::Node& node, const std::string& prefix) {
  for (const auto& item : node) {
    const std::string key = (prefix.empty() ? "" : prefix + ".") + item.first.as<std::string>();
    const YAML::Node& value = item.second;
    const Entry* e = find(key);
    if (!e) {
      if (value.IsMap()) {
        bool is_section = false;
        for (const auto& s : schema()) is_section = is_section || s.key.rfind(key + ".", 0) == 0;
        if (is_section) {
          walk(x, value, key);
          continue;
        }
      }
      throw ConfigError(key, "config: unknown key '" + key + "' (pam-sim --print-config lists every key)");
    }
    if (e->kind == Kind::RealList) {
      if (!value.IsSequence()) fail(key, YAML::Dump(value), "expects a list of numbers, e.g. [-1, 0, 1]");
      std::vector<double> list;
      for (const auto& v : value) {
        Entry probe = *e;
        probe.kind = Kind::Real;
        list.push_back(parse_number(probe, v.IsScalar() ? v.Scalar() : YAML::Dump(v)));
      }
      e->set_list(x, list);
      continue;
    }
    if (!value.IsScalar()) fail(key, YAML::Dump(value), "expects a single value; accepted: " + range_text(*e));
    set_entry(x, *e, value.Scalar());
  }
}

Experiment load(const YAML::Node& root, const std::string& origin) {
  Experiment x;
  if (root.IsNull()) return x;
  if (!root.IsMap()) throw ConfigError("", "config: " + origin + " is not a YAML mapping of keys");
  walk(x, root, "");
  return x;
}

}  // namespace

std::vector<ParamInfo> experiment_schema() {
  const Experiment defaults;
  std::vector<ParamInfo> out;
  for (const auto& e : schema()) out.push_back({e.key, e.get(defaults), e.unit, range_text(e), e.description});
  return out;
}

std::string experiment_yaml(const Experiment& x) {
  std::ostringstream os;
  os << "# pam-ilc experiment: every key with its value. Units in brackets.\n";
  std::vector<std::string> open;  // current section path
  for (const auto& e : schema()) {
    const ParamInfo p{e.key, e.get(x), e.unit, range_text(e), e.description};
    std::vector<std::string> parts;
    std::stringstream ks(p.key);
    for (std::string part; std::getline(ks, part, '.');) parts.push_back(part);
    std::size_t common = 0;
    while (common < open.size() && common + 1 < parts.size() && open[common] == parts[common]) ++common;
    open.resize(common);
    for (std::size_t i = common; i + 1 < parts.size(); ++i) {
      os << std::string(2 * i, ' ') << parts[i] << ":\n";
      open.push_back(parts[i]);
    }
    std::string value = p.default_value;
    if (value.empty()) value = "\"\"";
    os << std::string(2 * (parts.size() - 1), ' ') << parts.back() << ": " << value << "  # "
       << (p.unit.empty() ? "" : "[" + p.unit + "] ") << p.description << "; " << p.range << "\n";
  }
  return os.str();
}

std::string default_experiment_yaml() { return experiment_yaml(Experiment{}); }

Experiment load_experiment_file(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError("", "config: cannot read experiment file '" + path + "'");
  } catch (const YAML::Exception& ex) {
    throw ConfigError("", "config: " + path + " is not valid YAML: " + ex.what());
  }
  Experiment x = load(root, path);
  // A relative reference file is relative to the experiment file.
  if (!x.reference.file.empty() && x.reference.file.front() != '/') {
    const auto slash = path.find_last_of('/');
    if (slash != std::string::npos) x.reference.file = path.substr(0, slash + 1) + x.reference.file;
  }
  return x;
}

Experiment load_experiment_string(const std::string& yaml) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& ex) {
    throw ConfigError("", std::string("config: not valid YAML: ") + ex.what());
  }
  return load(root, "the experiment");
}

void set_value(Experiment& e, const std::string& key, const std::string& value) {
  const Entry* entry = find(key);
  if (!entry) throw ConfigError(key, "config: unknown key '" + key + "'");
  set_entry(e, *entry, value);
}

Experiment load_experiment(const std::string& path, const std::vector<std::string>& overrides) {
  Experiment e = path.empty() ? Experiment{} : load_experiment_file(path);
  for (const auto& kv : overrides) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      throw ConfigError(kv, "config: --set expects key=value, got '" + kv + "'");
    set_value(e, kv.substr(0, eq), kv.substr(eq + 1));
  }
  validate(e);
  return e;
}

}  // namespace pam::config
