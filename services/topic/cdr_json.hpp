// One description per type (issue 28 item 2): `pamctl echo`'s JSON is printed from a sample's CDR
// bytes by walking the type's struct as its idl/ file declares it (idl_schema.hpp's parse_idl, the
// same text the recordings carry as their MCAP schema), not by a hand-written function per type.
// A new field in idl/ shows up in echo, in recordings and in pam-foxglove's channels alike.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "services/topic/idl_schema.hpp"

namespace pam::services::topic {

class CdrJson {
 public:
  // The printer of `type` (pam::msg::PlantState) among `structs` (parse_idl of its file).
  // std::invalid_argument when the type, or the struct of one of its members, is not there, or a
  // member's type is not one the printer knows.
  CdrJson(std::vector<IdlStruct> structs, const std::string& type);

  // One sample's CDR bytes (XCDR1, with the 4-byte encapsulation header, as a DataWriter sends them)
  // as one JSON object: members in IDL order under their IDL names; integers in decimal; doubles
  // and floats with 17 significant digits (they read back exactly), null when not finite; strings
  // escaped; arrays and sequences as JSON arrays. An array member that follows a member named
  // `count` holds its first `count` elements only (ControllerTelemetry's rows). Sizes in the bytes
  // are not trusted: std::invalid_argument when the bytes end before the type does, a string's or
  // a sequence's length passes its bound or the bytes left, or the encapsulation is not CDR.
  std::string operator()(const std::uint8_t* data, std::size_t size) const;

  const std::string& type() const noexcept { return type_; }

  // A member's type, resolved once by the constructor: a primitive, or the index of its struct.
  struct Resolved {
    const IdlPrimitive* primitive = nullptr;
    std::size_t inner = 0;  // into the structs, when not a primitive
  };

 private:
  std::vector<IdlStruct> structs_;
  std::vector<std::vector<Resolved>> resolved_;  // per struct, per member (empty: not reachable from type)
  std::size_t root_ = 0;
  std::string type_;
};

// The printer of a pam-ilc type from its embedded idl/ file (recording.hpp's schema_of).
CdrJson json_printer(const std::string& type);

}  // namespace pam::services::topic
