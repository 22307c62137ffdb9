// The structs of an idl/ file as a small parser of the subset pam-ilc's IDL uses sees them (modules,
// constants, structs of primitive, string, sequence, array and struct members; no unions, enums or
// typedefs), and what they are in ROS 2's message language ("ros2msg", the schema encoding that
// PlotJuggler and ROS 2 tools read). The CDR bytes are the same either way (XCDR1, little endian,
// the same alignment), so a ros2msg channel passes the samples on unchanged.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace pam::services::topic {

struct IdlMember {
  std::string type;         // an IDL type as written (unsigned long, double, string, TelemetryRow)
  std::string name;         // iteration
  bool sequence = false;    // sequence<type[, bound]>
  std::uint32_t bound = 0;  // of a string<N> or sequence<T, N> (0: unbounded)
  std::uint32_t array = 0;  // type name[N] (0: not an array)
};

struct IdlStruct {
  std::string name;  // pam::msg::PlantState
  std::vector<IdlMember> members;
};

// A primitive type of the subset, as the IDL writes it: what the CDR walk (cdr_json.cpp) reads and
// what ros2msg calls it. The one table of them.
enum class IdlKind { Bool, Signed, Unsigned, Float, String };
struct IdlPrimitive {
  const char* name;  // unsigned long
  IdlKind kind;
  std::size_t size;  // bytes in CDR (and its alignment); a string: its 4-byte length
  const char* ros2;  // uint32
};
// The primitive `type` names, or nullptr (a struct's name, or a type outside the subset).
const IdlPrimitive* idl_primitive(const std::string& type);

// Every struct of an IDL text, in order. std::invalid_argument naming the line for what the subset
// does not hold (an enum, a union, an unbalanced brace).
std::vector<IdlStruct> parse_idl(const std::string& text);

// The ros2msg definition of `type` (pam::msg::PlantState) among `structs`: its fields, then the
// definition of each struct it holds (rosbag2's layout: a line of 80 '=' and "MSG: pam/Name").
// nullopt when the type is not there, a member has no ros2msg type, or a member's name is not one
// ROS 2 accepts (lower case, digits, single '_': IterationSummary's J is not).
std::optional<std::string> ros2msg_of(const std::vector<IdlStruct>& structs, const std::string& type);

// pam::msg::PlantState -> pam/msg/PlantState (a ros2msg schema name).
std::string ros2msg_name(const std::string& type);

}  // namespace pam::services::topic
