#include "services/topic/cdr_json.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "services/topic/recording.hpp"
#include "util/json_quote.hpp"

namespace pam::services::topic {

namespace {

using Resolved = CdrJson::Resolved;

// The index of the struct a member names (TelemetryRow or pam::msg::TelemetryRow), or -1.
long find_struct(const std::vector<IdlStruct>& structs, const std::string& type) {
  const std::string scoped = "::" + type;
  for (std::size_t i = 0; i < structs.size(); ++i) {
    const std::string& n = structs[i].name;
    if (n == type || (n.size() > scoped.size() && n.compare(n.size() - scoped.size(), scoped.size(), scoped) == 0))
      return static_cast<long>(i);
  }
  return -1;
}

// A walk over the bytes after the encapsulation header: every read checked against the end.
class Walker {
 public:
  Walker(const std::vector<IdlStruct>& structs, const std::vector<std::vector<Resolved>>& resolved,
         const std::uint8_t* data, std::size_t size, bool little)
      : structs_(structs), resolved_(resolved), data_(data), size_(size), little_(little) {}

  // Struct `index`; into `out` when `print`, else only skipped over.
  void walk_struct(std::size_t index, std::string* out, int depth) {
    if (depth > 16) throw std::invalid_argument("structs nested deeper than 16");
    const IdlStruct& s = structs_[index];
    const std::vector<Resolved>& types = resolved_[index];
    if (out) *out += '{';
    std::uint64_t count = 0;
    bool have_count = false;
    for (std::size_t i = 0; i < s.members.size(); ++i) {
      const IdlMember& m = s.members[i];
      if (out) {
        if (i) *out += ',';
        util::append_json_quoted(*out, m.name);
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
          value(m, types[i], o, depth);
        }
        if (out) *out += ']';
      } else {
        const std::uint64_t v = value(m, types[i], out, depth);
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
  std::uint64_t value(const IdlMember& m, const Resolved& type, std::string* out, int depth) {
    const IdlPrimitive* p = type.primitive;
    if (!p) {
      walk_struct(type.inner, out, depth + 1);
      return 0;
    }
    char b[40];
    switch (p->kind) {
      case IdlKind::Bool: {
        const std::uint64_t v = read_uint(1);
        if (out) *out += v ? "true" : "false";
        return v;
      }
      case IdlKind::Unsigned: {
        const std::uint64_t v = read_uint(p->size);
        if (out) *out += std::to_string(v);
        return v;
      }
      case IdlKind::Signed: {
        const std::uint64_t u = read_uint(p->size);
        const unsigned bits = static_cast<unsigned>(8 * p->size);
        const std::int64_t v =
            bits == 64 ? static_cast<std::int64_t>(u) : static_cast<std::int64_t>(u << (64 - bits)) >> (64 - bits);
        if (out) *out += std::to_string(v);
        return u;
      }
      case IdlKind::Float: {
        const std::uint64_t u = read_uint(p->size);
        double v;
        if (p->size == 4) {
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
      case IdlKind::String: {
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
        if (out) util::append_json_quoted(*out, std::string_view(s, len));
        pos_ += static_cast<std::size_t>(n);
        return 0;
      }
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
  const std::vector<std::vector<Resolved>>& resolved_;
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  bool little_;
};

// Every member type of struct `index` and of the structs it holds, checked and resolved into `out`.
void resolve(const std::vector<IdlStruct>& structs, std::size_t index, std::vector<std::vector<Resolved>>& out,
             int depth) {
  const IdlStruct& s = structs[index];
  if (depth > 16) throw std::invalid_argument(s.name + ": structs nested deeper than 16");
  std::vector<Resolved> types(s.members.size());
  for (std::size_t i = 0; i < s.members.size(); ++i) {
    const IdlMember& m = s.members[i];
    if ((types[i].primitive = idl_primitive(m.type))) continue;
    const long inner = find_struct(structs, m.type);
    if (inner < 0) throw std::invalid_argument(s.name + "::" + m.name + ": the type '" + m.type + "' is not known");
    types[i].inner = static_cast<std::size_t>(inner);
    resolve(structs, types[i].inner, out, depth + 1);
  }
  out[index] = std::move(types);
}

}  // namespace

CdrJson::CdrJson(std::vector<IdlStruct> structs, const std::string& type) : structs_(std::move(structs)), type_(type) {
  const long root = find_struct(structs_, type_);
  if (root < 0) throw std::invalid_argument("no struct '" + type_ + "' in its IDL");
  root_ = static_cast<std::size_t>(root);
  resolved_.resize(structs_.size());
  resolve(structs_, root_, resolved_, 0);
}

std::string CdrJson::operator()(const std::uint8_t* data, std::size_t size) const {
  // The encapsulation: 0x00 0x00 CDR big endian, 0x00 0x01 little endian; two option bytes.
  if (size < 4 || data[0] != 0 || data[1] > 1)
    throw std::invalid_argument("not a CDR sample (encapsulation " +
                                (size < 2 ? std::string("missing") : std::to_string(data[0] * 256 + data[1])) + ")");
  Walker w(structs_, resolved_, data + 4, size - 4, data[1] == 1);
  std::string out;
  w.walk_struct(root_, &out, 0);
  return out;
}

CdrJson json_printer(const std::string& type) { return CdrJson(parse_idl(schema_of(type)), type); }

}  // namespace pam::services::topic
