// The named layout of a law's stored profile: one name per column of a sample (the order of the
// doubles the law reads and writes). The store's export names its columns with it, the controller
// takes rho and varrho for the telemetry by name, and a dashboard reading an exported profile knows
// which column is which.
//   adaptive laws (blf, unconstrained, fixed-layer): w0 w1 w2 w3 theta0 .. theta{N-1} rho varrho
//   pd-ilc: u_ff
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace pam::math {

struct ProfileLayout {
  std::vector<std::string> columns;
  // The column of a name, or -1 if the layout has none.
  int index(const std::string& name) const noexcept;
  int width() const noexcept { return static_cast<int>(columns.size()); }
};

// The adaptive laws' layout for `rules` fuzzy rules: 4 + rules + 2 columns.
ProfileLayout adaptive_layout(int rules);
// pd-ilc's: the learned feed-forward.
ProfileLayout pd_ilc_layout();
// The same from a stored profile's width, or nullopt when it does not fit (the adaptive laws: at
// least one rule, 7 columns; pd-ilc: 1). The law registry's layout of each law (law_factory.hpp).
std::optional<ProfileLayout> adaptive_layout_of_width(int width);
std::optional<ProfileLayout> pd_ilc_layout_of_width(int width);
// The layout of a stored profile from its law's name and width (what the store keeps of a lineage):
// the law's row in the registry says, or nullopt when the name is not a law or the width does not fit it.
std::optional<ProfileLayout> layout_for(const std::string& law_name, int width);

}  // namespace pam::math
