// YAML in and out: loading an experiment file or string over the defaults (unknown keys refused),
// single-key overrides, the printed experiment (pam-sim --print-config), and load_experiment.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "config/experiment_config.hpp"
#include "config/schema.hpp"

namespace pam::config {

using namespace schema_detail;
namespace fs = std::filesystem;

namespace {

// What a YAML node is, for messages: "a map", "a list", "nothing (null)", "a value".
std::string found(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Map: return "a map of keys";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Null: return "nothing (null)";
    case YAML::NodeType::Scalar: return "a single value";
    default: return "nothing";
  }
}

// What a key expects, for messages.
std::string expected(const Entry& e) {
  switch (e.kind) {
    case Kind::Real: return "a number (" + range_text(e) + ")";
    case Kind::Integer: return "a whole number (" + range_text(e) + ")";
    case Kind::Text: return e.choices.empty() ? std::string("a text") : "a text (" + range_text(e) + ")";
    case Kind::RealList: return "a list of numbers, e.g. [-1, 0, 1]";
  }
  return "a value";
}

// A node as it appears in a message: its YAML, on one line, at most 60 characters.
std::string shown(const YAML::Node& n) {
  std::string t;
  try {
    YAML::Emitter out;
    out << YAML::Flow << n;
    t = out.c_str();
  } catch (const std::exception&) {
    t = "?";
  }
  for (char& c : t)
    if (c == '\n' || c == '\r') c = ' ';
  if (t.size() > 60) t = t.substr(0, 57) + "...";
  return t;
}

// "trial" is a section when some key starts with "trial.".
bool is_section(const std::string& key) {
  for (const auto& s : schema())
    if (s.key.rfind(key + ".", 0) == 0) return true;
  return false;
}

// Where a key is, for messages: " (in FILE, line L)" (yaml-cpp counts lines from 0).
std::string at(const std::string& origin, const YAML::Node& key) {
  const YAML::Mark m = key.Mark();
  if (m.is_null() || m.line < 0) return "";
  return " (in " + origin + ", line " + std::to_string(m.line + 1) + ")";
}

// One entry of a map: its key checked and its value set; a section of keys is returned by its full
// key, for walk() to walk.
std::optional<std::string> walk_entry(Experiment& x, const YAML::const_iterator::value_type& item,
                                      const std::string& prefix, std::vector<std::string>& seen) {
  {
    const std::string where = prefix.empty() ? "the top level" : "'" + prefix + "'";
    if (!item.first.IsScalar())
      throw ConfigError(prefix, "config: a key in " + where + " is " + found(item.first) + " (" + shown(item.first) +
                                    "), expected a name such as trial or duration");
    const std::string key = (prefix.empty() ? "" : prefix + ".") + item.first.Scalar();
    if (std::find(seen.begin(), seen.end(), key) != seen.end())
      throw ConfigError(key, "config: key '" + key + "' is given twice");
    seen.push_back(key);
    const YAML::Node& value = item.second;
    const Entry* e = find(key);
    if (!e) {
      if (is_section(key)) {
        if (value.IsMap()) return key;
        if (value.IsNull()) return std::nullopt;  // "trial:" with every key commented out: no keys
        fail(key, shown(value), "expected a section (a map of the keys " + key + ".*), found " + found(value));
      }
      throw ConfigError(key, "config: unknown key '" + key + "' (pam-sim --print-config lists every key)");
    }
    if (e->kind == Kind::RealList) {
      if (!value.IsSequence()) fail(key, shown(value), "expected " + expected(*e) + ", found " + found(value));
      std::vector<double> list;
      Entry probe = *e;
      probe.kind = Kind::Real;
      for (const auto& v : value) {
        if (!v.IsScalar())
          fail(key, shown(value), "expected " + expected(*e) + ", found " + found(v) + " (" + shown(v) + ") in it");
        list.push_back(parse_number(probe, v.Scalar()));
      }
      e->set_list(x, list);
      return std::nullopt;
    }
    if (!value.IsScalar()) fail(key, shown(value), "expected " + expected(*e) + ", found " + found(value));
    set_entry(x, *e, value.Scalar());
  }
  return std::nullopt;
}

// Every error about an entry names the file and the line of its key; a section's entries name their own.
void walk(Experiment& x, const YAML::Node& node, const std::string& prefix, const std::string& origin) {
  std::vector<std::string> seen;
  for (const auto& item : node) {
    std::optional<std::string> section;
    try {
      section = walk_entry(x, item, prefix, seen);
    } catch (const ConfigError& err) {
      throw ConfigError(err.key(), err.what() + at(origin, item.first));
    }
    if (section) walk(x, item.second, *section, origin);
  }
}

// The experiment file or string parsed over the defaults. Every yaml-cpp exception (a bad
// conversion, too deep a nesting) becomes a ConfigError: nothing escapes as an abort.
Experiment load(const std::string& text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& ex) {
    throw ConfigError("", "config: " + origin + " is not valid YAML: " + ex.what());
  }
  if (!root.IsDefined() || root.IsNull())
    throw ConfigError(
        "", "config: " + origin + " is empty (no keys); leave out --config for the defaults, or write {} for none");
  if (!root.IsMap())
    throw ConfigError("", "config: " + origin + " is not a YAML mapping of keys: found " + found(root) + " (" +
                              shown(root) + ") at the top level, expected keys such as trial: {duration: 7}");
  Experiment x;
  try {
    walk(x, root, "", origin);
  } catch (const YAML::Exception& ex) {
    throw ConfigError("", "config: " + origin + ": " + ex.what());
  }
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
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (ec || !fs::exists(status))
    throw ConfigError("", "config: cannot read experiment file '" + path + "': no such file");
  if (!fs::is_regular_file(status))
    throw ConfigError("", "config: experiment file '" + path + "' is not a regular file (a folder or a device?)");
  const auto size = fs::file_size(path, ec);
  if (ec) throw ConfigError("", "config: cannot read experiment file '" + path + "': " + ec.message());
  if (size > kMaxExperimentFileBytes)
    throw ConfigError("", "config: experiment file '" + path + "' is " + std::to_string(size) +
                              " bytes; an experiment file is at most " + std::to_string(kMaxExperimentFileBytes) +
                              " bytes (a trajectory goes in reference.file)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError("", "config: cannot read experiment file '" + path + "'");
  std::ostringstream all;
  if (size > 0) all << in.rdbuf();
  Experiment x = load(all.str(), path);
  // A relative reference file is relative to the experiment file.
  if (!x.reference.file.empty() && x.reference.file.front() != '/') {
    const auto slash = path.find_last_of('/');
    if (slash != std::string::npos) x.reference.file = path.substr(0, slash + 1) + x.reference.file;
  }
  return x;
}

Experiment load_experiment_string(const std::string& yaml) { return load(yaml, "the experiment"); }

void set_value(Experiment& e, const std::string& key, const std::string& value) {
  const Entry* entry = find(key);
  if (!entry) {
    if (is_section(key))
      throw ConfigError(
          key, "config: '" + key + "' is a section, not a key; set one of its keys, e.g. " + key + "." + [&] {
            for (const auto& s : schema())
              if (s.key.rfind(key + ".", 0) == 0) return s.key.substr(key.size() + 1);
            return std::string();
          }() + "=...");
    throw ConfigError(key, "config: unknown key '" + key + "' (pam-sim --print-config lists every key)");
  }
  set_entry(e, *entry, value);
}

std::string get_value(const Experiment& e, const std::string& key) {
  const Entry* entry = find(key);
  if (!entry) throw ConfigError(key, "config: unknown key '" + key + "' (pam-sim --print-config lists every key)");
  return entry->get(e);
}

Experiment load_experiment(const std::string& path, const std::vector<std::string>& overrides) {
  Experiment e = path.empty() ? Experiment{} : load_experiment_file(path);
  for (const auto& kv : overrides) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) throw ConfigError(kv, "config: --set expects key=value, got '" + kv + "'");
    set_value(e, kv.substr(0, eq), kv.substr(eq + 1));
  }
  validate(e);
  return e;
}

}  // namespace pam::config
