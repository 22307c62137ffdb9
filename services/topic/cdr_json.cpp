#include "services/topic/cdr_json.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "services/topic/recording.hpp"

namespace pam::services::topic {

namespace {

enum class Kind { Bool, Signed, Unsigned, Float, Double, String, Struct };

struct Primitive {
  const char* name;
  Kind kind;
  std::size_t size;
};

constexpr Primitive kPrimitives[] = {
    {"boolean", Kind::Bool, 1},    {"octet", Kind::Unsigned, 1},
    {"char", Kind::Signed, 1},     {"int8", Kind::Signed, 1},
    {"uint8", Kind::Unsigned, 1},  {"short", Kind::Signed, 2},
    {"int16", Kind::Signed, 2},    {"unsigned short", Kind::Unsigned, 2},
    {"uint16", Kind::Unsigned, 2}, {"long", Kind::Signed, 4},
    {"int32", Kind::Signed, 4},    {"unsigned long", Kind::Unsigned, 4},
    {"uint32", Kind::Unsigned, 4}, {"long long", Kind::Signed, 8},
    {"int64", Kind::Signed, 8},    {"unsigned long long", Kind::Unsigned, 8},
    {"uint64", Kind::Unsigned, 8}, {"float", Kind::Float, 4},
    {"double", Kind::Double, 8},   {"string", Kind::String, 4},
};

const Primitive* primitive(const std::string& type) {
  for (const auto& p : kPrimitives)
    if (type == p.name) return &p;
  return nullptr;
}

// The struct a member names (TelemetryRow or pam::msg::TelemetryRow), or nullptr.
const IdlStruct* find_struct(const std::vector<IdlStruct>& structs, const std::string& type) {
  const std::string scoped = "::" + type;
  for (const auto& s : structs)
    if (s.name == type ||
        (s.name.size() > scoped.size() && s.name.compare(s.name.size() - scoped.size(), scoped.size(), scoped) == 0))
      return &s;
  return nullptr;
}

void escape(std::string& out, const char* s, std::size_t n) {
  out += '"';
  for (std::size_t i = 0; i < n; ++i) {
    const char c = s[i];
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      out += b;
    } else {
      out += c;
    }
  }
  out += '"';
}

// A walk over the bytes after the encapsulation header: every read checked against the end.
class Walker {
 public:
  Walker(const std::vector<IdlStruct>& structs, const std::uint8_t* data, std::size_t size, bool little)
      : structs_(structs), data_(data), size_(size), little_(little) {}

  // One struct; into `out` when `print`, else only skipped over.
  void walk_struct(const IdlStruct& s, std::string* out, int depth) {
    if (depth > 16) throw std::invalid_argument("structs nested deeper than 16");
    if (out) *out += '{';
    std::uint64_t count = 0;
    bool have_count = false;
    for (std::size_t i = 0; i < s.members.size(); ++i) {
      const IdlMember& m = s.members[i];
      if (out) {
        if (i) *out += ',';
        escape(*out, m.name.data(), m.name.size());
        *out += ':';
      }
      if (m.sequence || m.array > 0) {
        std::uint64_t n = m.array;
        if (m.sequence) {
          n = read_uint(4);
          if (m.bound > 0 && n > m.bound)
            throw std::invalid_argument(m.name + ": a sequence of " + std::to_string(n) + " past its bound " +
                                        std::to_string(m.bound));
          if (n > size_ - pos_)  // every element takes at least a byte
            throw std::invalid_argument(m.name + ": a sequence of " + std::to_string(n) + " in " +
                                        std::to_string(size_ - pos_) + " bytes left");
        }
        const std::uint64_t shown = m.array > 0 && have_count ? std::min<std::uint64_t>(count, n) : n;
        if (out) *out += '[';
        for (std::uint64_t k = 0; k < n; ++k) {
          std::string* o = out && k < shown ? out : nullptr;
          if (o && k) *o += ',';
          value(m, o, depth);
        }
        if (out) *out += ']';
      } else {
        const std::uint64_t v = value(m, out, depth);
        if (m.name == "count") {
          count = v;
          have_count = true;
        }
      }
    }
    if (out) *out += '}';
  }

 private:
  // One value of member m's type; an unsigned one is returned too (for `count`).
  std::uint64_t value(const IdlMember& m, std::string* out, int depth) {
    const Primitive* p = primitive(m.type);
    if (!p) {
      walk_struct(*find_struct(structs_, m.type), out, depth + 1);  // checked by CdrJson's constructor
      return 0;
    }
    char b[40];
    switch (p->kind) {
      case Kind::Bool: {
        const std::uint64_t v = read_uint(1);
        if (out) *out += v ? "true" : "false";
        return v;
      }
      case Kind::Unsigned: {
        const std::uint64_t v = read_uint(p->size);
        if (out) *out += std::to_string(v);
        return v;
      }
      case Kind::Signed: {
        const std::uint64_t u = read_uint(p->size);
        const unsigned bits = static_cast<unsigned>(8 * p->size);
        const std::int64_t v =
            bits == 64 ? static_cast<std::int64_t>(u) : static_cast<std::int64_t>(u << (64 - bits)) >> (64 - bits);
        if (out) *out += std::to_string(v);
        return u;
      }
      case Kind::Float:
      case Kind::Double: {
        const std::uint64_t u = read_uint(p->size);
        double v;
        if (p->kind == Kind::Float) {
          float f;
          const auto u32 = static_cast<std::uint32_t>(u);
          std::memcpy(&f, &u32, sizeof f);
          v = f;
        } else {
          std::memcpy(&v, &u, sizeof v);
        }
        if (out) {
          if (std::isfinite(v)) {
            std::snprintf(b, sizeof b, "%.17g", v);
            *out += b;
          } else {
            *out += "null";
          }
        }
        return 0;
      }
      case Kind::String: {
        const std::uint64_t n = read_uint(4);  // with its terminating NUL
        if (n == 0) throw std::invalid_argument(m.name + ": a string of length 0 (no terminating NUL)");
        if (m.bound > 0 && n - 1 > m.bound)
          throw std::invalid_argument(m.name + ": a string of " + std::to_string(n - 1) +
                                      " characters past its bound " + std::to_string(m.bound));
        if (n > size_ - pos_)
          throw std::invalid_argument(m.name + ": a string of " + std::to_string(n) + " bytes in " +
                                      std::to_string(size_ - pos_) + " left");
        const char* s = reinterpret_cast<const char*>(data_ + pos_);
        std::size_t len = static_cast<std::size_t>(n - 1);
        if (const void* nul = std::memchr(s, 0, len)) len = static_cast<const char*>(nul) - s;
        if (out) escape(*out, s, len);
        pos_ += static_cast<std::size_t>(n);
        return 0;
      }
      case Kind::Struct: break;
    }
    return 0;
  }

  // An unsigned integer of `n` bytes, aligned to n (XCDR1: from the end of the header).
  std::uint64_t read_uint(std::size_t n) {
    const std::size_t aligned = (pos_ + n - 1) / n * n;
    if (aligned > size_ || n > size_ - aligned)
      throw std::invalid_argument("the sample ends at byte " + std::to_string(size_) + ", before its type does");
    pos_ = aligned;
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint64_t byte = data_[pos_ + (little_ ? i : n - 1 - i)];
      v |= byte << (8 * i);
    }
    pos_ += n;
    return v;
  }

  const std::vector<IdlStruct>& structs_;
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  bool little_;
};

void check_members(const std::vector<IdlStruct>& structs, const IdlStruct& s, int depth) {
  if (depth > 16) throw std::invalid_argument(s.name + ": structs nested deeper than 16");
  for (const auto& m : s.members) {
    if (primitive(m.type)) continue;
    const IdlStruct* inner = find_struct(structs, m.type);
    if (!inner) throw std::invalid_argument(s.name + "::" + m.name + ": the type '" + m.type + "' is not known");
    check_members(structs, *inner, depth + 1);
  }
}

}  // namespace

CdrJson::CdrJson(std::vector<IdlStruct> structs, const std::string& type) : structs_(std::move(structs)), type_(type) {
  const IdlStruct* s = find_struct(structs_, type_);
  if (!s) throw std::invalid_argument("no struct '" + type_ + "' in its IDL");
  check_members(structs_, *s, 0);
}

std::string CdrJson::operator()(const std::uint8_t* data, std::size_t size) const {
  // The encapsulation: 0x00 0x00 CDR big endian, 0x00 0x01 little endian; two option bytes.
  if (size < 4 || data[0] != 0 || data[1] > 1)
    throw std::invalid_argument("not a CDR sample (encapsulation " +
                                (size < 2 ? std::string("missing") : std::to_string(data[0] * 256 + data[1])) + ")");
  Walker w(structs_, data + 4, size - 4, data[1] == 1);
  std::string out;
  w.walk_struct(*find_struct(structs_, type_), &out, 0);
  return out;
}

CdrJson json_printer(const std::string& type) { return CdrJson(parse_idl(schema_of(type)), type); }

}  // namespace pam::services::topic
