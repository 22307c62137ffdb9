// The schema engine of pam_config (internal to common/config, not a public header): one Entry per
// key (kind, range, unit, description, how to set and get it), the table of every key
// (schema(), defined in key_table.cpp), lookup, number parsing and range checks, and the error
// every check throws. yaml_io.cpp, validate.cpp and lineage.cpp are built on it.
#pragma once

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "config/experiment.hpp"

namespace pam::config::schema_detail {

enum class Kind { Real, Integer, Text, RealList };

struct Entry {
  std::string key;
  Kind kind = Kind::Real;
  double lo = -INFINITY, hi = INFINITY;  // numbers: accepted range
  bool lo_open = false, hi_open = false;
  std::vector<std::string> choices;  // text: accepted values
  std::string unit, description;
  std::function<void(Experiment&, double)> set_number;
  std::function<void(Experiment&, const std::string&)> set_text;
  std::function<void(Experiment&, const std::vector<double>&)> set_list;
  std::function<std::string(const Experiment&)> get;
  // Keys added after stored lineages existed: part of the lineage hash only when they differ
  // from their default, so an upgrade does not orphan the profiles already stored.
  bool hashed_only_if_changed = false;
};

// A number as the schema prints it (10 significant digits).
std::string fmt(double v);
// "[lo, hi]", "> 0", "one of a, b", ... : what a key accepts, for messages and --print-config.
std::string range_text(const Entry& e);

// Builders, so the key tables read as a schema: a real in [lo, hi] (open or closed ends), a
// positive real, any real, an integer, a boolean (false | true), a text (one of choices, or any).
using RealRef = double& (*)(Experiment&);
Entry real(const char* key, RealRef ref, double lo, double hi, bool lo_open, bool hi_open, const char* unit,
           const char* description);
Entry positive(const char* key, RealRef ref, const char* unit, const char* description);
Entry any(const char* key, RealRef ref, const char* unit, const char* description);
using IntRef = int& (*)(Experiment&);
Entry integer(const char* key, IntRef ref, double lo, double hi, const char* unit, const char* description);
using BoolRef = bool& (*)(Experiment&);
Entry boolean(const char* key, BoolRef ref, const char* description);
using TextRef = std::string& (*)(Experiment&);
Entry text(const char* key, TextRef ref, std::vector<std::string> choices, const char* description);

// The key tables, section by section, appended to s (keys_law.cpp: rig, trial, reference, law;
// keys_plant.cpp: plant, valves, gateway, metrics).
void add_law_keys(std::vector<Entry>& s);
void add_plant_keys(std::vector<Entry>& s);

// Every key, in file order.
const std::vector<Entry>& schema();
const Entry* find(const std::string& key);

// Throws ConfigError "config: KEY = 'VALUE': WHY".
[[noreturn]] void fail(const std::string& key, const std::string& value, const std::string& why);
// Parses a number for e and checks it against e's range; throws ConfigError naming the key.
double parse_number(const Entry& e, const std::string& text);
// Sets e from its text form (numbers parsed and range-checked, text against the choices).
void set_entry(Experiment& x, const Entry& e, const std::string& text);

}  // namespace pam::config::schema_detail
