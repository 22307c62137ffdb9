// A string as JSON text, quotes included: ", \ and the control characters escaped (\n, \r, \t by
// name, the others as \u00XX); every other byte, UTF-8 included, as it is. The one escaper of the
// live page's JSON (services/monitor/json_writer) and pamctl echo's (services/topic/cdr_json).
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

namespace pam::util {

inline void append_json_quoted(std::string& out, std::string_view s) {
  out += '"';
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  out += '"';
}

inline std::string json_quote(std::string_view s) {
  std::string q;
  q.reserve(s.size() + 2);
  append_json_quoted(q, s);
  return q;
}

}  // namespace pam::util
