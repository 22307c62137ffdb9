#include "services/topic/idl_schema.hpp"

#include <cctype>
#include <set>
#include <stdexcept>

namespace pam::services::topic {
namespace {

struct Token {
  std::string text;
  int line;
};

// Words, numbers and one-character punctuation; comments, preprocessor lines and annotations
// (@key, @bit_bound(8)) dropped.
std::vector<Token> tokenize(const std::string& s) {
  std::vector<Token> out;
  int line = 1;
  for (std::size_t i = 0; i < s.size();) {
    const char c = s[i];
    if (c == '\n') {
      ++line;
      ++i;
    } else if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
    } else if (s.compare(i, 2, "//") == 0 || c == '#') {
      while (i < s.size() && s[i] != '\n') ++i;
    } else if (s.compare(i, 2, "/*") == 0) {
      const auto end = s.find("*/", i + 2);
      if (end == std::string::npos)
        throw std::invalid_argument("idl: line " + std::to_string(line) + ": unclosed comment");
      for (std::size_t k = i; k < end; ++k) line += s[k] == '\n';
      i = end + 2;
    } else if (c == '@') {
      ++i;
      while (i < s.size() && (std::isalnum(static_cast<unsigned char>(s[i])) || s[i] == '_' || s[i] == ':')) ++i;
      if (i < s.size() && s[i] == '(') {
        const auto end = s.find(')', i);
        if (end == std::string::npos)
          throw std::invalid_argument("idl: line " + std::to_string(line) + ": unclosed annotation");
        i = end + 1;
      }
    } else if (std::isalnum(static_cast<unsigned char>(c)) || c == '_') {
      std::size_t j = i;
      while (j < s.size() && (std::isalnum(static_cast<unsigned char>(s[j])) || s[j] == '_')) ++j;
      out.push_back({s.substr(i, j - i), line});
      i = j;
    } else if (c == ':' && i + 1 < s.size() && s[i + 1] == ':') {
      out.push_back({"::", line});
      i += 2;
    } else {
      out.push_back({std::string(1, c), line});
      ++i;
    }
  }
  return out;
}

class Parser {
 public:
  explicit Parser(std::vector<Token> t) : t_(std::move(t)) {}

  std::vector<IdlStruct> all() {
    definitions("");
    if (pos_ < t_.size()) fail("'" + t_[pos_].text + "' outside any definition");
    return out_;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    const int line = pos_ < t_.size() ? t_[pos_].line : (t_.empty() ? 1 : t_.back().line);
    throw std::invalid_argument("idl: line " + std::to_string(line) + ": " + what);
  }
  const std::string& peek() const {
    static const std::string end;
    return pos_ < t_.size() ? t_[pos_].text : end;
  }
  std::string next() {
    if (pos_ >= t_.size()) fail("unexpected end");
    return t_[pos_++].text;
  }
  void expect(const std::string& s) {
    if (peek() != s) fail("expected '" + s + "', got '" + peek() + "'");
    ++pos_;
  }
  std::uint32_t number() {
    const std::string n = next();
    if (n.empty() || !std::isdigit(static_cast<unsigned char>(n[0]))) fail("expected a number, got '" + n + "'");
    return static_cast<std::uint32_t>(std::stoul(n));
  }

  // Definitions up to a '}' (or the end) in the module `scope` (pam::msg::).
  void definitions(const std::string& scope) {
    while (pos_ < t_.size() && peek() != "}") {
      const std::string w = next();
      if (w == "module") {
        const std::string name = next();
        expect("{");
        definitions(scope + name + "::");
        expect("}");
        expect(";");
      } else if (w == "const") {
        while (next() != ";") {
        }
      } else if (w == "struct") {
        const std::string name = next();
        if (peek() == ";") {  // a forward declaration
          ++pos_;
          continue;
        }
        if (peek() == ":") fail("struct inheritance is not in the subset");
        expect("{");
        IdlStruct s{scope + name, {}};
        while (peek() != "}") members(s);
        expect("}");
        expect(";");
        out_.push_back(std::move(s));
      } else {
        --pos_;
        fail("'" + w + "' is not in the subset of idl/ (module, const, struct)");
      }
    }
  }

  // One member line: a type and one or more names (double a, b[3];).
  void members(IdlStruct& s) {
    IdlMember m = type();
    while (true) {
      IdlMember one = m;
      one.name = next();
      if (peek() == "[") {
        ++pos_;
        one.array = number();
        expect("]");
        if (peek() == "[") fail("multi-dimensional arrays are not in the subset");
      }
      s.members.push_back(one);
      if (peek() == ",") {
        ++pos_;
        continue;
      }
      expect(";");
      return;
    }
  }

  IdlMember type() {
    IdlMember m;
    std::string w = next();
    if (w == "sequence") {
      expect("<");
      const IdlMember inner = type();
      if (inner.sequence) fail("a sequence of sequences is not in the subset");
      m.type = inner.type;
      m.sequence = true;
      if (peek() == ",") {
        ++pos_;
        m.bound = number();
      }
      expect(">");
      return m;
    }
    if (w == "string" || w == "wstring") {
      m.type = w;
      if (peek() == "<") {
        ++pos_;
        m.bound = number();
        expect(">");
      }
      return m;
    }
    if (w == "unsigned") w += " " + next();
    if ((w == "long" || w == "unsigned long") && peek() == "long") w += " " + next();
    while (peek() == "::") w += next() + next();  // a scoped name
    m.type = w;
    return m;
  }

  std::vector<Token> t_;
  std::size_t pos_ = 0;
  std::vector<IdlStruct> out_;
};

// The struct of `type` (a full name, or a name of `scope`'s module), or nullptr.
const IdlStruct* find(const std::vector<IdlStruct>& all, const std::string& type, const std::string& scope) {
  for (const auto& s : all)
    if (s.name == type || s.name == scope + type) return &s;
  return nullptr;
}

std::string scope_of(const std::string& name) {
  const auto p = name.rfind("::");
  return p == std::string::npos ? "" : name.substr(0, p + 2);
}

// pam::msg::TelemetryRow -> pam/TelemetryRow (how a ros2msg field and a MSG: line name it).
std::string field_type_name(const std::string& full) {
  const auto first = full.find("::");
  const auto last = full.rfind("::");
  if (first == std::string::npos) return full;
  return full.substr(0, first) + "/" + full.substr(last + 2);
}

// A field name ROS 2 accepts (rosidl): a lower-case letter, then lower-case letters, digits and single
// '_', not ending in '_'. (IterationSummary's J is not one: that type has no ros2msg form.)
bool ros2_field_name(const std::string& n) {
  if (n.empty() || n[0] < 'a' || n[0] > 'z' || n.back() == '_' || n.find("__") != std::string::npos) return false;
  return n.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") == std::string::npos;
}

// The fields of `s`, one per line; the structs it holds appended to `deps` (each once, in order).
std::optional<std::string> fields(const std::vector<IdlStruct>& all, const IdlStruct& s,
                                  std::vector<const IdlStruct*>& deps, std::set<std::string>& seen) {
  std::string out;
  for (const auto& m : s.members) {
    if (!ros2_field_name(m.name)) return std::nullopt;
    std::string t;
    if (const IdlPrimitive* p = idl_primitive(m.type)) {
      t = p->ros2;
      if (m.type == "string" && m.bound > 0) t += "<=" + std::to_string(m.bound);
    } else if (const IdlStruct* nested = find(all, m.type, scope_of(s.name))) {
      t = field_type_name(nested->name);
      if (seen.insert(nested->name).second) {
        deps.push_back(nested);
        std::vector<const IdlStruct*> inner;
        if (!fields(all, *nested, inner, seen)) return std::nullopt;
        deps.insert(deps.end(), inner.begin(), inner.end());
      }
    } else {
      return std::nullopt;  // wstring, an unknown name
    }
    if (m.sequence) t += m.bound > 0 ? "[<=" + std::to_string(m.bound) + "]" : "[]";
    if (m.array > 0) t += "[" + std::to_string(m.array) + "]";
    out += t + " " + m.name + "\n";
  }
  return out;
}

}  // namespace

const IdlPrimitive* idl_primitive(const std::string& type) {
  // name, kind, size in CDR (a string: its length), ros2msg type
  static constexpr IdlPrimitive kPrimitives[] = {
      {"boolean", IdlKind::Bool, 1, "bool"},      {"octet", IdlKind::Unsigned, 1, "byte"},
      {"char", IdlKind::Signed, 1, "char"},       {"int8", IdlKind::Signed, 1, "int8"},
      {"uint8", IdlKind::Unsigned, 1, "uint8"},   {"short", IdlKind::Signed, 2, "int16"},
      {"int16", IdlKind::Signed, 2, "int16"},     {"unsigned short", IdlKind::Unsigned, 2, "uint16"},
      {"uint16", IdlKind::Unsigned, 2, "uint16"}, {"long", IdlKind::Signed, 4, "int32"},
      {"int32", IdlKind::Signed, 4, "int32"},     {"unsigned long", IdlKind::Unsigned, 4, "uint32"},
      {"uint32", IdlKind::Unsigned, 4, "uint32"}, {"long long", IdlKind::Signed, 8, "int64"},
      {"int64", IdlKind::Signed, 8, "int64"},     {"unsigned long long", IdlKind::Unsigned, 8, "uint64"},
      {"uint64", IdlKind::Unsigned, 8, "uint64"}, {"float", IdlKind::Float, 4, "float32"},
      {"double", IdlKind::Float, 8, "float64"},   {"string", IdlKind::String, 4, "string"},
  };
  for (const auto& p : kPrimitives)
    if (type == p.name) return &p;
  return nullptr;
}

std::vector<IdlStruct> parse_idl(const std::string& text) { return Parser(tokenize(text)).all(); }

std::string ros2msg_name(const std::string& type) {
  std::string out = type;
  for (std::size_t p; (p = out.find("::")) != std::string::npos;) out.replace(p, 2, "/");
  return out;
}

std::optional<std::string> ros2msg_of(const std::vector<IdlStruct>& structs, const std::string& type) {
  const IdlStruct* s = find(structs, type, "");
  if (!s) return std::nullopt;
  std::vector<const IdlStruct*> deps;
  std::set<std::string> seen{s->name};
  auto text = fields(structs, *s, deps, seen);
  if (!text) return std::nullopt;
  for (const IdlStruct* d : deps) {
    std::vector<const IdlStruct*> none;
    std::set<std::string> again{d->name};
    auto f = fields(structs, *d, none, again);
    if (!f) return std::nullopt;
    *text += std::string(80, '=') + "\nMSG: " + field_type_name(d->name) + "\n" + *f;
  }
  return text;
}

}  // namespace pam::services::topic
