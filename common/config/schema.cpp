#include "config/schema.hpp"

#include <algorithm>
#include <cctype>
#include <sstream>

namespace pam::config::schema_detail {

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

std::string range_text(const Entry& e) {
  if (e.kind == Kind::Text && e.choices.empty()) return "text";
  if (e.kind == Kind::Text) {
    std::string s = "one of ";
    for (std::size_t i = 0; i < e.choices.size(); ++i) s += (i ? ", " : "") + e.choices[i];
    return s;
  }
  if (e.kind == Kind::RealList) return "increasing list of numbers";
  const bool has_lo = std::isfinite(e.lo), has_hi = std::isfinite(e.hi);
  if (has_lo && has_hi) return (e.lo_open ? "(" : "[") + fmt(e.lo) + ", " + fmt(e.hi) + (e.hi_open ? ")" : "]");
  if (has_lo) return std::string(e.lo_open ? "> " : ">= ") + fmt(e.lo);
  if (has_hi) return std::string(e.hi_open ? "< " : "<= ") + fmt(e.hi);
  return "any finite number";
}

// Builders, so the table below reads as a schema.
using RealRef = double& (*)(Experiment&);
Entry real(const char* key, RealRef ref, double lo, double hi, bool lo_open, bool hi_open, const char* unit,
           const char* description) {
  Entry e;
  e.key = key;
  e.kind = Kind::Real;
  e.lo = lo, e.hi = hi, e.lo_open = lo_open, e.hi_open = hi_open;
  e.unit = unit;
  e.description = description;
  e.set_number = [ref](Experiment& x, double v) { ref(x) = v; };
  e.get = [ref](const Experiment& x) { return fmt(ref(const_cast<Experiment&>(x))); };
  return e;
}
Entry positive(const char* key, RealRef ref, const char* unit, const char* description) {
  return real(key, ref, 0.0, INFINITY, true, false, unit, description);
}
Entry any(const char* key, RealRef ref, const char* unit, const char* description) {
  return real(key, ref, -INFINITY, INFINITY, false, false, unit, description);
}

using IntRef = int& (*)(Experiment&);
Entry integer(const char* key, IntRef ref, double lo, double hi, const char* unit, const char* description) {
  Entry e;
  e.key = key;
  e.kind = Kind::Integer;
  e.lo = lo, e.hi = hi;
  e.unit = unit;
  e.description = description;
  e.set_number = [ref](Experiment& x, double v) { ref(x) = static_cast<int>(v); };
  e.get = [ref](const Experiment& x) { return std::to_string(ref(const_cast<Experiment&>(x))); };
  return e;
}
using BoolRef = bool& (*)(Experiment&);
Entry boolean(const char* key, BoolRef ref, const char* description) {
  Entry e;
  e.key = key;
  e.kind = Kind::Text;
  e.choices = {"false", "true"};
  e.description = description;
  e.set_text = [ref](Experiment& x, const std::string& v) { ref(x) = v == "true"; };
  e.get = [ref](const Experiment& x) { return std::string(ref(const_cast<Experiment&>(x)) ? "true" : "false"); };
  return e;
}
using TextRef = std::string& (*)(Experiment&);
Entry text(const char* key, TextRef ref, std::vector<std::string> choices, const char* description) {
  Entry e;
  e.key = key;
  e.kind = Kind::Text;
  e.choices = std::move(choices);
  e.description = description;
  e.set_text = [ref](Experiment& x, const std::string& v) { ref(x) = v; };
  e.get = [ref](const Experiment& x) { return ref(const_cast<Experiment&>(x)); };
  return e;
}

std::vector<Entry> build_schema() {
  std::vector<Entry> s;
  add_law_keys(s);
  add_plant_keys(s);
  return s;
}

const std::vector<Entry>& schema() {
  static const std::vector<Entry> s = build_schema();
  return s;
}

const Entry* find(const std::string& key) {
  for (const auto& e : schema())
    if (e.key == key) return &e;
  return nullptr;
}

[[noreturn]] void fail(const std::string& key, const std::string& value, const std::string& why) {
  throw ConfigError(key, "config: " + key + " = '" + value + "': " + why);
}

double parse_number(const Entry& e, const std::string& text) {
  double v = 0.0;
  std::size_t used = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  while (used < text.size() && std::isspace(static_cast<unsigned char>(text[used]))) ++used;
  if (text.empty() || used != text.size() || !std::isfinite(v))
    fail(e.key, text,
         std::string("not a ") + (e.kind == Kind::Integer ? "whole number" : "finite number") +
             "; accepted: " + range_text(e));
  if (e.kind == Kind::Integer && v != std::floor(v))
    fail(e.key, text, "not a whole number; accepted: " + range_text(e));
  const bool below = e.lo_open ? !(v > e.lo) : !(v >= e.lo);
  const bool above = e.hi_open ? !(v < e.hi) : !(v <= e.hi);
  if (below || above)
    fail(
        e.key, text,
        "out of range; accepted: " + range_text(e) + (e.unit.empty() ? "" : " " + e.unit) + " (" + e.description + ")");
  return v;
}

void set_entry(Experiment& x, const Entry& e, const std::string& text) {
  switch (e.kind) {
    case Kind::Real:
    case Kind::Integer: e.set_number(x, parse_number(e, text)); return;
    case Kind::Text:
      if (!e.choices.empty() && std::find(e.choices.begin(), e.choices.end(), text) == e.choices.end())
        fail(e.key, text, "not accepted; accepted: " + range_text(e));
      e.set_text(x, text);
      return;
    case Kind::RealList: fail(e.key, text, "expects a YAML list of numbers, e.g. [-1, 0, 1]");
  }
}

}  // namespace pam::config::schema_detail
