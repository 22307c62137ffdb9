// The law registry: every control law of the library, one row each in law_table() (its kind,
// name, where it is in the paper, whether it is one of the paper's three, how it is made from its
// parameters, the layout of its stored profile), and the look-ups built on it (law_names(),
// make_law, layout_for). An explicit table, not self-registering objects: pam_math is a static
// library, and the linker drops registration objects nothing references.
//
// Adding a law, on the math side (the law's own class goes in its own files, and their .cpp in
// CMakeLists.txt): a LawKind and its parameters in LawParams if it has its own (law_params.hpp),
// and its row in law_table() (law_factory.cpp). Its keys, what of them defines its lineage and the values it shares go
// in its row of config's law table (common/config/keys_law.cpp). services/README.md "Extending pam-ilc".
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "math/control_law.hpp"
#include "math/law_params.hpp"
#include "math/profile_layout.hpp"

namespace pam::math {

struct LawEntry {
  LawKind kind;
  const char* name;     // law.name, ControlLaw::name(), the lineage key's law, pam-sim's folder
  const char* summary;  // after the name in law.name's description: where the law is in the paper
  bool paper;           // one of the paper's three laws (pam-sim --law paper)
  // The law, from the parameters (it reads its own member of LawParams).
  std::unique_ptr<ControlLaw> (*make)(const LawParams& params);
  // The layout of a stored profile of this law from its width (what the store keeps of a
  // lineage), or nullopt when no profile of the law has that width. It equals make(p)->layout()
  // for make(p)->profile_width().
  std::optional<ProfileLayout> (*layout)(int width);
};

// Every law, one row each, in the order of law_names() (the table is in law_factory.cpp, so that
// what includes this header does not compile the laws and Eigen with it).
struct LawTable {  // a view of the rows (C++17 has no std::span)
  const LawEntry* rows;
  std::size_t count;
  const LawEntry* begin() const noexcept { return rows; }
  const LawEntry* end() const noexcept { return rows + count; }
  std::size_t size() const noexcept { return count; }
  const LawEntry& operator[](std::size_t i) const noexcept { return rows[i]; }
};
LawTable law_table() noexcept;

// The row of a law, or nullptr when no law has that name.
const LawEntry* find_law(const std::string& name) noexcept;
// The row of a law; throws std::invalid_argument "unknown law 'NAME' (the laws: blf, ...)".
const LawEntry& law_entry(const std::string& name);
// The row of a kind; throws std::invalid_argument for a value that is not in the table.
const LawEntry& law_entry(LawKind kind);

// Every law's name, in the table's order: "blf", "unconstrained", "fixed-layer", "pd-ilc" (the one
// list: the schema's choices, pam-sim --law all and --list-laws, pam-report); the paper's three
// (pam-sim --law paper).
const std::vector<std::string>& law_names();
const std::vector<std::string>& paper_law_names();
std::optional<LawKind> law_kind_from_name(const std::string& name);
// The name of a kind, "?" for a value that is not in the table.
const char* law_name(LawKind kind) noexcept;
// The law of params.kind, from params (its row's make). Throws std::invalid_argument as law_entry.
std::unique_ptr<ControlLaw> make_law(const LawParams& params);

}  // namespace pam::math
